// One NLGS sweep over the contacts of a sheared dense shear cell (Np = 8000,
// size ratio 10, I = 0.1), single core: ns per contact update, with and
// without the cohesive branch, and the memory per particle and per contact.
//
// The sheared state is prepared once (generation, compaction, 0.1 strain of
// shear at tolerance 1e-3) and cached as a checkpoint in the working
// directory (nlgs_sweep_state_<Np>.bin); delete it to rebuild.

#include <dem/shear_cell.h>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

using cohflow::dem::ShearCell;
using cohflow::dem::ShearCellParameters;

namespace
{
  ShearCellParameters
  parameters(unsigned int n_particles)
  {
    ShearCellParameters p;
    p.n_particles     = n_particles;
    p.inertial_number = 0.1;
    p.time_step       = 1e-3;
    p.tolerance       = 1e-3;
    p.max_sweeps      = 500;
    return p;
  }

  std::unique_ptr<ShearCell>
  sheared_cell(unsigned int n_particles)
  {
    auto       cell = std::make_unique<ShearCell>(parameters(n_particles));
    const auto file =
      "nlgs_sweep_state_" + std::to_string(n_particles) + ".bin";
    std::ifstream cached(file, std::ios::binary);
    if (cached)
      {
        cell->load_state(cached);
        return cell;
      }
    std::cerr << "preparing a sheared state with " << n_particles
              << " disks (cached in " << file << ")\n";
    cell->prepare();
    cell->run_until(0.1);
    std::ofstream out(file, std::ios::binary);
    cell->save_state(out);
    return cell;
  }

  void
  sweep(benchmark::State &state, bool cohesive)
  {
    const auto n_particles = static_cast<unsigned int>(state.range(0));
    auto       cell        = sheared_cell(n_particles);
    auto      &engine      = cell->engine();
    if (cohesive)
      engine.enable_adhesion(10 / 3.14159265358979323846, 1e-4);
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

  void
  BM_NlgsSweep(benchmark::State &state)
  {
    sweep(state, false);
  }

  void
  BM_NlgsSweepCohesive(benchmark::State &state)
  {
    sweep(state, true);
  }
} // namespace

BENCHMARK(BM_NlgsSweep)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NlgsSweepCohesive)
  ->Arg(1000)
  ->Arg(8000)
  ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
