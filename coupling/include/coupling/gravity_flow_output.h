#pragma once

// What a gravity-driven DEM flow run reports (`cohflow dem-flow`, and the
// DEM half of `cohflow verify`): the steady-state summary of the averaged
// profiles, as numbers, JSON and CSV files. Every rule a number depends on
// is stated here and in docs/dem_flow.md.
//
// - z is the height above the base's surface (the tops of its disks).
// - The bulk packing fraction is the mean coarse-grained solid fraction
//   over the layer's interior (`exclusion` d from the base and from the
//   surface, or from the chute's walls).
// - The equivalent depth (plane) is the solid depth over that packing
//   fraction: the uniform layer of the same weight, the continuum's depth.
// - The surface velocity (plane) is u_x at the equivalent depth; the chute
//   reports its centre velocity (u_x at mid-gap) instead.
// - The flux is the integral of u_x over [0, equivalent depth] (plane) or
//   the gap (chute), by the trapezoidal rule on the profile points.
// - The drift is the change of the grains' mean velocity between the two
//   halves of the averaging window, relative to its mean: a large drift
//   says the "steady" state was not.

#include <coupling/coarse_graining.h>
#include <coupling/gravity_flow_runner.h>
#include <coupling/material.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  struct GravityFlowSummary
  {
    std::string   scene;
    std::string   status;
    GrainMaterial material;
    double        bond_number = 0, angle = 0, confining_stress = 0;
    double        width = 0, solid_depth = 0, gap = 0;
    double        steady_time = 0, averaged_time = 0;
    std::size_t   snapshots = 0, blocks = 0;
    double        exclusion             = 0;
    double        bulk_packing_fraction = 0;
    double        equivalent_depth      = 0; ///< plane; the gap for a chute
    double        surface_velocity      = 0; ///< plane: at the depth
    double        centre_velocity       = 0; ///< chute: at mid-gap
    double        flux                  = 0;
    double        drift                 = 0;
    bool          at_rest = false; ///< by coupling::at_rest() (verification.h)
    double        wall_seconds = 0, cpu_seconds = 0;
    double        steps = 0, mean_sweeps = 0, steps_not_converged = 0;
    std::vector<std::string> effects, warnings;
  };

  /// The summary of a finished (or unsteady) run; @p exclusion in d.
  GravityFlowSummary
  summarize(const GravityFlowRunner    &run,
            const CoarseGrainedProfile &profile,
            double                      exclusion);

  /// The profile with z = y - base surface as its first column.
  CoarseGrainedProfile
  profile_above_base(const CoarseGrainedProfile &profile, double base_surface);

  std::string
  gravity_flow_summary_json(const GravityFlowSummary &summary,
                            const std::string        &parameters);

  /// time, mean_velocity, kinetic_energy, top_surface, mean_sweeps.
  std::string
  gravity_flow_series_csv(const std::vector<GravityFlowRecord> &series);

  /// A profile written by CoarseGrainedProfile::write_csv(). Throws
  /// std::runtime_error naming the file and line of what is wrong.
  CoarseGrainedProfile
  read_profile_csv(const std::filesystem::path &file);

  /// Linear interpolation of y(x) at @p at, for x increasing (NaN outside
  /// [x.front(), x.back()], up to round-off of the range).
  double
  linear_at(const std::vector<double> &x,
            const std::vector<double> &y,
            double                     at);

  /// Trapezoidal integral of @p f over [a, b] on @p n intervals.
  template <typename F>
  double
  trapezoid(F f, double a, double b, int n = 400)
  {
    const double dz  = (b - a) / n;
    double       sum = 0;
    for (int k = 0; k <= n; ++k)
      sum += (k == 0 || k == n ? 0.5 : 1.0) * f(a + k * dz);
    return sum * dz;
  }

  /// Linear interpolation of column @p name of @p profile at @p y (NaN
  /// outside its range).
  double
  interpolate(const CoarseGrainedProfile &profile,
              const std::string          &name,
              double                      y);
} // namespace cohflow::coupling
