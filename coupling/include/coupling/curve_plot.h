#pragma once

// Curves on one pair of axes as a PNG (gnuplot, coupling/gnuplot.h): the
// DEM flows' velocity profiles, the verification overlays (DEM with its
// error bars against the continuum, the plug shaded) and the local mu(I)
// test. The data and script are written next to the PNG, so that a user
// can restyle and re-render it.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  struct PlotCurve
  {
    std::string         title;
    std::vector<double> x, y;
    /// Error bars (standard errors) along x or y; empty: none.
    std::vector<double> x_error, y_error;
    bool                line   = true; ///< line; false: points
    std::string         colour = "blue";
    /// A text label beside each point (e.g. its setting); empty: none.
    std::vector<std::string> labels;
  };

  struct CurvePlot
  {
    std::string            title, x_label, y_label;
    std::vector<PlotCurve> curves;
    /// A y range shaded grey with its label (e.g. a plug), if any.
    std::optional<std::pair<double, double>> shaded_y;
    std::string                              shaded_label;
    /// Dashed horizontal lines at these y (e.g. excluded boundary layers).
    std::vector<double> y_marks;
    /// Log x axis (when the data span a decade; a linear one otherwise).
    bool log_x = false;
    /// Log y axis (likewise).
    bool log_y = false;
    /// Where the key goes (gnuplot's words).
    std::string key = "top left";
  };

  /// Writes <png stem>.dat and <png stem>.gp and renders @p png. Returns an
  /// empty string, or why the PNG could not be made (data and script are
  /// written anyway). Non-finite points are left out.
  std::string
  write_curve_plot(const std::filesystem::path &png,
                   const CurvePlot             &plot,
                   const std::string           &gnuplot = "gnuplot");
} // namespace cohflow::coupling
