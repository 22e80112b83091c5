// Neighbour-list rebuild (dem/neighbour_list.h): the cell-list pair search
// of a dense random packing of disks with the shear cell's size ratio 10
// (uniform area distribution), periodic in x, per disk. The packing is a
// random sequential placement, not a compacted sample (no cached state to
// prepare): its density and size mix are the search's cost drivers.

#include <dem/neighbour_list.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{
  struct Packing
  {
    std::vector<double>        x, y, radius;
    std::vector<std::uint32_t> body;
    std::vector<std::uint8_t>  mobile;
    double                     width = 0;
  };

  /// @p n disks, diameters 1..10 uniform in area, in a square periodic box
  /// of ~0.5 area fraction, no overlap check (the search does not care).
  Packing
  packing(std::size_t n)
  {
    std::mt19937                           random(1);
    std::uniform_real_distribution<double> u(0, 1);
    Packing                                p;
    double                                 area = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        const double d2 = 1 + (100 - 1) * u(random); // d^2 uniform: area
        p.radius.push_back(0.5 * std::sqrt(d2));
        area += M_PI * p.radius.back() * p.radius.back();
      }
    p.width = std::sqrt(area / 0.5);
    for (std::size_t k = 0; k < n; ++k)
      {
        p.x.push_back(p.width * u(random));
        p.y.push_back(p.width * u(random));
        p.body.push_back(std::uint32_t(k));
        p.mobile.push_back(1);
      }
    return p;
  }

  void
  BM_NeighbourSearch(benchmark::State &state)
  {
    const Packing p = packing(std::size_t(state.range(0)));
    const cohflow::dem::PairSearchInput input{
      p.x, p.y, p.radius, p.body, p.mobile, 0.5, p.width};
    std::size_t pairs = 0, checks = 0;
    for (auto _ : state)
      {
        const auto found = find_pairs_with_cell_list(input, &checks);
        pairs            = found.size();
        benchmark::DoNotOptimize(found.data());
      }
    state.counters["pairs"]           = double(pairs);
    state.counters["checks_per_disk"] = double(checks) / p.x.size();
    state.counters["ns_per_disk"] =
      benchmark::Counter(double(p.x.size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate |
                           benchmark::Counter::kInvert);
  }
} // namespace

BENCHMARK(BM_NeighbourSearch)
  ->Arg(1000)
  ->Arg(8000)
  ->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
