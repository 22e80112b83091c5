#include <dem/size_distribution.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace cohflow::dem
{
  double
  SizeDistribution::mean_diameter() const
  {
    if (d_max == d_min)
      return d_min;
    const double a = d_min, b = d_max;
    if (law == Law::uniform_area_fraction)
      return std::log(b / a) / (1 / a - 1 / b);
    return 2.0 / 3.0 * (b * b * b - a * a * a) / (b * b - a * a);
  }

  double
  SizeDistribution::mean_square_diameter() const
  {
    const double a = d_min, b = d_max;
    if (law == Law::uniform_area_fraction && b != a)
      return (b - a) / (1 / a - 1 / b); // = a b
    return 0.5 * (a * a + b * b);
  }

  double
  SizeDistribution::sample(std::mt19937_64 &rng) const
  {
    // std::uniform_real_distribution is implementation-defined; draw the
    // uniform variate from the raw 64-bit output so that a seed gives the
    // same sample everywhere.
    const double u = (rng() >> 11) * 0x1.0p-53;
    if (law == Law::uniform_area_fraction)
      return 1 / (1 / d_min - u * (1 / d_min - 1 / d_max));
    return std::sqrt(d_min * d_min + u * (d_max * d_max - d_min * d_min));
  }

  std::vector<double>
  SizeDistribution::sample(std::size_t n, std::mt19937_64 &rng) const
  {
    std::vector<double> d(n);
    for (auto &x : d)
      x = sample(rng);
    std::sort(d.begin(), d.end(), std::greater<>());
    return d;
  }
} // namespace cohflow::dem
