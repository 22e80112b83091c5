// `cohflow verify case.prm`: the continuum against the same flow in DEM.
// Runs (or reuses) the DEM flow the case's scene implies, runs the
// continuum on that layer with the case's rheology, and compares them
// (coupling/verification.h): L2 error of u in the sheared region, flux,
// surface or centre velocity, plug; where the DEM's local (I, eta) leave
// the law's table; the local mu(I) test of the DEM's own stresses against
// the law. Writes verify.json, verify.txt, comparison.csv, overlay.png and
// local_mu.png, with the DEM run in dem/ and the continuum run in
// continuum/.

#include <deal.II/base/mpi.h>

#include <continuum/flow_solver.h>
#include <coupling/curve_plot.h>
#include <coupling/gravity_flow_output.h>
#include <coupling/json.h>
#include <coupling/output_directory.h>
#include <coupling/verification.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "dem_flow_run.h"
#include "interrupt.h"
#include "parameter_file.h"
#include "verb.h"
#include "verify_case.h"

namespace cohflow::apps
{
  namespace
  {
    /// The DEM's local rheology at one profile point, and the law's there.
    struct LocalPoint
    {
      double z = 0, I = 0, I_se = 0, eta = 0, mu = 0, mu_se = 0;
      /// sigma_xy / sigma_yy: tan(theta) everywhere in a steady plane flow
      /// (the momentum balance the coarse graining must honour).
      double tau_over_sigma_yy = 0, tau_over_sigma_yy_se = 0;
      double mu_law  = 0;
      bool   covered = true; ///< inside the law's table (or a closed form)
    };

    struct DemResult
    {
      coupling::CoarseGrainedProfile profile;
      std::string                    summary_json;
      double                         depth = 0, packing = 0, cpu = 0;
      std::string                    status;
      double                         averaged_time = 0; // t0
      bool                           reused        = false;
    };

    std::string
    read_text(const std::filesystem::path &file)
    {
      std::ifstream in(file);
      if (!in)
        throw coupling::OutputError("cannot read " + file.string());
      std::ostringstream out;
      out << in.rdbuf();
      return out.str();
    }

    class Verification
    {
    public:
      Verification(const VerifyParameters &parameters,
                   const RunContext       &context)
        : parameters(parameters)
        , context(context)
        , d(parameters.flow.grains.grains.diameter)
        , velocity_scale(std::sqrt(parameters.flow.scene.geometry.gravity * d))
      {}

      int
      execute()
      {
        if (!obtain_dem())
          return interrupted_exit_code();
        run_continuum();
        compare();
        write_results();
        return continuum_summary.converged ? 0 : 1;
      }

    private:
      const VerifyParameters     &parameters;
      const RunContext           &context;
      const double                d, velocity_scale;
      DemResult                   dem;
      continuum::FlowSummary      continuum_summary;
      coupling::ContinuumProfile  continuum;
      coupling::ProfileComparison comparison;
      std::vector<LocalPoint>     local;
      std::size_t                 n_uncovered = 0;

      std::ostream &
      log()
      {
        return std::cout;
      }

      /// How the parameters of the DEM flow in @p dir differ from this
      /// case's ("" when they agree; an entry added since it ran agrees at
      /// its default).
      std::string
      differences_from(const std::filesystem::path &dir) const
      {
        return parameter_differences(read_text(dir / "parameters.prm"),
                                     parameters.dem_parameters_text,
                                     parameters.dem_defaults_text);
      }

      /// A finished dem-flow directory with this case's DEM parameters.
      bool
      finished_here(const std::filesystem::path &dir) const
      {
        return std::filesystem::exists(dir / "summary.json") &&
               !std::filesystem::exists(dir / "checkpoint.bin") &&
               std::filesystem::exists(dir / "parameters.prm") &&
               differences_from(dir).empty();
      }

      bool
      obtain_dem()
      {
        std::filesystem::path dir = parameters.verification.dem_result;
        if (!dir.empty())
          {
            if (!std::filesystem::exists(dir / "summary.json") ||
                std::filesystem::exists(dir / "checkpoint.bin"))
              {
                const auto prm = context.output.file("dem_flow.prm");
                coupling::write_text_atomically(prm,
                                                parameters.dem_parameters_text);
                throw coupling::OutputError(
                  "DEM result " + dir.string() +
                  " does not hold a finished dem-flow run; make it with: "
                  "cohflow dem-flow " +
                  prm.string() + " --output " + dir.string() +
                  " (add --resume to continue one), or clear "
                  "Verification/DEM result to run the DEM flow in " +
                  (context.output.path() / "dem").string());
              }
            if (const auto differ = differences_from(dir); !differ.empty())
              throw coupling::OutputError(
                "DEM result " + dir.string() +
                " was run with other parameters than this case's DEM flow: " +
                differ + "; clear Verification/DEM result to run it here");
            dem.reused = true;
          }
        else
          {
            dir = context.output.path() / "dem";
            std::filesystem::create_directories(dir);
            dem.reused = finished_here(dir);
            if (!dem.reused)
              {
                coupling::write_text_atomically(dir / "parameters.prm",
                                                parameters.dem_parameters_text);
                DemFlowRun run(parameters.dem,
                               dir,
                               context.output.resuming(),
                               context.quiet);
                if (!run.execute(parameters.dem_parameters_text))
                  {
                    std::cerr << "cohflow verify: interrupted in the DEM "
                                 "flow; continue with: "
                              << resume_command("verify",
                                                context.parameter_file,
                                                context.output.path())
                              << std::endl;
                    return false;
                  }
              }
          }
        if (!context.quiet)
          log() << "verify: DEM flow " << (dem.reused ? "reused from " : "in ")
                << dir.string() << std::endl;
        dem.profile      = coupling::read_profile_csv(dir / "profile.csv");
        dem.summary_json = read_text(dir / "summary.json");
        using coupling::json::find_number;
        dem.depth =
          find_number(dem.summary_json,
                      parameters.verification.rules.chute ? "gap" :
                                                            "equivalent_depth");
        dem.packing = find_number(dem.summary_json, "bulk_packing_fraction");
        dem.cpu     = find_number(dem.summary_json, "cpu_seconds");
        dem.status  = coupling::json::find_string(dem.summary_json, "status");
        dem.averaged_time = find_number(dem.summary_json, "averaged_time");
        return true;
      }

      /// The continuum on the DEM's layer: its depth (or gap) and packing.
      void
      run_continuum()
      {
        auto  problem = parameters.flow.problem();
        auto &g       = problem.geometry;
        if (parameters.verification.rules.chute)
          g.half_width = 0.5 * dem.depth * d;
        else
          g.depth = dem.depth * d;
        g.packing_fraction = dem.packing;
        if (!context.quiet)
          log() << "verify: continuum on the DEM layer: "
                << (parameters.verification.rules.chute ? "half width " :
                                                          "depth ")
                << (parameters.verification.rules.chute ? g.half_width :
                                                          g.depth)
                << " m, packing fraction " << g.packing_fraction << std::endl;
        const auto dir = context.output.path() / "continuum";
        std::filesystem::create_directories(dir);
        continuum::FlowSolver solver(problem, *parameters.flow.law);
        continuum_summary = solver.run({dir, context.quiet, true});

        const double offset =
          parameters.verification.rules.chute ? g.half_width : 0.0;
        for (const auto &point : continuum_summary.profile)
          {
            continuum.z.push_back((point.s + offset) / d);
            continuum.u.push_back(point.u / velocity_scale);
          }
        continuum.depth          = dem.depth;
        continuum.plug_thickness = continuum_summary.plug_thickness / d;
      }

      void
      compare()
      {
        const auto &rules         = parameters.verification.rules;
        comparison                = coupling::compare_profiles(dem.profile,
                                                continuum,
                                                rules,
                                                dem.averaged_time);
        const auto  &law          = *parameters.flow.law;
        const auto  &p            = dem.profile;
        const bool   has_eta      = p.has("adhesion_index");
        const double weight_scale = parameters.flow.grains.grains.density *
                                    parameters.flow.scene.geometry.gravity * d;
        for (std::size_t k = 0; k < p.y.size(); ++k)
          {
            if (p.y[k] < comparison.z_low || p.y[k] > comparison.z_high)
              continue;
            LocalPoint l;
            l.z     = p.y[k];
            l.I     = p.column("inertial_number").value[k];
            l.I_se  = p.column("inertial_number").standard_error[k];
            l.mu    = p.column("mu").value[k];
            l.mu_se = p.column("mu").standard_error[k];
            l.eta   = has_eta ? p.column("adhesion_index").value[k] : 0.0;
            l.tau_over_sigma_yy = p.column("tau_over_sigma_yy").value[k];
            l.tau_over_sigma_yy_se =
              p.column("tau_over_sigma_yy").standard_error[k];
            const double pressure = p.column("p").value[k] * weight_scale;
            if (!(std::isfinite(l.I) && pressure > 0))
              continue;
            law.reset_coverage();
            l.mu_law =
              law.at_inertial_number(l.I, pressure).shear_stress / pressure;
            const auto c = law.coverage();
            l.covered    = !c.tracked || c.n_inside == c.n_queries;
            n_uncovered += l.covered ? 0 : 1;
            local.push_back(l);
          }
        law.reset_coverage();
      }

      std::string
      json() const
      {
        using coupling::json::number;
        using coupling::json::quoted;
        const auto        &c = comparison;
        std::ostringstream out;
        out << "{\n  \"format\": \"cohflow verify summary\",\n"
            << "  \"format_version\": 1,\n"
            << "  \"scene\": " << quoted(continuum_summary.scene) << ",\n"
            << "  \"rheology\": " << quoted(continuum_summary.rheology)
            << ",\n  \"material\": " << quoted(continuum_summary.material)
            << ",\n  \"dem_status\": " << quoted(dem.status) << ",\n"
            << "  \"dem_reused\": " << coupling::json::boolean(dem.reused)
            << ",\n  \"dem_cpu_seconds\": " << number(dem.cpu) << ",\n"
            << "  \"continuum_converged\": "
            << coupling::json::boolean(continuum_summary.converged) << ",\n"
            << "  \"continuum_wall_seconds\": "
            << number(continuum_summary.wall_time) << ",\n"
            << "  \"units\": \"d, sqrt(g d)\",\n"
            << "  \"depth\": " << number(dem.depth) << ",\n"
            << "  \"packing_fraction\": " << number(dem.packing) << ",\n"
            << "  \"sheared_region\": [" << number(c.z_low) << ", "
            << number(c.z_high) << "],\n"
            << "  \"points\": " << c.n_points << ",\n"
            << "  \"dem_at_rest\": " << coupling::json::boolean(c.dem_at_rest)
            << ",\n  \"continuum_at_rest\": "
            << coupling::json::boolean(c.continuum_at_rest) << ",\n"
            << "  \"l2_error\": " << number(c.l2_error) << ",\n"
            << "  \"flux_dem\": " << number(c.flux_dem) << ",\n"
            << "  \"flux_continuum\": " << number(c.flux_continuum) << ",\n"
            << "  \"flux_error\": " << number(c.flux_error) << ",\n"
            << "  \"velocity_name\": "
            << quoted(continuum_summary.names.velocity) << ",\n"
            << "  \"velocity_dem\": " << number(c.velocity_dem) << ",\n"
            << "  \"velocity_continuum\": " << number(c.velocity_continuum)
            << ",\n  \"velocity_error\": " << number(c.velocity_error) << ",\n"
            << "  \"slip_dem\": " << number(c.slip_dem) << ",\n"
            << "  \"sheared_velocity_error\": "
            << number(c.sheared_velocity_error) << ",\n"
            << "  \"plug_name\": " << quoted(continuum_summary.names.plug)
            << ",\n  \"plug_dem\": " << number(c.plug_dem) << ",\n"
            << "  \"plug_continuum\": " << number(c.plug_continuum) << ",\n"
            << "  \"local_points\": " << local.size() << ",\n"
            << "  \"local_points_outside_table\": " << n_uncovered << "\n}\n";
        return out.str();
      }

      std::string
      text() const
      {
        const auto        &c = comparison;
        std::ostringstream out;
        out << std::setprecision(4)
            << "cohflow verify: " << continuum_summary.scene << ", rheology '"
            << continuum_summary.rheology << "'\n"
            << "DEM: " << dem.status << (dem.reused ? " (reused)" : "") << ", "
            << dem.cpu << " CPU s; depth " << dem.depth
            << " d, packing fraction " << dem.packing << "\n"
            << "sheared region z in [" << c.z_low << ", " << c.z_high << "] d, "
            << c.n_points << " points\n"
            << rest_text() << "relative L2 error of u: " << c.l2_error << "\n"
            << "flux: DEM " << c.flux_dem << ", continuum " << c.flux_continuum
            << " (" << 100 * c.flux_error << " %)\n"
            << continuum_summary.names.velocity << ": DEM " << c.velocity_dem
            << ", continuum " << c.velocity_continuum << " ("
            << 100 * c.velocity_error << " %)\n"
            << "wall slip: DEM " << c.slip_dem
            << " (the continuum's walls do not slip); above it: DEM "
            << c.velocity_dem - c.slip_dem << ", continuum "
            << c.velocity_continuum << " (" << 100 * c.sheared_velocity_error
            << " %)\n"
            << continuum_summary.names.plug << ": DEM " << c.plug_dem
            << " d, continuum " << c.plug_continuum << " d\n"
            << "local mu(I) test: " << local.size() << " points, "
            << n_uncovered << " outside the law's table";
        if (!local.empty())
          {
            double worst = 0;
            for (const auto &l : local)
              worst = std::max(worst, std::abs(l.mu_law - l.mu));
            out << "; largest |mu_law - mu_DEM| " << worst;
          }
        out << "\n" << outside_table_text();
        if (!continuum_summary.converged)
          out << "warning: the continuum did not converge: "
              << continuum_summary.diagnosis << "\n";
        if (dem.status != "steady, averaged")
          out << "warning: the DEM flow is " << dem.status << "\n";
        return out.str();
      }

      /// What the rest rule (coupling/verification.h) says, if a layer is
      /// at rest: relative errors against a DEM layer at rest are nan.
      std::string
      rest_text() const
      {
        const auto &c = comparison;
        if (!c.dem_at_rest && !c.continuum_at_rest)
          return "";
        std::ostringstream rule_text;
        rule_text << " (its grains move less than "
                  << parameters.verification.rules.rest_displacement
                  << " d over the DEM's averaging time)";
        const std::string rule = rule_text.str();
        if (c.dem_at_rest && c.continuum_at_rest)
          return "both layers are at rest" + rule + ": they agree\n";
        if (c.dem_at_rest)
          return "DISAGREE: the DEM layer is at rest" + rule +
                 " and the continuum flows (relative errors undefined)\n";
        return "DISAGREE: the continuum is at rest" + rule +
               " and the DEM layer flows\n";
      }

      /// Where the DEM's local (I, eta) leave the law's table: the continuum
      /// extrapolates there.
      std::string
      outside_table_text() const
      {
        if (n_uncovered == 0)
          return "";
        const double inf = std::numeric_limits<double>::infinity();
        double z[2] = {inf, -inf}, I[2] = {inf, -inf}, eta[2] = {inf, -inf};
        for (const auto &l : local)
          if (!l.covered)
            for (auto [range, v] :
                 {std::pair{z, l.z}, std::pair{I, l.I}, std::pair{eta, l.eta}})
              {
                range[0] = std::min(range[0], v);
                range[1] = std::max(range[1], v);
              }
        std::ostringstream out;
        out << std::setprecision(4) << "outside the table (the continuum "
            << "extrapolates): z in [" << z[0] << ", " << z[1] << "] d, I in ["
            << I[0] << ", " << I[1] << "], eta in [" << eta[0] << ", " << eta[1]
            << "]\n";
        return out.str();
      }

      std::string
      comparison_csv() const
      {
        std::ostringstream out;
        out << std::setprecision(10)
            << "z,u_dem,u_dem_se,u_continuum,I_dem,eta_dem,mu_dem,mu_dem_se,"
               "tau_over_sigma_yy_dem,mu_law,inside_table\n";
        const auto &p          = dem.profile;
        std::size_t next_local = 0;
        for (std::size_t k = 0; k < p.y.size(); ++k)
          {
            out << p.y[k] << ',' << p.column("u_x").value[k] << ','
                << p.column("u_x").standard_error[k] << ','
                << coupling::continuum_velocity(continuum, p.y[k]);
            if (next_local < local.size() && local[next_local].z == p.y[k])
              {
                const auto &l = local[next_local++];
                out << ',' << l.I << ',' << l.eta << ',' << l.mu << ','
                    << l.mu_se << ',' << l.tau_over_sigma_yy << ',' << l.mu_law
                    << ',' << int(l.covered);
              }
            else
              out << ",,,,,,,";
            out << '\n';
          }
        return out.str();
      }

      std::string
      write_plots() const
      {
        const auto        &p = dem.profile;
        std::ostringstream title;
        title << continuum_summary.scene << ": DEM against continuum ("
              << continuum_summary.rheology << "), L2 " << std::setprecision(3)
              << comparison.l2_error;
        coupling::CurvePlot overlay;
        overlay.title   = title.str();
        overlay.x_label = "u  [sqrt(g d)]";
        overlay.y_label = "z  [d]";
        coupling::PlotCurve dem_curve;
        dem_curve.title   = "DEM, coarse-grained (+- standard error)";
        dem_curve.x       = p.column("u_x").value;
        dem_curve.y       = p.y;
        dem_curve.x_error = p.column("u_x").standard_error;
        coupling::PlotCurve continuum_curve;
        continuum_curve.title  = "continuum";
        continuum_curve.x      = continuum.u;
        continuum_curve.y      = continuum.z;
        continuum_curve.colour = "red";
        overlay.curves         = {dem_curve, continuum_curve};
        overlay.y_marks        = {comparison.z_low, comparison.z_high};
        if (comparison.plug_continuum > 0)
          {
            overlay.shaded_label = "continuum plug";
            overlay.shaded_y =
              parameters.verification.rules.chute ?
                std::make_pair(0.5 * dem.depth - comparison.plug_continuum,
                               0.5 * dem.depth + comparison.plug_continuum) :
                std::make_pair(dem.depth - comparison.plug_continuum,
                               dem.depth);
          }
        std::string problem =
          coupling::write_curve_plot(context.output.file("overlay.png"),
                                     overlay);

        coupling::CurvePlot mu;
        mu.title = "local mu(I): the DEM's coarse-grained q/p against the law";
        mu.x_label = "local I";
        mu.y_label = "mu = q/p";
        mu.log_x   = true;
        coupling::PlotCurve dem_mu, law_mu, balance;
        dem_mu.title   = "DEM q/p (+- standard error)";
        balance.title  = "DEM sigma_xy/sigma_yy (tan(theta) on a steady plane)";
        balance.colour = "gray50";
        law_mu.title   = "law at the DEM's local (I, eta)";
        law_mu.line    = false;
        law_mu.colour  = "red";
        for (const auto &l : local)
          {
            dem_mu.x.push_back(l.I);
            dem_mu.y.push_back(l.mu);
            dem_mu.y_error.push_back(l.mu_se);
            law_mu.x.push_back(l.I);
            law_mu.y.push_back(l.mu_law);
            balance.x.push_back(l.I);
            balance.y.push_back(std::abs(l.tau_over_sigma_yy));
            balance.y_error.push_back(l.tau_over_sigma_yy_se);
          }
        mu.curves = {dem_mu, law_mu, balance};
        const std::string mu_problem =
          coupling::write_curve_plot(context.output.file("local_mu.png"), mu);
        return problem.empty() ? mu_problem : problem;
      }

      void
      write_results()
      {
        coupling::write_text_atomically(context.output.file("comparison.csv"),
                                        comparison_csv());
        coupling::write_text_atomically(context.output.file("verify.txt"),
                                        text());
        const std::string plot_problem = write_plots();
        coupling::write_text_atomically(context.output.file("verify.json"),
                                        json());
        if (!context.quiet)
          log() << text() << "outputs in " << context.output.path().string()
                << ": verify.txt, verify.json, comparison.csv, overlay.png, "
                   "local_mu.png, dem/, continuum/"
                << std::endl;
        if (!plot_problem.empty())
          std::cerr << "cohflow verify: warning: no picture: " << plot_problem
                    << std::endl;
        if (!continuum_summary.converged)
          std::cerr << "cohflow verify: the continuum did not converge: "
                    << continuum_summary.diagnosis << std::endl;
      }
    };

    class VerifyVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "verify";
      }

      std::vector<std::string>
      owned_files() const override
      {
        // Not dem/: a finished DEM flow there is reused when its parameters
        // are this case's (and rerun when not), so --force keeps the
        // expensive half.
        return {"verify.json",
                "verify.txt",
                "comparison.csv",
                "overlay.*",
                "local_mu.*",
                "continuum/"};
      }

      std::string
      summary() const override
      {
        return "the continuum against the same flow in DEM: profiles, flux, "
               "plug, local mu(I)";
      }

      bool
      can_resume() const override
      {
        return true;
      }

      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        return std::filesystem::exists(output.file("verify.json"));
      }

      bool
      stops_on_signal() const override
      {
        return true;
      }

      bool
      serial() const override
      {
        return true;
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        VerifyParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
      }

      int
      run(const RunContext &context) override
      {
        try
          {
            Verification verification(parameters, context);
            return verification.execute();
          }
        catch (const coupling::OutputError &e)
          {
            std::cerr << "cohflow: " << e.what() << std::endl;
            return 2;
          }
        catch (const std::runtime_error &e)
          {
            std::cerr << "cohflow verify: " << e.what() << std::endl;
            return 2;
          }
      }

    private:
      VerifyParameters parameters;
    };
  } // namespace

  std::unique_ptr<Verb>
  make_verify_verb()
  {
    return std::make_unique<VerifyVerb>();
  }
} // namespace cohflow::apps
