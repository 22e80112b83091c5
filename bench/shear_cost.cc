// Cost of shearing, single core, from a cached sheared state: CPU seconds
// per unit strain, sweeps per step and the share of steps that exhaust the
// sweep budget, at tolerance 1e-4, for I, eta and the NLGS relaxation.
// Arguments: Np, 1000 I, eta, 10 omega, alternate sweep directions (0/1),
// drop the bound on the maximum residual (0/1), sweep order (0: by index,
// 1: by height), acceleration (0: none, 1: conjugate gradient).

#include <benchmark/benchmark.h>

#include "sheared_state.h"

namespace
{
  void
  BM_ShearCost(benchmark::State &state)
  {
    auto run =
      cohflow::bench::benchmark_cell(static_cast<unsigned int>(state.range(0)),
                                     state.range(1) / 1000.0,
                                     static_cast<double>(state.range(2)));
    run.tolerance                  = 1e-4;
    run.max_sweeps                 = 2000;
    run.relaxation                 = state.range(3) / 10.0;
    run.alternate_sweep_directions = state.range(4) != 0;
    run.sweep_order                = static_cast<cohflow::dem::SweepOrder>(
      static_cast<unsigned int>(state.range(6)));
    run.acceleration = static_cast<cohflow::dem::Acceleration>(
      static_cast<unsigned int>(state.range(7)));
    auto cell = cohflow::bench::sheared_cell(run);
    if (state.range(5) != 0)
      cell->engine().settings().max_to_mean_ratio = 1e300;

    const auto   before = cell->summary();
    const double strain = cell->strain();
    for (auto _ : state)
      for (int s = 0; s < 100; ++s)
        cell->advance();
    const auto  &after    = cell->summary();
    const double steps    = double(after.steps - before.steps);
    auto         measured = after; // the histogram of the measured steps
    measured.steps -= before.steps;
    for (std::size_t k = 0; k < measured.sweeps_histogram.size(); ++k)
      measured.sweeps_histogram[k] -= before.sweeps_histogram[k];
    state.SetLabel(cohflow::dem::describe_sweep_distribution(measured));
    state.counters["strain"] = cell->strain() - strain;
    state.counters["sweeps_per_step"] =
      double(after.total_sweeps - before.total_sweeps) / steps;
    state.counters["not_converged_share"] =
      double(after.steps_not_converged - before.steps_not_converged) / steps;
    // CPU seconds per unit strain = rate counter inverted.
    state.counters["s_per_unit_strain"] =
      benchmark::Counter(cell->strain() - strain,
                         benchmark::Counter::kIsRate |
                           benchmark::Counter::kInvert);
  }
} // namespace

BENCHMARK(BM_ShearCost)
  ->Args({1000, 100, 0, 10, 0, 0, 0, 0})
  ->Args({1000, 100, 0, 10, 0, 0, 1, 0})
  ->Args({1000, 100, 0, 14, 0, 0, 1, 0})
  ->Args({1000, 100, 0, 10, 1, 0, 1, 0})
  ->Args({1000, 100, 10, 10, 0, 0, 0, 0})
  ->Args({1000, 100, 10, 10, 0, 0, 1, 0})
  ->Args({1000, 100, 10, 14, 0, 0, 1, 0})
  ->Args({1000, 10, 0, 10, 0, 0, 0, 0})
  ->Args({1000, 10, 0, 10, 0, 0, 1, 0})
  ->Args({1000, 10, 0, 14, 0, 0, 1, 0})
  ->Args({1000, 10, 10, 10, 0, 0, 0, 0})
  ->Args({1000, 10, 10, 10, 0, 0, 1, 0})
  ->Args({1000, 10, 10, 14, 0, 0, 1, 0})
  ->Args({1000, 10, 10, 8, 0, 0, 1, 0})
  // Stronger over-relaxation (docs/performance.md, "Over-relaxation").
  ->Args({1000, 100, 0, 16, 0, 0, 1, 0})
  ->Args({1000, 100, 0, 18, 0, 0, 1, 0})
  ->Args({1000, 100, 10, 16, 0, 0, 1, 0})
  ->Args({1000, 100, 10, 18, 0, 0, 1, 0})
  ->Args({1000, 10, 0, 16, 0, 0, 1, 0})
  ->Args({1000, 10, 10, 16, 0, 0, 1, 0})
  ->Args({1000, 10, 10, 18, 0, 0, 1, 0})
  // Conjugate-gradient acceleration (docs/performance.md, same section).
  ->Args({1000, 100, 0, 10, 0, 0, 1, 1})
  ->Args({1000, 100, 0, 14, 0, 0, 1, 1})
  ->Args({1000, 100, 10, 10, 0, 0, 1, 1})
  ->Args({1000, 100, 10, 14, 0, 0, 1, 1})
  ->Args({1000, 10, 0, 10, 0, 0, 1, 1})
  ->Args({1000, 10, 0, 14, 0, 0, 1, 1})
  ->Args({1000, 10, 10, 10, 0, 0, 1, 1})
  ->Args({1000, 10, 10, 14, 0, 0, 1, 1})
  ->Args({1000, 100, 10, 10, 1, 0, 1, 1})
  ->Args({1000, 10, 10, 10, 1, 0, 1, 1})
  ->Iterations(5)
  ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
