#include <coupling/gravity_flow_output.h>
#include <coupling/json.h>
#include <coupling/verification.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// Mean of column @p name over the points with z in [a, b].
    double
    mean_over(const CoarseGrainedProfile &p,
              const std::string          &name,
              double                      a,
              double                      b)
    {
      const auto &c   = p.column(name);
      double      sum = 0;
      std::size_t n   = 0;
      for (std::size_t k = 0; k < p.y.size(); ++k)
        if (p.y[k] >= a && p.y[k] <= b && std::isfinite(c.value[k]))
          {
            sum += c.value[k];
            ++n;
          }
      return n > 0 ? sum / n : nan;
    }

    double
    drift_of(const std::vector<GravityFlowRecord> &series, double t0)
    {
      double       first = 0, second = 0;
      std::size_t  n1 = 0, n2 = 0;
      const double t_end = series.empty() ? t0 : series.back().time;
      for (const auto &r : series)
        if (r.time > t0)
          {
            if (r.time <= 0.5 * (t0 + t_end))
              first += r.mean_velocity, ++n1;
            else
              second += r.mean_velocity, ++n2;
          }
      if (n1 == 0 || n2 == 0)
        return nan;
      first /= n1;
      second /= n2;
      const double mean = 0.5 * (first + second);
      return mean != 0 ? (second - first) / mean : 0.0;
    }
  } // namespace

  double
  linear_at(const std::vector<double> &x,
            const std::vector<double> &y,
            double                     at)
  {
    if (x.size() < 2)
      return nan;
    const double slack = 1e-12 * (x.back() - x.front());
    if (at < x.front() - slack || at > x.back() + slack)
      return nan;
    const auto        it = std::upper_bound(x.begin(), x.end(), at);
    const std::size_t k =
      std::min<std::size_t>(x.size() - 2,
                            std::max<std::ptrdiff_t>(0, it - x.begin() - 1));
    const double s = (at - x[k]) / (x[k + 1] - x[k]);
    return (1 - s) * y[k] + s * y[k + 1];
  }

  double
  interpolate(const CoarseGrainedProfile &profile,
              const std::string          &name,
              double                      y)
  {
    return linear_at(profile.y, profile.column(name).value, y);
  }

  CoarseGrainedProfile
  profile_above_base(const CoarseGrainedProfile &profile, double base_surface)
  {
    CoarseGrainedProfile shifted = profile;
    for (double &y : shifted.y)
      y -= base_surface;
    return shifted;
  }

  namespace
  {
    /// The cost and the warnings of a run, whatever was averaged.
    void
    summarize_cost(const GravityFlowRunner &run, GravityFlowSummary &s)
    {
      const auto &t         = run.cell().summary();
      s.wall_seconds        = run.wall_seconds();
      s.cpu_seconds         = run.cpu_seconds();
      s.steps               = double(t.steps);
      s.mean_sweeps         = t.mean_sweeps_per_step();
      s.steps_not_converged = double(t.steps_not_converged);
      s.effects             = run.cell().active_effects();

      if (run.status() == GravityFlowStatus::unsteady)
        s.warnings.push_back("no steady state by the Maximum flow time: the "
                             "profiles are not steady-state profiles");
      if (std::isfinite(s.drift) &&
          std::abs(s.drift) > 2 * run.settings().steady_tolerance)
        {
          std::ostringstream w;
          w << "the mean velocity drifted by " << 100 * s.drift
            << " % between the halves of the averaging window (more than "
               "twice the steady tolerance)";
          s.warnings.push_back(w.str());
        }
      if (s.blocks < 2)
        s.warnings.push_back("fewer than 2 blocks: no standard errors");
      if (s.steps_not_converged > 0)
        s.warnings.push_back(
          std::to_string(std::size_t(s.steps_not_converged)) +
          " NLGS steps did not converge");
    }
  } // namespace

  namespace
  {
    /// A layer at rest: said in its status; the drift of a vanishing mean
    /// velocity is no warning.
    void
    mark_at_rest(GravityFlowSummary &s)
    {
      if (s.status == status_name(GravityFlowStatus::done))
        s.status = "at rest, averaged";
      s.warnings.erase(std::remove_if(s.warnings.begin(),
                                      s.warnings.end(),
                                      [](const std::string &w) {
                                        return w.rfind("the mean velocity "
                                                       "drifted",
                                                       0) == 0;
                                      }),
                       s.warnings.end());
      std::ostringstream w;
      w << "the layer is at rest: its grains moved less than "
        << ComparisonRules{}.rest_displacement
        << " d over the averaging time (no flow)";
      s.warnings.insert(s.warnings.begin(), w.str());
    }
  } // namespace

  GravityFlowSummary
  summarize(const GravityFlowRunner    &run,
            const CoarseGrainedProfile &profile,
            double                      exclusion)
  {
    const auto        &cell = run.cell();
    const auto        &p    = cell.parameters();
    GravityFlowSummary s;
    const bool chute   = p.geometry == dem::GravityFlowGeometry::vertical_chute;
    s.scene            = dem::name_of(p.geometry);
    s.status           = status_name(run.status());
    s.material         = material_of(p);
    s.bond_number      = p.bond_number;
    s.angle            = chute ? 90 : p.angle;
    s.confining_stress = chute ? p.confining_stress : 0;
    s.width            = cell.width();
    s.solid_depth      = cell.solid_depth();
    s.gap              = cell.top_surface() - cell.base_surface();
    s.steady_time      = run.steady_time();
    s.averaged_time    = cell.flow_time() - run.steady_time();
    s.snapshots        = run.n_averaged();
    s.blocks =
      run.n_averaged() /
      std::max<std::size_t>(1,
                            run.settings().coarse_graining.snapshots_per_block);
    s.exclusion = exclusion;

    s.drift = drift_of(run.series(), run.steady_time());
    summarize_cost(run, s);
    if (profile.y.empty())
      {
        s.bulk_packing_fraction = s.equivalent_depth = nan;
        s.surface_velocity = s.centre_velocity = s.flux = nan;
        s.warnings.push_back("nothing was averaged: no profile");
        return s;
      }
    const auto z = profile_above_base(profile, cell.base_surface());
    // The interior: first guess of the depth from a packing of 0.8, then
    // the measured packing fraction over it.
    double top = chute ? s.gap : s.solid_depth / 0.8;
    for (int pass = 0; pass < 3; ++pass)
      {
        s.bulk_packing_fraction =
          mean_over(z, "solid_fraction", exclusion, top - exclusion);
        if (!chute && s.bulk_packing_fraction > 0)
          top = s.solid_depth / s.bulk_packing_fraction;
      }
    s.equivalent_depth = top;
    s.flux =
      trapezoid([&](double y) { return interpolate(z, "u_x", y); }, 0, top);
    s.surface_velocity = chute ? nan : interpolate(z, "u_x", top);
    s.centre_velocity  = chute ? interpolate(z, "u_x", 0.5 * top) : nan;
    s.at_rest          = at_rest(s.flux / top, s.averaged_time, {});
    if (s.at_rest)
      mark_at_rest(s);
    return s;
  }


  std::string
  gravity_flow_summary_json(const GravityFlowSummary &s,
                            const std::string        &parameters)
  {
    using json::number;
    using json::quoted;
    std::ostringstream out;
    out << "{\n  \"format\": \"cohflow dem-flow summary\",\n"
        << "  \"format_version\": 1,\n"
        << "  \"scene\": " << quoted(s.scene) << ",\n"
        << "  \"status\": " << quoted(s.status) << ",\n"
        << "  \"material\": " << material_json(s.material) << ",\n"
        << "  \"units\": \"d, t0 = sqrt(d/g), rho g d\",\n"
        << "  \"bond_number\": " << number(s.bond_number) << ",\n"
        << "  \"angle_degrees\": " << number(s.angle) << ",\n"
        << "  \"confining_stress\": " << number(s.confining_stress) << ",\n"
        << "  \"width\": " << number(s.width) << ",\n"
        << "  \"solid_depth\": " << number(s.solid_depth) << ",\n"
        << "  \"gap\": " << number(s.gap) << ",\n"
        << "  \"steady_time\": " << number(s.steady_time) << ",\n"
        << "  \"averaged_time\": " << number(s.averaged_time) << ",\n"
        << "  \"snapshots\": " << s.snapshots << ",\n"
        << "  \"blocks\": " << s.blocks << ",\n"
        << "  \"exclusion\": " << number(s.exclusion) << ",\n"
        << "  \"bulk_packing_fraction\": " << number(s.bulk_packing_fraction)
        << ",\n"
        << "  \"equivalent_depth\": " << number(s.equivalent_depth) << ",\n"
        << "  \"surface_velocity\": " << number(s.surface_velocity) << ",\n"
        << "  \"centre_velocity\": " << number(s.centre_velocity) << ",\n"
        << "  \"flux\": " << number(s.flux) << ",\n"
        << "  \"drift\": " << number(s.drift) << ",\n"
        << "  \"at_rest\": " << json::boolean(s.at_rest) << ",\n"
        << "  \"cost\": {\"wall_seconds\": " << number(s.wall_seconds)
        << ", \"cpu_seconds\": " << number(s.cpu_seconds)
        << ", \"steps\": " << number(s.steps)
        << ", \"mean_sweeps_per_step\": " << number(s.mean_sweeps)
        << ", \"steps_not_converged\": " << number(s.steps_not_converged)
        << "},\n  \"effects\": [";
    for (std::size_t k = 0; k < s.effects.size(); ++k)
      out << (k ? ", " : "") << quoted(s.effects[k]);
    out << "],\n  \"warnings\": [";
    for (std::size_t k = 0; k < s.warnings.size(); ++k)
      out << (k ? ", " : "") << quoted(s.warnings[k]);
    out << "],\n  \"parameters\": " << quoted(parameters) << "\n}\n";
    return out.str();
  }

  std::string
  gravity_flow_series_csv(const std::vector<GravityFlowRecord> &series)
  {
    std::ostringstream out;
    out << std::setprecision(10)
        << "time,mean_velocity,kinetic_energy,top_surface,mean_sweeps\n";
    for (const auto &r : series)
      out << r.time << ',' << r.mean_velocity << ',' << r.kinetic_energy << ','
          << r.top_surface << ',' << r.mean_sweeps << '\n';
    return out.str();
  }

  CoarseGrainedProfile
  read_profile_csv(const std::filesystem::path &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error("cannot read " + file.string());
    const auto fail = [&](std::size_t line, const std::string &what) {
      throw std::runtime_error(file.string() + ":" + std::to_string(line) +
                               ": " + what);
    };
    std::string header;
    std::getline(in, header);
    std::vector<std::string> names;
    std::stringstream        h(header);
    for (std::string name; std::getline(h, name, ',');)
      names.push_back(name);
    if (names.size() < 3 || names[0] != "y" || names.size() % 2 == 0)
      fail(1,
           "not a coarse-grained profile (y, then name and name_se "
           "per column)");
    CoarseGrainedProfile p;
    for (std::size_t c = 1; c < names.size(); c += 2)
      {
        if (names[c + 1] != names[c] + "_se")
          fail(1, "column " + names[c] + " without its " + names[c] + "_se");
        p.columns.push_back({names[c], {}, {}});
      }
    std::size_t line_number = 1;
    for (std::string line; std::getline(in, line);)
      {
        ++line_number;
        if (line.empty())
          continue;
        std::stringstream   row(line);
        std::vector<double> values;
        for (std::string cell; std::getline(row, cell, ',');)
          try
            {
              values.push_back(cell == "nan" ?
                                 std::numeric_limits<double>::quiet_NaN() :
                                 std::stod(cell));
            }
          catch (const std::exception &)
            {
              fail(line_number, "\"" + cell + "\" is not a number");
            }
        if (values.size() != names.size())
          fail(line_number,
               std::to_string(values.size()) + " values, the header has " +
                 std::to_string(names.size()));
        p.y.push_back(values[0]);
        for (std::size_t c = 0; c < p.columns.size(); ++c)
          {
            p.columns[c].value.push_back(values[1 + 2 * c]);
            p.columns[c].standard_error.push_back(values[2 + 2 * c]);
          }
      }
    if (p.y.size() < 2)
      fail(line_number, "fewer than two profile points");
    return p;
  }
} // namespace cohflow::coupling
