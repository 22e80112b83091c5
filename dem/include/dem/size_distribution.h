#pragma once

// Polydisperse disk sizes as in the paper: diameters in [dmin, dmax] with a
// uniform distribution of particle areas (2D volumes).

#include <random>
#include <vector>

namespace cohflow::dem
{
  struct SizeDistribution
  {
    double d_min = 1.0;
    double d_max = 10.0;

    /// Mean diameter of the distribution (closed form):
    /// <d> = (2/3) (dmax^3 - dmin^3) / (dmax^2 - dmin^2).
    double
    mean_diameter() const;

    /// Inverse-CDF sample: d = sqrt(dmin^2 + u (dmax^2 - dmin^2)).
    double
    sample(std::mt19937_64 &rng) const;

    /// @p n diameters, sorted from the largest down (large disks first
    /// makes random deposition pack better).
    std::vector<double>
    sample(std::size_t n, std::mt19937_64 &rng) const;
  };
} // namespace cohflow::dem
