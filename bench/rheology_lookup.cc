// Rheology look-ups per second, as the continuum solver makes them (one per
// quadrature point and Newton step): tau and dtau/dI at (I, p) for the
// closed-form cohesive mu(I) law and for the shipped DEM table
// (interpolated, the README's default law). Queries sweep I over 1e-4..1
// in log steps and p over a decade, so the table's cell search is not
// always the same cell.

#include <coupling/rheology_registry.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace
{
  std::unique_ptr<cohflow::coupling::Rheology>
  law(int which)
  {
    cohflow::coupling::RheologyParameters parameters;
    parameters.grains.adhesion_force = 1.0;
    if (which == 0)
      return cohflow::coupling::create_rheology("cohesive mu(I)", parameters);
    parameters.table.file =
      COHFLOW_SOURCE_DIR "/data/rheology/paper_np1000_history/table.h5";
    return cohflow::coupling::create_rheology("DEM table", parameters);
  }

  void
  BM_RheologyLookup(benchmark::State &state)
  {
    const auto          rheology = law(int(state.range(0)));
    std::vector<double> I, p;
    for (int k = 0; k < 256; ++k)
      {
        I.push_back(std::pow(10.0, -4 + 4.0 * k / 255));
        p.push_back(10 + 90.0 * ((k * 37) % 256) / 255);
      }
    for (auto _ : state)
      for (std::size_t k = 0; k < I.size(); ++k)
        benchmark::DoNotOptimize(rheology->at_inertial_number(I[k], p[k]));
    state.SetItemsProcessed(state.iterations() * I.size());
    state.SetLabel(rheology->name());
  }
} // namespace

// 0: closed-form cohesive mu(I), 1: the shipped DEM table.
BENCHMARK(BM_RheologyLookup)->Arg(0)->Arg(1);
BENCHMARK_MAIN();
