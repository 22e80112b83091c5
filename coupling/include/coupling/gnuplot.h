#pragma once

// Renders a PNG with gnuplot (Debian package gnuplot-nox, pngcairo
// terminal) from a script next to it, atomically: gnuplot writes a
// temporary file that is renamed onto the PNG, so a failed or interrupted
// plot never leaves a broken picture. The script reads the output name from
// the variable `outfile` (`gnuplot -e "outfile='x.png'" script.gp`), so a
// user can re-render it by hand.

#include <filesystem>
#include <functional>
#include <string>

namespace cohflow::coupling
{
  /// Runs @p gnuplot on @p script from @p png's directory; its output goes
  /// to <png stem>.log there. Throws std::runtime_error when gnuplot is not
  /// installed or fails (with its first complaint and the log's name), and
  /// WriteError when the picture it wrote stops short (gnuplot exits 0 on
  /// a full disk); @p png is then untouched.
  void
  render_png(const std::filesystem::path &png,
             const std::filesystem::path &script,
             const std::string           &gnuplot = "gnuplot");

  /// A figure beside its sources: @p data as <png stem>.dat, the script
  /// that @p script makes for that data file's name as <png stem>.gp (both
  /// written atomically), then render_png(). Returns an empty string, or
  /// why a file or the PNG could not be made.
  std::string
  write_gnuplot_figure(
    const std::filesystem::path                                    &png,
    const std::string                                              &data,
    const std::function<std::string(const std::string &data_file)> &script,
    const std::string                                              &gnuplot);
} // namespace cohflow::coupling
