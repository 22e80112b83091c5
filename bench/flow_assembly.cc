// The continuum's kernel: one assembly of the Newton tangent and residual
// (every cell's quadrature, the law at each point, the global matrix) at
// the converged solution, per cell. The cohesive plane (the default scene's
// law and grains, Q2, 8 coarse cells) and the cohesive channel (6 x 3
// coarse cells) at two refinements each; the solve that prepares the state
// is not timed.
//
//   bench_flow_assembly [--benchmark_filter=...]   (`cohflow bench`, Kind =
//   kernels, data/scenes/bench/kernels.prm)

#include <deal.II/base/mpi.h>

#include <continuum/flow_solver.h>
#include <coupling/rheology_registry.h>

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <utility>

namespace
{
  using namespace cohflow;

  struct Prepared
  {
    std::unique_ptr<coupling::Rheology>    law;
    std::unique_ptr<continuum::FlowSolver> solver;
  };

  /// The solved cases, one solve per case and refinement; owned by main()
  /// so that the meshes go before MPI and p4est are finalized.
  using Cache  = std::map<std::pair<bool, unsigned int>, Prepared>;
  Cache *cache = nullptr;

  continuum::FlowSolver &
  solved(bool channel, unsigned int refinements)
  {
    auto &p = (*cache)[{channel, refinements}];
    if (!p.solver)
      {
        continuum::FlowProblem       problem;
        coupling::RheologyParameters rheology;
        rheology.grains.adhesion_force            = 1.0;
        problem.discretization.global_refinements = refinements;
        problem.discretization.coarse_cells       = channel ? 3 : 8;
        if (channel)
          {
            problem.geometry.scene      = "inclined channel";
            problem.geometry.depth      = 0.04;
            problem.geometry.half_width = 0.04;
            problem.geometry.angle      = 27;
          }
        p.law    = coupling::create_rheology("cohesive mu(I)", rheology);
        p.solver = std::make_unique<continuum::FlowSolver>(problem, *p.law);
        continuum::OutputSettings output;
        output.quiet       = true;
        output.write_files = false;
        p.solver->run(output);
      }
    return *p.solver;
  }

  void
  assembly(benchmark::State &state, bool channel)
  {
    auto       &solver = solved(channel, unsigned(state.range(0)));
    std::size_t cells  = 0;
    for (auto _ : state)
      cells = solver.assemble_tangent_at_solution();
    state.counters["cells"] = double(cells);
    // Time per cell: CPU time per iteration over the cells of a pass.
    state.counters["per_cell"] =
      benchmark::Counter(double(cells),
                         benchmark::Counter::kIsIterationInvariantRate |
                           benchmark::Counter::kInvert);
  }

  void
  BM_FlowAssemblyPlane(benchmark::State &state)
  {
    assembly(state, false);
  }

  void
  BM_FlowAssemblyChannel(benchmark::State &state)
  {
    assembly(state, true);
  }
} // namespace

// Plane: 8 x 4^r cells (r 4: 2 048, r 6: 32 768); channel: 18 x 4^r
// (r 2: 288, r 4: 4 608).
BENCHMARK(BM_FlowAssemblyPlane)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FlowAssemblyChannel)
  ->Arg(2)
  ->Arg(4)
  ->Unit(benchmark::kMillisecond);

int
main(int argc, char **argv)
{
  // deal.II's MPI (and p4est) before any solver; one process.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  Cache                                    solved_cases;
  cache = &solved_cases;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
