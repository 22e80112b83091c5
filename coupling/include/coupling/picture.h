#pragma once

// A picture of a sheared packing in the style of the paper's Fig. 2:
// contact (branch) lines with a thickness proportional to the normal force,
// adhesive contacts (tension) in red, wall disks black, the other disks as
// thin grey outlines. Written as a gnuplot data file and script next to
// the PNG, then rendered with gnuplot's pngcairo terminal.

#include <dem/snapshot.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <utility>

namespace cohflow::coupling
{
  /// Per-contact mean forces over successive snapshots (the steps of the
  /// last record interval): one step's network in contact dynamics is
  /// intermittent and draws only a few chains; the mean over an interval
  /// shows the network the stress comes from.
  class ForceNetworkAverage
  {
  public:
    void
    add(const dem::Snapshot &snapshot);

    std::size_t
    n() const
    {
      return count;
    }

    /// @p last with each contact's forces replaced by the mean over the
    /// added snapshots of the same pair (pairs absent from @p last are
    /// dropped: they have separated). @p last itself if nothing was added.
    dem::Snapshot
    applied_to(const dem::Snapshot &last) const;

  private:
    std::unordered_map<std::uint64_t, std::pair<double, double>> sums;
    std::size_t                                                  count = 0;
  };

  struct PictureOptions
  {
    unsigned int width_pixels = 1600;
    /// Line width (gnuplot units) of the largest |normal force|.
    double max_line_width = 8.0;
    /// Forces are drawn in this many width classes.
    unsigned int n_classes = 12;
    std::string  title;
    std::string  gnuplot = "gnuplot";
  };

  /// gnuplot data: index 0 free disks (x y r), 1 wall disks, then one
  /// block per drawn force class (x y dx dy), periodic images included.
  std::string
  force_picture_data(const dem::Snapshot &snapshot, const PictureOptions &o);

  /// Writes <png stem>.dat and <png stem>.gp and renders @p png with
  /// gnuplot. Returns an empty string, or why the PNG could not be made
  /// (gnuplot missing or failing); the data and script are written anyway.
  std::string
  write_force_picture(const std::filesystem::path &png,
                      const dem::Snapshot         &snapshot,
                      const PictureOptions        &options = PictureOptions());
} // namespace cohflow::coupling
