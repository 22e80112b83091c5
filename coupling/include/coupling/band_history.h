#pragma once

// Where a plane-shear run shears, over its strain: the records' velocity
// profiles averaged over windows of a stated strain, the local shear rate
// of each window across the gap (centred differences between bins, over
// the window's mean rate), and per window how localized it is. A band that
// forms, wanders or dissolves shows as a picture (band_history.png, by
// `cohflow shear`); a homogeneous flow is a flat map near 1.

#include <coupling/shear_run.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  struct BandWindow
  {
    double strain = 0; ///< at the window's centre
    /// The largest local rate over the mean rate (1 for a linear profile).
    double localization = 0;
    /// Where the local rate is largest, as a fraction of the gap (0: the
    /// bottom wall).
    double peak_height = 0;
    /// The fraction of the gap where the local rate is at least half its
    /// largest value (1 for a linear profile).
    double sheared_fraction = 0;
  };

  struct BandHistory
  {
    std::vector<BandWindow> windows;
    std::size_t             n_bins = 0;
    /// Per window, per bin: local rate over the window's mean rate; NaN
    /// where a bin or its neighbours hold no solid.
    std::vector<std::vector<double>> rate;
  };

  /// Windows of @p window_strain over the whole series (transient
  /// included: a band's birth is part of the story); none if the series
  /// has no profile.
  BandHistory
  band_history(const ShearTimeSeries &series, double window_strain);

  /// Writes <png stem>.dat (one block per window) and <png stem>.gp and
  /// renders @p png: the map of local rate over (strain, height) and the
  /// localization below it. Returns an empty string or why the PNG could
  /// not be made (data and script are written anyway).
  std::string
  write_band_history_plot(const std::filesystem::path &png,
                          const BandHistory           &history,
                          const std::string           &title,
                          const std::string           &gnuplot = "gnuplot");
} // namespace cohflow::coupling
