#pragma once

// Candidate pairs for contact detection: a cell list binned by the largest
// diameter (so a size ratio of 10 keeps the search linear: a cell of side
// d_max + margin holds a few disks whatever their size mix), periodic in x
// by minimum image, plus the brute-force reference the tests compare with.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cohflow::dem
{
  struct DiskPair
  {
    std::uint32_t i = 0; ///< smaller disk index
    std::uint32_t j = 0; ///< larger disk index

    bool
    operator==(const DiskPair &other) const
    {
      return i == other.i && j == other.j;
    }
  };

  /// What the search sees of the disks. A pair qualifies if its gap is
  /// below the margin, its disks belong to different bodies, and at least
  /// one of the two bodies can move.
  struct PairSearchInput
  {
    const std::vector<double>        &x;
    const std::vector<double>        &y;
    const std::vector<double>        &radius;
    const std::vector<std::uint32_t> &body;
    const std::vector<std::uint8_t>  &body_is_mobile; ///< indexed by body
    double                            margin = 0;
    double periodic_width = 0; ///< > 0: x is periodic with this length
  };

  /// Minimum-image x separation.
  inline double
  minimum_image(double dx, const double periodic_width)
  {
    if (periodic_width > 0)
      {
        if (dx > 0.5 * periodic_width)
          dx -= periodic_width;
        else if (dx < -0.5 * periodic_width)
          dx += periodic_width;
      }
    return dx;
  }

  /// Pairs sorted by (i, j), i < j, from a cell list. Disk x coordinates
  /// must lie in [0, periodic_width) when periodic. If @p n_distance_checks
  /// is given, it receives the number of pair distances computed (the
  /// search's cost, linear in the number of disks at fixed density).
  std::vector<DiskPair>
  find_pairs_with_cell_list(const PairSearchInput &input,
                            std::size_t           *n_distance_checks = nullptr);

  /// The O(N^2) reference; same order and content as the cell list.
  std::vector<DiskPair>
  find_pairs_brute_force(const PairSearchInput &input);
} // namespace cohflow::dem
