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
    return 2.0 / 3.0 * (b * b * b - a * a * a) / (b * b - a * a);
  }

  double
  SizeDistribution::sample(std::mt19937_64 &rng) const
  {
    // std::uniform_real_distribution is implementation-defined; draw the
    // uniform variate from the raw 64-bit output so that a seed gives the
    // same sample everywhere.
    const double u = (rng() >> 11) * 0x1.0p-53;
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
