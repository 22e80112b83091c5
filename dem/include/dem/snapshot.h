#pragma once

// The state of a DEM system at one instant, as analysis and output see it:
// a plain copy, decoupled from the engine's internal storage, so that
// measurements, writers and tests need not know how the engine works.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace cohflow::dem
{
  /// One contact with its force (impulse / time step) in the contact frame.
  struct ContactRecord
  {
    std::size_t     i = 0, j = 0; ///< disk indices into Snapshot arrays
    Eigen::Vector2d normal{0, 0}; ///< unit normal from i to j
    /// Branch vector from the centre of i to the centre of j (minimum
    /// image across the periodic x boundary).
    Eigen::Vector2d branch{0, 0};
    double          f_n = 0; ///< normal force, > 0 compressive, < 0 adhesive
    double          f_t = 0; ///< tangential force along t = (-n_y, n_x)
    double          gap = 0; ///< signed gap (< 0: overlap)

    Eigen::Vector2d
    force() const
    {
      return f_n * normal + f_t * Eigen::Vector2d(-normal.y(), normal.x());
    }
  };

  struct Snapshot
  {
    double time       = 0; ///< in the engine's time unit
    double cell_width = 0; ///< periodic length in x (0: not periodic)

    std::vector<Eigen::Vector2d> position;
    std::vector<Eigen::Vector2d> velocity;
    std::vector<double>          radius;
    std::vector<double>          omega;   ///< angular velocity
    std::vector<bool>            is_wall; ///< disk belongs to a wall cluster

    std::vector<ContactRecord> contacts; ///< active (force-bearing or not)

    std::size_t
    n_disks() const
    {
      return radius.size();
    }
  };
} // namespace cohflow::dem
