// `cohflow flow scene.prm`: a fully developed continuum flow in a scene
// chosen by name (continuum/flow_scene.h) with the rheology chosen by name.
#include <deal.II/base/mpi.h>

#include <continuum/flow_scene.h>
#include <continuum/flow_solver.h>
#include <coupling/rheology_table.h>
#include <coupling/run_cost.h>
#include <coupling/timing.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "flow_parameters.h"
#include "on_the_fly_flow.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    /// Relative L2 distance from its reference above which a converged
    /// solution is said to disagree with it. The shipped scenes and the
    /// verification tests are within 1e-3 (docs/flow.md); an absurd
    /// Regularization (1e6) converged 2e4 away and said only "converged".
    constexpr double reference_disagreement = 1e-2;

    /// The warning for a converged solution far from its reference, or "".
    std::string
    disagreement(const continuum::FlowSummary &s)
    {
      if (!s.reference_l2_error ||
          !(*s.reference_l2_error > reference_disagreement))
        return "";
      std::ostringstream out;
      out << "cohflow flow: warning: converged, but " << std::setprecision(3)
          << *s.reference_l2_error << " (relative L2) from its reference ("
          << s.reference << "), more than " << reference_disagreement
          << ": the solution is not this flow's; check Nonlinear "
             "solver/Regularization (epsilon = "
          << s.epsilon << " 1/s) and the mesh";
      return out.str();
    }

    class FlowVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "flow";
      }

      std::vector<std::string>
      owned_files() const override
      {
        return {"summary.json",
                "summary.txt",
                "cost.json",
                "coverage.json",
                "profile.*",
                "solution.pvd",
                "solution_*",
                "on_the_fly.json",
                "cells/"};
      }

      /// Where resuming matters, on the fly: the table keeps every
      /// finished cell and OUTPUT/cells/ the checkpoints of the running
      /// ones. Any other flow is solved again (seconds).
      bool
      can_resume() const override
      {
        return true;
      }

      /// The results are written and no cell has a checkpoint left.
      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        if (!std::filesystem::exists(output.file("summary.json")))
          return false;
        const auto cells = output.file("cells");
        if (std::filesystem::is_directory(cells))
          for (const auto &entry : std::filesystem::directory_iterator(cells))
            if (entry.path().extension() == ".checkpoint")
              return false;
        return true;
      }

      std::string
      summary() const override
      {
        return "continuum cohesive mu(I) flow: " +
               continuum::scene_name_list(", ");
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        FlowParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
      }

      int
      run(const RunContext &context) override
      {
        const auto        start     = coupling::Clock::now();
        const double      cpu_start = coupling::process_cpu_seconds();
        const int         code      = solve(context);
        coupling::RunCost cost;
        cost.cpu_seconds = dealii::Utilities::MPI::sum(
          coupling::process_cpu_seconds() - cpu_start, MPI_COMM_WORLD);
        cost.wall_seconds = coupling::seconds_since(start);
        cost.ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
        cost.calibration_cpu_seconds = calibration_cpu_seconds();
        if (code != 2 &&
            dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
          coupling::write_run_cost(context.output.file("cost.json"), cost);
        return code;
      }

    private:
      FlowParameters parameters;

      /// What the DEM cells behind the law's table cost (0: closed form).
      double
      calibration_cpu_seconds() const
      {
        const auto &model = parameters.rheology.model;
        if (model.rfind("DEM table", 0) != 0)
          return 0;
        return coupling::total_cpu_seconds(
          coupling::read_table(parameters.rheology.table.file));
      }

      int
      solve(const RunContext &context)
      {
        if (parameters.rheology.model == "on the fly")
          {
            try
              {
                return OnTheFlyCalibration(parameters, context).run();
              }
            catch (const std::exception &e) // thrown on every rank
              {
                if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) ==
                    0)
                  std::cerr << "cohflow flow: on the fly: " << e.what()
                            << std::endl;
                return 1; // the run had started: parameters.prm is written
              }
          }
        // The solver writes the law's coverage (a table's) with the
        // summary; the reference profile and the flow-curve checks do not
        // count as queries (UncountedQueries): the coverage is the solve's.
        continuum::FlowSolver solver(parameters.problem(), *parameters.law);
        const auto            result =
          solver.run({context.output.path(), context.quiet, true});
        const bool root =
          dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
        if (!context.quiet && root)
          std::cout << "outputs in " << context.output.path().string()
                    << ": profile.png, profile.csv, summary.json, "
                       "summary.txt, solution.pvd"
                    << std::endl;
        if (result.converged)
          {
            if (const auto w = disagreement(result); root && !w.empty())
              std::cerr << w << std::endl;
            return 0;
          }
        // Exit 1 says why, also under --quiet (the diagnosis names the
        // residual reached, a stagnation, a flow curve without a steady
        // flow).
        if (root)
          std::cerr << "cohflow flow: not converged: " << result.diagnosis
                    << std::endl;
        return 1;
      }
    };
  } // namespace

  std::unique_ptr<Verb>
  make_flow_verb()
  {
    return std::make_unique<FlowVerb>();
  }
} // namespace cohflow::apps
