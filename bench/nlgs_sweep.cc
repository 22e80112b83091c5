// One NLGS sweep over the contacts of a sheared dense shear cell (size ratio
// 10, I = 0.1), single core: ns per contact update, with and without the
// cohesive branch (eta = 10), and the memory per particle and per contact.

#include <benchmark/benchmark.h>

#include "sheared_state.h"

namespace
{
  void
  sweep(benchmark::State &state, double eta)
  {
    const auto n_particles = static_cast<unsigned int>(state.range(0));
    auto       cell        = cohflow::bench::sheared_cell(
      cohflow::bench::benchmark_cell(n_particles, 0.1, eta));
    auto &engine = cell->engine();
    engine.prepare_contact_problem();
    for (auto _ : state)
      benchmark::DoNotOptimize(engine.sweep_once());

    const auto   n_contacts        = static_cast<double>(engine.n_contacts());
    const auto   memory            = engine.memory_use();
    const double pairs_per_contact = engine.n_pairs() / n_contacts;
    state.counters["contacts"]     = n_contacts;
    state.counters["ns_per_contact_update"] =
      benchmark::Counter(n_contacts * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate |
                           benchmark::Counter::kInvert);
    state.counters["bytes_per_particle"] =
      memory.bytes_per_body + memory.bytes_per_disk;
    state.counters["bytes_per_contact"] =
      memory.bytes_per_contact + pairs_per_contact * memory.bytes_per_pair;
  }

  /// Whole steps (prediction, detection, contact build, NLGS to tolerance
  /// 1e-3): the cost per contact update including every overhead. Repeated
  /// sweep_once() calls converge the same problem, so most later updates
  /// change nothing; this one measures real steps.
  void
  BM_ShearStep(benchmark::State &state)
  {
    const auto n_particles = static_cast<unsigned int>(state.range(0));
    auto       cell        = cohflow::bench::sheared_cell(
      cohflow::bench::benchmark_cell(n_particles, 0.1, 0.0));
    double updates = 0, sweeps = 0, steps = 0;
    for (auto _ : state)
      {
        cell->advance();
        sweeps += cell->last_step().sweeps;
        updates += double(cell->last_step().sweeps) *
                   double(cell->last_step().n_contacts);
        ++steps;
      }
    state.counters["sweeps_per_step"] = sweeps / steps;
    state.counters["ns_per_contact_update"] =
      benchmark::Counter(updates * 1e-9,
                         benchmark::Counter::kIsRate |
                           benchmark::Counter::kInvert);
  }

  void
  BM_NlgsSweep(benchmark::State &state)
  {
    sweep(state, 0.0);
  }

  void
  BM_NlgsSweepCohesive(benchmark::State &state)
  {
    sweep(state, 10.0);
  }
} // namespace

BENCHMARK(BM_ShearStep)
  ->Arg(1000)
  ->Arg(8000)
  ->Iterations(50)
  ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NlgsSweep)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NlgsSweepCohesive)
  ->Arg(1000)
  ->Arg(8000)
  ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
