#include <coupling/output_directory.h>
#include <coupling/rheology_table.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    bool
    same_double(double a, double b)
    {
      return (std::isnan(a) && std::isnan(b)) || a == b;
    }

    std::string
    number(double x)
    {
      if (std::isnan(x))
        return "nan";
      char text[32];
      std::snprintf(text, sizeof text, "%.10g", x);
      return text;
    }

    void
    check_axis(const std::vector<double> &axis, const char *what)
    {
      if (axis.empty())
        throw std::invalid_argument(std::string("empty ") + what + " axis");
      for (std::size_t k = 1; k < axis.size(); ++k)
        if (!(axis[k] > axis[k - 1]))
          throw std::invalid_argument(std::string(what) +
                                      " axis not strictly increasing");
    }
  } // namespace

  std::string
  cell_name(const CellKey &k)
  {
    char name[64];
    std::snprintf(name,
                  sizeof name,
                  "cell_i%03zu_eta%03zu_r%03zu",
                  k.i_index,
                  k.eta_index,
                  k.replica);
    return name;
  }

  std::string
  to_string(CellStatus status)
  {
    switch (status)
      {
        case CellStatus::ok:
          return "ok";
        case CellStatus::not_converged:
          return "not converged";
        case CellStatus::shear_band:
          return "shear band";
        case CellStatus::failed:
          return "failed";
        case CellStatus::not_run:
          return "not run";
      }
    return "unknown";
  }

  CellStatus
  status_from_int(int value)
  {
    if (value < 0 || value > int(CellStatus::not_run))
      throw TableError("invalid cell status " + std::to_string(value));
    return CellStatus(value);
  }

  bool
  Estimate::operator==(const Estimate &o) const
  {
    return same_double(mean, o.mean) && same_double(std, o.std) &&
           same_double(standard_error, o.standard_error);
  }

  const std::vector<std::string> &
  measured_quantities()
  {
    // Since format version 3: tau_over_sigma_yy and the interval
    // coordination and floating fraction (absent, NaN, in older tables).
    static const std::vector<std::string> names = {"q_over_p",
                                                   "tau_over_sigma_yy",
                                                   "p",
                                                   "packing_fraction",
                                                   "coordination",
                                                   "coordination_interval",
                                                   "anisotropy",
                                                   "floating_fraction",
                                                   "floating_fraction_interval",
                                                   "inertial_number",
                                                   "adhesion_index"};
    return names;
  }

  const std::vector<std::string> &
  table_fields()
  {
    static const std::vector<std::string> names = [] {
      auto n = measured_quantities();
      n.insert(n.begin() + 1, "c_over_p");
      return n;
    }();
    return names;
  }

  bool
  CellKey::operator<(const CellKey &o) const
  {
    return std::tie(i_index, eta_index, replica) <
           std::tie(o.i_index, o.eta_index, o.replica);
  }

  bool
  CellKey::operator==(const CellKey &o) const
  {
    return !(*this < o) && !(o < *this);
  }

  bool
  RunRecord::same_result(const RunRecord &o) const
  {
    return key == o.key &&
           same_double(target_inertial_number, o.target_inertial_number) &&
           same_double(target_adhesion_index, o.target_adhesion_index) &&
           seed == o.seed && status == o.status && reason == o.reason &&
           steady_records == o.steady_records && values == o.values;
  }

  RheologyTable::RheologyTable(std::vector<double> inertial_numbers,
                               std::vector<double> adhesion_indices,
                               std::size_t         n_replicas)
    : i_axis(std::move(inertial_numbers))
    , eta_axis(std::move(adhesion_indices))
    , replicas(n_replicas)
  {
    check_axis(i_axis, "inertial-number");
    check_axis(eta_axis, "adhesion-index");
    if (replicas == 0)
      throw std::invalid_argument("a table needs at least one replica");
  }

  void
  RheologyTable::add_run(const RunRecord &run)
  {
    const auto &k = run.key;
    if (k.i_index >= i_axis.size() || k.eta_index >= eta_axis.size() ||
        k.replica >= replicas)
      throw std::invalid_argument("run " + cell_name(k) +
                                  " is outside the grid");
    if (has_run(k))
      throw std::invalid_argument("run " + cell_name(k) +
                                  " is already recorded");
    run_list.push_back(run);
  }

  bool
  RheologyTable::has_run(const CellKey &key) const
  {
    return std::any_of(run_list.begin(), run_list.end(), [&](const auto &r) {
      return r.key == key;
    });
  }

  PointValues
  RheologyTable::point(std::size_t i, std::size_t j) const
  {
    PointValues                    p;
    std::vector<const RunRecord *> used;
    bool                           all_run = true;
    CellStatus                     worst   = CellStatus::ok;
    for (std::size_t r = 0; r < replicas; ++r)
      {
        const auto it =
          std::find_if(run_list.begin(), run_list.end(), [&](const auto &x) {
            return x.key == CellKey{i, j, r};
          });
        if (it == run_list.end())
          {
            all_run = false;
            continue;
          }
        worst = std::max(worst, it->status);
        if (it->has_values())
          used.push_back(&*it);
      }
    p.status          = all_run ? worst : CellStatus::not_run;
    p.n_replicas_used = used.size();
    for (const auto *u : used)
      p.n_samples += u->steady_records;
    for (const auto &name : measured_quantities())
      {
        Estimate    e;
        double      sum = 0, sum_std = 0, sum_se2 = 0;
        std::size_t n = 0;
        for (const auto *u : used)
          if (const auto v = u->values.find(name); v != u->values.end())
            {
              sum += v->second.mean;
              sum_std += v->second.std;
              sum_se2 += v->second.standard_error * v->second.standard_error;
              ++n;
            }
        if (n > 0)
          e = {sum / n, sum_std / n, std::sqrt(sum_se2) / n};
        p.fields[name] = e;
      }
    const std::size_t flat = i * eta_axis.size() + j;
    p.fields["c_over_p"] =
      flat < cohesion_values.size() ? cohesion_values[flat] : Estimate();
    return p;
  }

  void
  RheologyTable::set_cohesion(std::vector<Estimate> values)
  {
    if (values.size() != i_axis.size() * eta_axis.size())
      throw std::invalid_argument("c/p needs one value per grid point");
    cohesion_values = std::move(values);
  }

  std::optional<FitSummary>
  RheologyTable::fit(const std::string &name) const
  {
    for (const auto &f : fit_list)
      if (f.name == name)
        return f;
    return std::nullopt;
  }

  bool
  RheologyTable::same_results(const RheologyTable &o) const
  {
    if (i_axis != o.i_axis || eta_axis != o.eta_axis ||
        replicas != o.replicas || run_list.size() != o.run_list.size() ||
        cohesion_values != o.cohesion_values)
      return false;
    for (const auto &r : run_list)
      {
        const auto it = std::find_if(o.run_list.begin(),
                                     o.run_list.end(),
                                     [&](auto &x) { return x.key == r.key; });
        if (it == o.run_list.end() || !r.same_result(*it))
          return false;
      }
    return true;
  }

  std::string
  utc_now()
  {
    const std::time_t now = std::time(nullptr);
    std::tm           utc{};
    gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
  }

  // ------------------------------------------------------------------ HDF5

  namespace
  {
    void
    write_estimate(const hdf5::Group &g,
                   const std::string &name,
                   const Estimate    &e)
    {
      g.write(name, std::vector<double>{e.mean, e.std, e.standard_error});
    }

    /// Measured quantities that cannot be negative: a negative mean is
    /// damage (q/p is a norm over a pressure; p, nu, Z, I, eta, the
    /// fractions are positive by construction).
    bool
    is_non_negative(const std::string &name)
    {
      static const std::set<std::string> names = {"q_over_p",
                                                  "p",
                                                  "packing_fraction",
                                                  "coordination",
                                                  "coordination_interval",
                                                  "floating_fraction",
                                                  "floating_fraction_interval",
                                                  "inertial_number",
                                                  "adhesion_index"};
      return names.count(name) > 0;
    }

    Estimate
    read_estimate(const hdf5::Group &g, const std::string &name)
    {
      const auto v = g.read_doubles(name);
      if (v.size() != 3)
        throw hdf5::Error(g.where() + "/" + name +
                          ": expected mean, std, standard error");
      // A spread is >= 0, or NaN where it was not measured: a negative or
      // infinite one is damage, and would be squared (or averaged) into a
      // plausible-looking number downstream.
      for (const auto &[k, what] :
           {std::pair{1, "std"}, std::pair{2, "standard error"}})
        if (!std::isnan(v[k]) && !(std::isfinite(v[k]) && v[k] >= 0))
          {
            std::ostringstream out;
            out << g.where() << "/" << name << ": " << what << " " << v[k]
                << " is not a spread (>= 0 and finite, or NaN when not "
                   "measured)";
            throw hdf5::Error(out.str());
          }
      if (is_non_negative(name) && v[0] < 0)
        {
          std::ostringstream out;
          out << g.where() << "/" << name << ": mean " << v[0]
              << " of a quantity that is >= 0 by definition";
          throw hdf5::Error(out.str());
        }
      return {v[0], v[1], v[2]};
    }

    /// A cell's status; a code outside CellStatus is damage, named with
    /// the cell (status_from_int() knows neither file nor cell).
    CellStatus
    read_status(const hdf5::Group &g)
    {
      const long long code = g.int_attribute("status");
      if (code < 0 || code > int(CellStatus::not_run))
        throw hdf5::Error(g.where() + ": invalid cell status " +
                          std::to_string(code) +
                          " (0 ok, 1 not converged, 2 shear band, 3 failed, "
                          "4 not run)");
      return CellStatus(code);
    }

    void
    write_run(const hdf5::Group &runs, const RunRecord &r, std::size_t order)
    {
      const auto g = runs.create_group(cell_name(r.key));
      g.set_attribute("i_index", static_cast<long long>(r.key.i_index));
      g.set_attribute("eta_index", static_cast<long long>(r.key.eta_index));
      g.set_attribute("replica", static_cast<long long>(r.key.replica));
      g.set_attribute("order", static_cast<long long>(order));
      g.set_attribute("target_inertial_number", r.target_inertial_number);
      g.set_attribute("target_adhesion_index", r.target_adhesion_index);
      g.set_attribute("seed", static_cast<long long>(r.seed));
      g.set_attribute("status", static_cast<long long>(r.status));
      g.set_attribute("status_name", to_string(r.status));
      g.set_attribute("reason", r.reason);
      g.set_attribute("wall_seconds", r.wall_seconds);
      g.set_attribute("cpu_seconds", r.cpu_seconds);
      g.set_attribute("steady_records",
                      static_cast<long long>(r.steady_records));
      for (const auto &[name, e] : r.values)
        write_estimate(g, name, e);
    }

    RunRecord
    read_run(const hdf5::Group &g)
    {
      RunRecord r;
      r.key.i_index            = std::size_t(g.int_attribute("i_index"));
      r.key.eta_index          = std::size_t(g.int_attribute("eta_index"));
      r.key.replica            = std::size_t(g.int_attribute("replica"));
      r.target_inertial_number = g.double_attribute("target_inertial_number");
      r.target_adhesion_index  = g.double_attribute("target_adhesion_index");
      r.seed                   = std::uint64_t(g.int_attribute("seed"));
      r.status                 = read_status(g);
      r.reason                 = g.string_attribute("reason");
      r.wall_seconds           = g.double_attribute("wall_seconds");
      r.cpu_seconds    = g.has_attribute("cpu_seconds") ? // since version 2
                        g.double_attribute("cpu_seconds") :
                           0.0;
      r.steady_records = std::size_t(g.int_attribute("steady_records"));
      for (const auto &name : measured_quantities())
        if (g.has(name))
          r.values[name] = read_estimate(g, name);
      return r;
    }

    void
    write_points(const hdf5::Group &root, const RheologyTable &t)
    {
      const std::size_t ni = t.inertial_numbers().size();
      const std::size_t nj = t.adhesion_indices().size();
      const auto        g  = root.create_group("points");
      g.set_attribute("layout", "row-major [I index][eta index]");
      std::vector<int>                           status, used, samples;
      std::map<std::string, std::vector<double>> mean, std, se;
      for (std::size_t i = 0; i < ni; ++i)
        for (std::size_t j = 0; j < nj; ++j)
          {
            const auto p = t.point(i, j);
            status.push_back(int(p.status));
            used.push_back(int(p.n_replicas_used));
            samples.push_back(int(p.n_samples));
            for (const auto &[name, e] : p.fields)
              {
                mean[name].push_back(e.mean);
                std[name].push_back(e.std);
                se[name].push_back(e.standard_error);
              }
          }
      g.write("status", status);
      g.set_attribute("status_codes",
                      "0 ok, 1 not converged, 2 shear band, 3 failed, 4 not "
                      "run");
      g.write("n_replicas_used", used);
      g.write("n_samples", samples);
      for (const auto &name : table_fields())
        {
          const auto f = g.create_group(name);
          f.write_matrix("mean", ni, nj, mean[name]);
          f.write_matrix("std", ni, nj, std[name]);
          f.write_matrix("standard_error", ni, nj, se[name]);
        }
    }

    void
    write_fits(const hdf5::Group &root, const std::vector<FitSummary> &fits)
    {
      const auto g = root.create_group("fits");
      for (const auto &f : fits)
        {
          const auto fg = g.create_group(f.name);
          fg.set_attribute("ok", f.ok);
          fg.set_attribute("message", f.message);
          fg.set_attribute("reduced_chi_squared", f.reduced_chi_squared);
          fg.set_attribute("n_points", static_cast<long long>(f.n_points));
          std::string names;
          for (const auto &p : f.parameters)
            {
              names += (names.empty() ? "" : ",") + p.name;
              fg.set_attribute(p.name, p.value);
              fg.set_attribute(p.name + "_error", p.error);
            }
          fg.set_attribute("parameters", names);
        }
    }

    std::vector<FitSummary>
    read_fits(const hdf5::Group &root)
    {
      std::vector<FitSummary> fits;
      const auto              g = root.open_group("fits");
      for (const auto &name : g.children())
        {
          const auto fg = g.open_group(name);
          FitSummary f;
          f.name                = name;
          f.ok                  = fg.int_attribute("ok") != 0;
          f.message             = fg.string_attribute("message");
          f.reduced_chi_squared = fg.double_attribute("reduced_chi_squared");
          f.n_points            = std::size_t(fg.int_attribute("n_points"));
          std::istringstream names(fg.string_attribute("parameters"));
          for (std::string p; std::getline(names, p, ',');)
            f.parameters.push_back(
              {p, fg.double_attribute(p), fg.double_attribute(p + "_error")});
          fits.push_back(f);
        }
      return fits;
    }

    void
    write_provenance(const hdf5::Group &root, const RheologyTable &t)
    {
      const auto &p = t.provenance;
      root.set_attribute("format", table_format);
      root.set_attribute("format_version", table_format_version);
      root.set_attribute("campaign_parameters", p.campaign_parameters);
      root.set_attribute("code_version", p.code_version);
      root.set_attribute("git_revision", p.git_revision);
      root.set_attribute("created", p.created);
      root.set_attribute("modified", utc_now());
      root.set_attribute("base_seed", static_cast<long long>(p.base_seed));
      root.set_attribute("n_replicas", static_cast<long long>(t.n_replicas()));
      if (p.material)
        write_material(root.create_group("material"), *p.material);
    }

    /// An axis's targets: I > 0, eta >= 0, finite (the grid's Patterns).
    std::vector<double>
    read_axis(const hdf5::Group &axes, const std::string &name, bool zero_ok)
    {
      auto values = axes.read_doubles(name);
      for (const double x : values)
        if (!(std::isfinite(x) && (zero_ok ? x >= 0 : x > 0)))
          {
            std::ostringstream out;
            out << axes.where() << "/" << name << ": target " << x << " is not "
                << (zero_ok ? ">= 0" : "> 0") << " and finite";
            throw hdf5::Error(out.str());
          }
      return values;
    }

    /// /points is what the runs give (written together by write_points()):
    /// a point that disagrees with them is damage, which the reader would
    /// otherwise ignore, rebuilding the points from the runs.
    void
    check_points(const hdf5::File &file, const RheologyTable &t)
    {
      const auto        g      = file.open_group("points");
      const std::size_t ni     = t.inertial_numbers().size();
      const std::size_t nj     = t.adhesion_indices().size();
      const auto        status = g.read_ints("status"),
                 used          = g.read_ints("n_replicas_used"),
                 samples       = g.read_ints("n_samples");
      const auto disagree      = [&](const std::string &what, std::size_t k) {
        std::ostringstream out;
        out << g.where() << "/" << what << " at (I index " << k / nj
            << ", eta index " << k % nj
            << ") disagrees with the runs: the file is damaged";
        return hdf5::Error(out.str());
      };
      for (const auto *v : {&status, &used, &samples})
        if (v->size() != ni * nj)
          throw hdf5::Error(g.where() + ": " + std::to_string(v->size()) +
                            " points for a grid of " + std::to_string(ni * nj));
      for (std::size_t k = 0; k < ni * nj; ++k)
        {
          const auto p = t.point(k / nj, k % nj);
          if (status[k] != int(p.status))
            throw disagree("status", k);
          if (used[k] != int(p.n_replicas_used))
            throw disagree("n_replicas_used", k);
          if (samples[k] != int(p.n_samples))
            throw disagree("n_samples", k);
        }
      for (const auto &name : measured_quantities())
        {
          if (!g.has(name)) // a quantity newer than the table's format
            {
              for (std::size_t k = 0; k < ni * nj; ++k)
                if (!std::isnan(t.point(k / nj, k % nj).fields.at(name).mean))
                  throw disagree(name + "/mean", k);
              continue;
            }
          const auto f    = g.open_group(name);
          const auto mean = f.read_doubles("mean");
          if (mean.size() != ni * nj)
            throw disagree(name + "/mean", 0);
          for (std::size_t k = 0; k < ni * nj; ++k)
            {
              const auto  &fields = t.point(k / nj, k % nj).fields;
              const auto   it     = fields.find(name);
              const double x      = it == fields.end() ? NAN : it->second.mean;
              // Written from the same numbers: equal but for the last bits
              // of a different summation order in another build.
              if (std::isnan(x) != std::isnan(mean[k]) ||
                  std::abs(x - mean[k]) > 1e-9 * std::abs(x))
                throw disagree(name + "/mean", k);
            }
        }
    }

    RheologyTable
    read_contents(const hdf5::File &file)
    {
      const auto    axes = file.open_group("axes");
      RheologyTable t(read_axis(axes, "inertial_number", false),
                      read_axis(axes, "adhesion_index", true),
                      std::size_t(file.int_attribute("n_replicas")));
      auto         &p       = t.provenance;
      p.campaign_parameters = file.string_attribute("campaign_parameters");
      p.code_version        = file.string_attribute("code_version");
      p.git_revision        = file.string_attribute("git_revision");
      p.created             = file.string_attribute("created");
      p.modified            = file.string_attribute("modified");
      p.base_seed           = std::uint64_t(file.int_attribute("base_seed"));
      if (file.has("material"))
        p.material = read_material(file.open_group("material"));

      const auto runs = file.open_group("runs");
      std::vector<std::pair<long long, RunRecord>> ordered;
      for (const auto &name : runs.children())
        {
          const auto g = runs.open_group(name);
          ordered.emplace_back(g.int_attribute("order"), read_run(g));
        }
      std::sort(ordered.begin(), ordered.end(), [](auto &a, auto &b) {
        return a.first < b.first;
      });
      for (const auto &[order, run] : ordered)
        t.add_run(run);
      check_points(file, t);

      const auto c = file.open_group("points").open_group("c_over_p");
      const auto m = c.read_doubles("mean"), s = c.read_doubles("std"),
                 e = c.read_doubles("standard_error");
      if (std::any_of(m.begin(), m.end(), [](double x) {
            return !std::isnan(x);
          }))
        {
          std::vector<Estimate> values;
          for (std::size_t k = 0; k < m.size(); ++k)
            values.push_back({m[k], s[k], e[k]});
          t.set_cohesion(values);
        }
      t.set_fits(read_fits(file));
      return t;
    }
  } // namespace

  void
  write_table(const std::filesystem::path &path, const RheologyTable &table)
  {
    write_atomically(path, [&](const std::filesystem::path &tmp) {
      auto file = hdf5::File::create(tmp);
      write_provenance(file, table);
      const auto axes = file.create_group("axes");
      axes.write("inertial_number", table.inertial_numbers());
      axes.write("adhesion_index", table.adhesion_indices());
      axes.set_attribute("meaning",
                         "target values; the measured ones are fields");
      write_points(file, table);
      const auto runs = file.create_group("runs");
      for (std::size_t k = 0; k < table.runs().size(); ++k)
        write_run(runs, table.runs()[k], k);
      write_fits(file, table.fits());
      file.close();
    });
  }

  RheologyTable
  read_table(const std::filesystem::path &path,
             FormatWithoutChecksums       old_format)
  {
    const std::string name = "'" + path.string() + "'";
    if (!std::filesystem::exists(path))
      throw TableError("rheology table " + name + " does not exist");
    if (const auto version = hdf5::superblock_version(path);
        old_format == FormatWithoutChecksums::refuse && version && *version < 2)
      throw TableError(
        "the rheology table " + name +
        " is in HDF5's earliest format, whose metadata have no checksums "
        "(a damaged file of it can crash HDF5 instead of being refused); "
        "if you trust it, convert it with `cohflow table upgrade " +
        path.string() + " --output NEW.h5`");
    try
      {
        const auto file = hdf5::File::open(path);
        file.require_format(table_format, table_format_version);
        return read_contents(file);
      }
    catch (const hdf5::Error &e)
      {
        throw TableError("cannot read the rheology table " + name + ": " +
                         e.what());
      }
    catch (const std::invalid_argument &e)
      {
        throw TableError("the rheology table " + name +
                         " is inconsistent: " + e.what());
      }
  }

  std::string
  table_csv(const RheologyTable &t)
  {
    std::ostringstream out;
    out << "i_index,eta_index,target_inertial_number,target_adhesion_index,"
           "status,n_replicas_used,n_samples";
    for (const auto &f : table_fields())
      out << "," << f << "_mean," << f << "_std," << f << "_standard_error";
    out << "\n";
    for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
      for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
        {
          const auto p = t.point(i, j);
          out << i << "," << j << "," << number(t.inertial_numbers()[i]) << ","
              << number(t.adhesion_indices()[j]) << "," << to_string(p.status)
              << "," << p.n_replicas_used << "," << p.n_samples;
          for (const auto &f : table_fields())
            {
              const auto &e = p.fields.at(f);
              out << "," << number(e.mean) << "," << number(e.std) << ","
                  << number(e.standard_error);
            }
          out << "\n";
        }
    return out.str();
  }

  std::string
  table_info(const RheologyTable &t)
  {
    std::ostringstream out;
    const auto        &p = t.provenance;
    out << "rheology table (format version " << table_format_version << ")\n"
        << "  grid: " << t.inertial_numbers().size() << " I x "
        << t.adhesion_indices().size() << " eta x " << t.n_replicas()
        << " replicas = " << t.n_cells() << " cells; " << t.runs().size()
        << " run\n  I:  ";
    for (double x : t.inertial_numbers())
      out << " " << number(x);
    out << "\n  eta:";
    for (double x : t.adhesion_indices())
      out << " " << number(x);
    std::map<CellStatus, std::size_t> count;
    double                            seconds = 0, cpu = 0;
    for (const auto &r : t.runs())
      {
        ++count[r.status];
        seconds += r.wall_seconds;
        cpu += r.cpu_seconds;
      }
    out << "\n  runs:";
    for (const auto &[s, n] : count)
      out << " " << n << " " << to_string(s) << ";";
    out << " total wall time " << number(seconds) << " s, CPU " << number(cpu)
        << " s\n"
        << "  code " << p.code_version << " (git " << p.git_revision
        << "), base seed " << p.base_seed << "\n  created " << p.created
        << (p.modified.empty() ? "" : ", last written " + p.modified) << "\n"
        << "  material: "
        << (p.material ? describe(*p.material) :
                         "not recorded in the table (see its campaign "
                         "parameters)")
        << "\n";
    for (const auto &f : t.fits())
      {
        out << "  fit " << f.name << ": " << (f.ok ? "" : "FAILED ")
            << f.message << "\n";
        for (const auto &q : f.parameters)
          out << "    " << q.name << " = " << number(q.value) << " +- "
              << number(q.error) << "\n";
        if (f.ok)
          out << "    reduced chi^2 = " << number(f.reduced_chi_squared)
              << " over " << f.n_points << " points\n";
      }
    out << "  cost per cell (wall s, CPU s of its thread):\n";
    for (const auto &r : t.runs())
      out << "    " << cell_name(r.key)
          << " (I = " << number(r.target_inertial_number)
          << ", eta = " << number(r.target_adhesion_index)
          << "): " << number(r.wall_seconds) << ", " << number(r.cpu_seconds)
          << "\n";
    for (const auto &r : t.runs())
      if (r.status != CellStatus::ok)
        out << "  " << cell_name(r.key)
            << " (I = " << number(r.target_inertial_number)
            << ", eta = " << number(r.target_adhesion_index)
            << "): " << to_string(r.status) << ": " << r.reason << "\n";
    return out.str();
  }


  RheologyTable
  sub_table(const RheologyTable            &table,
            const std::vector<std::size_t> &i_keep,
            const std::vector<std::size_t> &eta_keep)
  {
    const auto nodes = [](const std::vector<double>      &axis,
                          const std::vector<std::size_t> &keep) {
      std::vector<double> kept;
      for (std::size_t k = 0; k < keep.size(); ++k)
        {
          if (keep[k] >= axis.size() || (k > 0 && keep[k] <= keep[k - 1]))
            throw std::invalid_argument(
              "sub_table: node indices must be increasing and inside the "
              "axis");
          kept.push_back(axis[keep[k]]);
        }
      return kept;
    };
    RheologyTable sub(nodes(table.inertial_numbers(), i_keep),
                      nodes(table.adhesion_indices(), eta_keep),
                      table.n_replicas());
    sub.provenance      = table.provenance;
    const auto position = [](const std::vector<std::size_t> &keep,
                             std::size_t                     index) {
      return std::size_t(std::find(keep.begin(), keep.end(), index) -
                         keep.begin());
    };
    for (RunRecord run : table.runs())
      {
        const std::size_t i   = position(i_keep, run.key.i_index);
        const std::size_t eta = position(eta_keep, run.key.eta_index);
        if (i == i_keep.size() || eta == eta_keep.size())
          continue;
        run.key.i_index   = i;
        run.key.eta_index = eta;
        sub.add_run(run);
      }
    return sub;
  }


  std::vector<std::size_t>
  every_kth_node(std::size_t n, std::size_t k)
  {
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < n; i += std::max<std::size_t>(k, 1))
      kept.push_back(i);
    if (n > 0 && kept.back() != n - 1)
      kept.push_back(n - 1);
    return kept;
  }


  double
  total_cpu_seconds(const RheologyTable &table)
  {
    double cpu = 0;
    for (const auto &run : table.runs())
      cpu += run.cpu_seconds;
    return cpu;
  }
} // namespace cohflow::coupling
