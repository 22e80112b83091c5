#pragma once

// The steady velocity profile of a plane-shear run as a picture: the
// time-averaged v_x(y) of the steady window (height up, as in the cell),
// the least-squares line inside the control volume (its slope is the
// measured shear rate), the control volume's edges and the shear-band
// verdict. A band, or wall slip, shows at a glance.

#include <coupling/shear_run.h>

#include <filesystem>
#include <string>

namespace cohflow::coupling
{
  /// gnuplot data: one row per profile bin with solid in it: y, v_x,
  /// solid area.
  std::string
  profile_plot_data(const ShearSummary &summary);

  /// Writes <png stem>.dat and <png stem>.gp and renders @p png. Returns an
  /// empty string, or why the PNG could not be made (the data and script
  /// are written anyway).
  std::string
  write_profile_plot(const std::filesystem::path &png,
                     const ShearSummary          &summary,
                     const std::string           &title,
                     const std::string           &gnuplot = "gnuplot");
} // namespace cohflow::coupling
