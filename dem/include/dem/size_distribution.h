#pragma once

// Polydisperse disk sizes: diameters in [dmin, dmax] under one of the two
// readings of the paper's "uniform distribution of particle volumes".

#include <dem/enum_names.h>

#include <array>
#include <random>
#include <vector>

namespace cohflow::dem
{
  struct SizeDistribution
  {
    enum class Law
    {
      /// Each particle's area is uniform on [pi dmin^2/4, pi dmax^2/4]:
      /// most particles are large (<d> = 6.7 dmin at dmax = 10 dmin).
      uniform_area,
      /// Equal total area per diameter interval (number density ~ d^-2),
      /// the "uniform distribution by volume fraction" of Voivret et al.
      /// (2007): most particles are small (<d> = 2.6 dmin at 10 dmin).
      uniform_area_fraction
    };

    double d_min = 1.0;
    double d_max = 10.0;
    Law    law   = Law::uniform_area;

    /// Number-mean diameter <d> (closed form).
    double
    mean_diameter() const;

    /// Number-mean <d^2> (closed form).
    double
    mean_square_diameter() const;

    /// Inverse-CDF sample from one uniform variate.
    double
    sample(std::mt19937_64 &rng) const;

    /// @p n diameters, sorted from the largest down (large disks first
    /// makes random deposition pack better).
    std::vector<double>
    sample(std::size_t n, std::mt19937_64 &rng) const;
  };

  /// "uniform area" / "uniform area fraction": the parameter-file names.
  template <>
  struct EnumNames<SizeDistribution::Law>
  {
    static constexpr const char *noun = "size distribution";
    static constexpr std::array<NamedValue<SizeDistribution::Law>, 2>
    rows()
    {
      return {{{SizeDistribution::Law::uniform_area, "uniform area"},
               {SizeDistribution::Law::uniform_area_fraction,
                "uniform area fraction"}}};
    }
  };
} // namespace cohflow::dem
