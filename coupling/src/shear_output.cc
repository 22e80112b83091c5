#include <coupling/hdf5.h>
#include <coupling/json.h>
#include <coupling/output_directory.h>
#include <coupling/shear_output.h>
#include <coupling/version.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    std::string
    utc_now()
    {
      const std::time_t now = std::time(nullptr);
      char              text[32];
      std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      return text;
    }

    std::string
    joined(const std::vector<std::string> &lines)
    {
      std::string out;
      for (const auto &l : lines)
        out += l + "\n";
      return out;
    }

    void
    write_values(const hdf5::Group &group, const NamedValues &values)
    {
      for (const auto &[name, value] : values)
        group.set_attribute(name, value);
    }

    void
    write_time_series(const hdf5::Group &root, const ShearTimeSeries &s)
    {
      const hdf5::Group g = root.create_group("time_series");
      std::string       order;
      for (const auto &name : s.names())
        {
          g.write(name, s.column(name));
          order += name + "\n";
        }
      g.set_attribute("columns", order); // HDF5 lists links by name
      g.write_matrix("profile_y", s.size(), s.n_bins(), s.profile_y());
      g.write_matrix("profile_vx", s.size(), s.n_bins(), s.profile_vx());
      g.write_matrix("profile_weight",
                     s.size(),
                     s.n_bins(),
                     s.profile_weight());
    }

    void
    write_summary(const hdf5::Group &root, const ShearSummary &s)
    {
      const hdf5::Group g = root.create_group("summary");
      g.set_attribute("steady_first_record", (long long)s.steady.first);
      g.set_attribute("steady_records", (long long)s.steady.n);
      g.set_attribute("steady_strain_start", s.steady_strain_start);
      g.set_attribute("steady_state_reached", s.steady.reached);
      g.set_attribute("shear_band", s.band.shear_band);
      g.set_attribute("errors_converged", s.errors_converged);
      g.set_attribute("nlgs_steps_not_converged",
                      (long long)s.nlgs_steps_not_converged);
      g.set_attribute("q_over_p_mean_of_ratios", s.q_over_p_mean_of_ratios);
      g.set_attribute("q_over_p_of_mean_stress", s.q_over_p_of_mean_stress);
      g.set_attribute("profile_r_squared", s.band.r_squared);
      g.set_attribute("profile_slope_ratio", s.band.slope_ratio);
      g.set_attribute("shear_rate_of_mean_profile", s.profile_fit.slope);
      g.set_attribute("warnings", joined(s.warnings()));
      for (const auto &q : s.quantities)
        {
          const hdf5::Group qg = g.create_group(q.name);
          qg.set_attribute("mean", q.stats.mean);
          qg.set_attribute("std", q.stats.std);
          qg.set_attribute("standard_error", q.stats.standard_error);
          qg.set_attribute("error_converged", q.stats.error_converged);
          qg.set_attribute("n", (long long)q.stats.n);
        }
      const hdf5::Group pg = g.create_group("profile");
      pg.write("y", s.profile.y);
      pg.write("vx", s.profile.vx);
      pg.write("weight", s.profile.weight);
    }

    using json::boolean;
    using json::number;
    using json::quoted;

    std::string
    object(const NamedValues &values, const std::string &indent)
    {
      std::string out = "{";
      for (std::size_t k = 0; k < values.size(); ++k)
        out += (k ? ",\n" : "\n") + indent + "  " + quoted(values[k].first) +
               ": " + number(values[k].second);
      return out + "\n" + indent + "}";
    }
  } // namespace

  void
  write_shear_hdf5(const std::filesystem::path &path,
                   const ShearTimeSeries       &series,
                   const ShearSummary          &summary,
                   const RunProvenance         &provenance)
  {
    write_atomically(path, [&](const std::filesystem::path &temporary) {
      hdf5::File file = hdf5::File::create(temporary);
      file.set_attribute("format", shear_run_format);
      file.set_attribute("format_version", shear_run_format_version);
      file.set_attribute("code_version", code_version());
      file.set_attribute("git_revision", git_revision());
      file.set_attribute("build_type", build_type());
      file.set_attribute("parameters", provenance.parameters);
      file.set_attribute("effects", joined(provenance.effects));
      file.set_attribute("created", utc_now());
      write_values(file.create_group("nominal"), provenance.nominal);
      write_material(file.create_group("material"), provenance.material);
      write_values(file.create_group("solver"), provenance.solver);
      write_time_series(file, series);
      write_summary(file, summary);
      file.close();
    });
  }

  ShearTimeSeries
  read_shear_series(const std::filesystem::path &path)
  {
    const hdf5::File file = hdf5::File::open(path);
    file.require_format(shear_run_format, shear_run_format_version);
    const hdf5::Group                g = file.open_group("time_series");
    std::vector<std::string>         names;
    std::vector<std::vector<double>> columns;
    std::istringstream               order(g.string_attribute("columns"));
    for (std::string name; std::getline(order, name);)
      {
        names.push_back(name);
        columns.push_back(g.read_doubles(name));
      }
    const auto shape = g.shape("profile_vx");
    return ShearTimeSeries::from_arrays(std::move(names),
                                        std::move(columns),
                                        shape.size() == 2 ? shape[1] : 0,
                                        g.read_doubles("profile_y"),
                                        g.read_doubles("profile_vx"),
                                        g.read_doubles("profile_weight"));
  }

  std::string
  shear_summary_json(const ShearSummary &s, const RunProvenance &provenance)
  {
    std::ostringstream out;
    out << "{\n  \"format\": \"cohflow shear summary\",\n"
        << "  \"format_version\": 1,\n"
        << "  \"nominal\": " << object(provenance.nominal, "  ") << ",\n"
        << "  \"material\": " << material_json(provenance.material) << ",\n"
        << "  \"solver\": " << object(provenance.solver, "  ") << ",\n"
        << "  \"steady\": {\n"
        << "    \"first_record\": " << s.steady.first << ",\n"
        << "    \"records\": " << s.steady.n << ",\n"
        << "    \"strain_start\": " << number(s.steady_strain_start) << "\n"
        << "  },\n"
        << "  \"flags\": {\n"
        << "    \"steady_state_reached\": " << boolean(s.steady.reached)
        << ",\n"
        << "    \"shear_band\": " << boolean(s.band.shear_band) << ",\n"
        << "    \"errors_converged\": " << boolean(s.errors_converged) << ",\n"
        << "    \"nlgs_steps_not_converged\": " << s.nlgs_steps_not_converged
        << "\n  },\n"
        << "  \"warnings\": [";
    const auto warnings = s.warnings();
    for (std::size_t k = 0; k < warnings.size(); ++k)
      out << (k ? ",\n    " : "\n    ") << quoted(warnings[k]);
    out << (warnings.empty() ? "],\n" : "\n  ],\n");
    out << "  \"q_over_p_mean_of_ratios\": "
        << number(s.q_over_p_mean_of_ratios) << ",\n"
        << "  \"q_over_p_of_mean_stress\": "
        << number(s.q_over_p_of_mean_stress) << ",\n"
        << "  \"profile\": {\n"
        << "    \"shear_rate\": " << number(s.profile_fit.slope) << ",\n"
        << "    \"r_squared\": " << number(s.band.r_squared) << ",\n"
        << "    \"slope_ratio\": " << number(s.band.slope_ratio) << "\n"
        << "  },\n"
        << "  \"quantities\": {";
    for (std::size_t k = 0; k < s.quantities.size(); ++k)
      {
        const auto &q = s.quantities[k];
        out << (k ? ",\n" : "\n") << "    " << quoted(q.name) << ": {"
            << "\"mean\": " << number(q.stats.mean)
            << ", \"std\": " << number(q.stats.std)
            << ", \"standard_error\": " << number(q.stats.standard_error)
            << ", \"error_converged\": " << boolean(q.stats.error_converged)
            << "}";
      }
    out << "\n  }\n}\n";
    return out.str();
  }
} // namespace cohflow::coupling
