#pragma once

// What the DEM cells (the plane-shear cell, the gravity-flow cells) build
// their samples and checkpoints from: random placement of a polydisperse
// sample, rough walls of glued disks, and the named physics fields a
// checkpoint is checked against. Internal to dem/.

#include <dem/binary_io.h>
#include <dem/contact_dynamics.h>
#include <dem/size_distribution.h>
#include <dem/solver_settings.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace cohflow::dem::building
{
  /// Wall disks have the mean diameter; the walls' roughness is on that
  /// scale.
  constexpr double wall_radius = 0.5;

  inline double
  uniform(std::mt19937_64 &rng)
  {
    return (rng() >> 11) * 0x1.0p-53;
  }

  /// The sample's law scaled to a unit number-mean diameter (the cell's
  /// length unit).
  inline SizeDistribution
  unit_mean_distribution(double size_ratio, SizeDistribution::Law law)
  {
    const SizeDistribution shape{1.0, size_ratio, law};
    const double           scale = 1 / shape.mean_diameter();
    return {scale, size_ratio * scale, law};
  }

  struct PlacedDisk
  {
    double x, y, r;
  };

  /// Random sequential addition of disks (largest first) into
  /// [0, width) x [y0, y0 + height), periodic in x; the box grows by one
  /// d_max whenever a disk finds no place in many trials.
  class RandomPlacement
  {
  public:
    RandomPlacement(double width, double y0, double height, double d_max)
      : width_(width)
      , y0_(y0)
      , height_(height)
      , cell_(d_max)
      , nx_(std::max(1, int(width / d_max)))
    {}

    PlacedDisk
    place(double r, std::mt19937_64 &rng)
    {
      constexpr int trials_before_growing = 5000;
      for (;;)
        {
          for (int t = 0; t < trials_before_growing; ++t)
            {
              const PlacedDisk d{width_ * uniform(rng),
                                 y0_ + r + (height_ - 2 * r) * uniform(rng),
                                 r};
              if (fits(d))
                {
                  insert(d);
                  return d;
                }
            }
          height_ += cell_;
        }
    }

  private:
    int
    column(double x) const
    {
      return std::min(nx_ - 1, int(x / width_ * nx_));
    }
    int
    row(double y) const
    {
      return int((y - y0_) / cell_);
    }

    bool
    fits(const PlacedDisk &d) const
    {
      const int c = column(d.x), r = row(d.y);
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc)
          {
            const int rr = r + dr;
            if (rr < 0 || rr >= int(cells_.size()) / nx_)
              continue;
            const int cc = (c + dc + nx_) % nx_;
            for (const auto &o : cells_[rr * nx_ + cc])
              {
                double dx       = std::abs(d.x - o.x);
                dx              = std::min(dx, width_ - dx);
                const double dy = d.y - o.y;
                if (dx * dx + dy * dy < (d.r + o.r) * (d.r + o.r))
                  return false;
              }
          }
      return true;
    }

    void
    insert(const PlacedDisk &d)
    {
      const std::size_t needed = std::size_t(row(d.y) + 2) * nx_;
      if (cells_.size() < needed)
        cells_.resize(needed);
      cells_[row(d.y) * nx_ + column(d.x)].push_back(d);
    }

    double                               width_, y0_, height_, cell_;
    int                                  nx_;
    std::vector<std::vector<PlacedDisk>> cells_;
  };

  /// Places @p diameters (largest first) at random in [0, width) x
  /// [y0, y0 + loose_height), periodic in x, and numbers them row by row
  /// so that contacts between neighbours touch nearby memory (the sweep's
  /// locality).
  inline std::vector<PlacedDisk>
  random_sample(const std::vector<double> &diameters,
                double                     width,
                double                     y0,
                double                     loose_height,
                double                     d_max,
                std::mt19937_64           &rng)
  {
    RandomPlacement         placement(width, y0, loose_height, d_max);
    std::vector<PlacedDisk> disks;
    for (const double d : diameters)
      disks.push_back(placement.place(0.5 * d, rng));
    std::sort(disks.begin(), disks.end(), [&](const auto &a, const auto &b) {
      const int ra = int(a.y / d_max), rb = int(b.y / d_max);
      return ra != rb ? ra < rb : a.x < b.x;
    });
    return disks;
  }

  /// A flat rough wall spanning the periodic width: mean-size disks spaced
  /// at most one diameter apart (no holes), centred on the reference point.
  struct RoughWall
  {
    std::vector<Eigen::Vector2d> offsets;
    std::vector<double>          radii;
  };

  inline RoughWall
  rough_wall(double width)
  {
    const int    n = std::max(3, int(std::ceil(width / (2 * wall_radius))));
    const double spacing = width / n;
    RoughWall    wall;
    for (int k = 0; k < n; ++k)
      wall.offsets.emplace_back((k + 0.5) * spacing - 0.5 * width, 0.0);
    wall.radii.assign(n, wall_radius);
    return wall;
  }

  /// The NLGS settings of a cell's run (its numerics fields, which the
  /// shear cell and the gravity-flow cells name alike).
  template <typename Cell>
  SolverSettings
  solver_settings(const Cell &p, double periodic_width)
  {
    SolverSettings s;
    s.time_step            = p.time_step;
    s.friction             = p.friction;
    s.tolerance            = p.tolerance;
    s.max_sweeps           = p.max_sweeps;
    s.alternate_directions = p.alternate_sweep_directions;
    s.relaxation           = p.relaxation;
    s.sweep_order          = p.sweep_order;
    s.acceleration         = p.acceleration;
    s.neighbour_margin     = p.neighbour_margin;
    s.contact_alert        = p.contact_alert;
    s.periodic_width       = periodic_width;
    return s;
  }

  /// A loaded checkpoint continues with the loading cell's NLGS controls
  /// (the same values continue bit-identically; others are for studies of
  /// their effect from one state).
  template <typename Cell>
  void
  use_solver_controls(ContactDynamics &engine, const Cell &p)
  {
    auto &s                = engine.settings();
    s.tolerance            = p.tolerance;
    s.max_sweeps           = p.max_sweeps;
    s.alternate_directions = p.alternate_sweep_directions;
    s.relaxation           = p.relaxation;
    engine.set_sweep_order(p.sweep_order);
    s.acceleration = p.acceleration;
  }

  /// A checkpoint's physics: named text fields that a resumed run must
  /// share exactly (%.17g round-trips a double).
  using Fields = std::vector<std::pair<std::string, std::string>>;

  inline std::string
  exact_text(double v)
  {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return std::string(buffer);
  }

  inline void
  write_fields(std::ostream &out, const Fields &fields)
  {
    binary::write(out, static_cast<std::uint64_t>(fields.size()));
    for (const auto &[name, value] : fields)
      {
        binary::write(out, name);
        binary::write(out, value);
      }
  }

  inline Fields
  read_fields(std::istream &in)
  {
    std::uint64_t n = 0;
    binary::read(in, n);
    if (n > 1000)
      throw std::runtime_error("checkpoint: implausible field count");
    Fields fields(n);
    for (auto &[name, value] : fields)
      {
        binary::read(in, name);
        binary::read(in, value);
      }
    return fields;
  }
} // namespace cohflow::dem::building
