// End-to-end cost of the continuum solver (design section 9): for one 2D
// scene at a range of global refinements, Newton iterations, nonlinear solve
// time and that time as a multiple of one linear solve of the same size
// (assemble the tangent at the solution + fresh AMG + CG to the linear
// tolerance from zero). Not a Google Benchmark: each point is one solve of
// seconds to minutes, timed once (wall and process CPU time).
//
//   bench_flow_scaling CASE SOLVER R_MIN R_MAX [FILE]
//
// CASE    bagnold | cohesive | strip (the cohesive plane as a periodic 2D
//         strip of 2 x 8 coarse cells) | channel (mu(I) cross-section,
//         6 x 3 coarse cells) | channel_cohesive
// SOLVER  fast (defaults: adaptive continuation, Eisenstat-Walker, AMG
//         reuse, primal-dual Newton) | baseline (the previous solver:
//         three epsilon stages, CG to 1e-8 every step, AMG rebuilt every
//         step, plain Newton) | a '+'-joined subset of ladder, exact,
//         noreuse, onemesh, plain (fast without that feature: continuation
//         only on failure, Eisenstat-Walker, AMG reuse, grid sequencing,
//         primal-dual Newton) and levelsN (N coarse meshes)
// FILE    rows are appended to it (whitespace-separated, '#' header).
//         The last columns: the final |R|/|F|, the round-off floor of the
//         final state (docs/flow.md) and whether the residual is below it.
//
// Rows go to stdout too. Run it nice'd on a quiet machine. In
// docs/performance.md the first table of the faster solver was run one case
// and refinement at a time with this program (the shipped scenes with
// `cohflow flow`); the time-vs-DoFs table and plot came from
// scripts/flow_scaling (all points to 1.2e6 DoFs at e1da388).

#include <deal.II/base/mpi.h>

#include <continuum/flow_solver.h>
#include <coupling/rheology_registry.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

namespace
{
  using namespace cohflow;

  double
  cpu_seconds()
  {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
           1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }

  struct Case
  {
    continuum::FlowProblem       problem;
    std::string                  model = "mu(I)";
    coupling::RheologyParameters rheology;
  };

  Case
  make_case(const std::string &name, unsigned int refinements)
  {
    Case  c;
    auto &g              = c.problem.geometry;
    auto &d              = c.problem.discretization;
    d.global_refinements = refinements;
    if (name == "bagnold")
      d.coarse_cells = 4;
    else if (name == "cohesive" || name == "strip")
      {
        c.model                          = "cohesive mu(I)";
        c.rheology.grains.adhesion_force = 1.0;
        d.coarse_cells                   = 8;
        d.periodic_strip                 = name == "strip";
      }
    else if (name == "channel" || name == "channel_cohesive")
      {
        g.scene      = "inclined channel";
        g.depth      = 0.04;
        g.half_width = 0.04;
        g.angle      = 27;
        // 6 x 3 coarse cells: refinement 7 gives 1.2e6 DoFs.
        d.coarse_cells = 3;
        if (name == "channel_cohesive")
          {
            c.model                          = "cohesive mu(I)";
            c.rheology.grains.adhesion_force = 1.0;
          }
      }
    else
      throw std::invalid_argument("unknown case '" + name + "'");
    return c;
  }
} // namespace

int
main(int argc, char **argv)
{
  // Also silences p4est's start-up messages.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  int                                      status = 0;
  try
    {
      if (argc < 5)
        throw std::invalid_argument(
          "usage: bench_flow_scaling CASE fast|baseline R_MIN R_MAX [FILE]");
      const std::string  name   = argv[1];
      const std::string  solver = argv[2];
      const unsigned int r0     = std::stoul(argv[3]);
      const unsigned int r1     = std::stoul(argv[4]);
      std::ofstream      file;
      if (argc > 5)
        {
          const bool fresh = !std::ifstream(argv[5]).good();
          file.open(argv[5], std::ios::app);
          if (fresh)
            file
              << "# case solver refinements dofs picard newton "
                 "newton_last_stage stages amg_setups cg_iterations "
                 "nonlinear_s one_linear_s one_linear_cg ratio cpu_ratio cpu_s "
                 "l2_error "
                 "converged nonlinear_cpu_s one_linear_cpu_s final_residual "
                 "roundoff_floor below_floor\n";
        }
      for (unsigned int r = r0; r <= r1; ++r)
        {
          Case  c        = make_case(name, r);
          auto &settings = c.problem.solver;
          for (std::size_t begin = 0; begin <= solver.size();)
            {
              const auto end = std::min(solver.find('+', begin), solver.size());
              const auto flag = solver.substr(begin, end - begin);
              begin           = end + 1;
              if (flag == "ladder" || flag == "baseline")
                settings.adaptive_continuation = false;
              if (flag == "exact" || flag == "baseline")
                settings.inexact_newton = false;
              if (flag == "noreuse" || flag == "baseline")
                settings.reuse_preconditioner = false;
              if (flag == "onemesh" || flag == "baseline")
                settings.coarse_mesh_levels = 0;
              if (flag == "plain" || flag == "baseline")
                settings.primal_dual_newton = false;
              if (flag == "residualsearch" || flag == "baseline")
                settings.line_search_on_energy = false;
              const bool levels = flag.rfind("levels", 0) == 0;
              if (levels)
                settings.coarse_mesh_levels = std::stoul(flag.substr(6));
              if (flag != "fast" && flag != "baseline" && flag != "ladder" &&
                  flag != "exact" && flag != "noreuse" && flag != "onemesh" &&
                  flag != "plain" && flag != "residualsearch" && !levels)
                throw std::invalid_argument("unknown solver flag '" + flag +
                                            "'");
            }
          const auto law = coupling::create_rheology(c.model, c.rheology);
          continuum::FlowSolver     flow(c.problem, *law);
          continuum::OutputSettings output;
          output.quiet       = true;
          output.write_files = false;
          const double cpu0  = cpu_seconds();
          const auto   s     = flow.run(output);
          const double cpu   = cpu_seconds() - cpu0;
          // Converged at the round-off floor rather than the tolerance
          // (FlowSummary::roundoff_floor; 0 when it was not evaluated).
          const bool below_floor =
            s.roundoff_floor > 0 && s.final_residual <= s.roundoff_floor;
          char row[512];
          std::snprintf(
            row,
            sizeof row,
            "%s %s %u %zu %u %u %u %u %u %u %.4g %.4g %u %.3g %.3g %.4g "
            "%.3g %d %.4g %.4g %.3g %.3g %d\n",
            name.c_str(),
            solver.c_str(),
            r,
            s.n_dofs,
            s.picard_iterations,
            s.newton_iterations,
            s.newton_iterations_last_stage,
            s.continuation_stages,
            s.amg_setups,
            s.linear_iterations,
            s.final_nonlinear_solve_time,
            s.one_linear_solve_time,
            s.one_linear_solve_iterations,
            s.final_nonlinear_solve_time / s.one_linear_solve_time,
            s.final_nonlinear_solve_cpu_time / s.one_linear_solve_cpu_time,
            cpu,
            s.reference_l2_error.value_or(std::nan("")),
            s.converged ? 1 : 0,
            s.final_nonlinear_solve_cpu_time,
            s.one_linear_solve_cpu_time,
            s.final_residual,
            s.roundoff_floor,
            below_floor ? 1 : 0);
          std::cout << row << std::flush;
          if (file)
            file << row << std::flush;
        }
    }
  catch (const std::exception &e)
    {
      std::cerr << "bench_flow_scaling: " << e.what() << std::endl;
      status = 1;
    }
  return status;
}
