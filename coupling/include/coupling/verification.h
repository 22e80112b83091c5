#pragma once

// The comparison of a continuum profile with a DEM flow's coarse-grained
// profile (`cohflow verify`), in the DEM's units (d, sqrt(g d)). Every rule
// is stated here and in docs/verify.md:
//
// - The sheared region is [z_low, z_high]: the layer minus `exclusion` d
//   at the base and at the free surface (plane) or at both walls (chute).
// - The relative L2 error of u is sqrt(sum (u_c - u_dem)^2 / sum u_dem^2)
//   over the DEM profile points in the sheared region (equally spaced),
//   u_c interpolated linearly at them.
// - The flux is the trapezoidal integral of u over the whole layer
//   [0, depth]; its error is relative to the DEM's.
// - The surface (plane) or centre (chute) velocity is u at the top of the
//   layer or at mid-gap; its error is relative to the DEM's.
// - The wall slip is the DEM's u at z = 0 (the base surface, or the mean
//   of both wall surfaces of a chute; the walls do not move along the
//   flow): the continuum's walls do not slip. The surface or centre
//   velocity above the slip, u - u_slip, is compared too: it measures the
//   bulk's shear apart from the boundary's.
// - The DEM plug is where |du/dz| stays below `plug_fraction` of its
//   largest value in the sheared region: from the surface down (plane),
//   around the centre (chute, reported as a half-width); 0 when there is
//   none.
// - A layer is at rest when its mean velocity (flux over depth) moves a
//   grain less than `rest_displacement` d over the DEM's averaging time:
//   relative errors against a DEM layer at rest, and its plug, are
//   undefined (NaN, null in JSON), and the comparison says which layer
//   flows instead.

#include <coupling/coarse_graining.h>

#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// A continuum profile, u at z, in the DEM's units (z increasing).
  struct ContinuumProfile
  {
    std::vector<double> z, u;
    double              depth          = 0; ///< layer depth or gap
    double              plug_thickness = 0; ///< the continuum's own
  };

  struct ComparisonRules
  {
    double exclusion         = 3;    ///< d at each boundary
    double plug_fraction     = 0.05; ///< of the largest |du/dz|
    bool   chute             = false;
    double rest_displacement = 0.01; ///< d over the averaging time
  };

  /// Whether a layer of mean velocity @p mean_velocity (sqrt(g d)) is at
  /// rest over @p time (t0) by the rule above.
  bool
  at_rest(double mean_velocity, double time, const ComparisonRules &rules);

  struct ProfileComparison
  {
    double      z_low = 0, z_high = 0;
    std::size_t n_points = 0;
    double      l2_error = 0;
    double      flux_dem = 0, flux_continuum = 0, flux_error = 0;
    double      velocity_dem = 0, velocity_continuum = 0, velocity_error = 0;
    double      slip_dem               = 0; ///< the DEM's u at the walls
    double      sheared_velocity_error = 0; ///< of u - u_slip
    double      plug_dem = 0, plug_continuum = 0;
    bool        dem_at_rest = false, continuum_at_rest = false;
  };

  /// u of @p continuum at @p z (linear; NaN outside).
  double
  continuum_velocity(const ContinuumProfile &continuum, double z);

  /// The comparison of the rules above. @p dem has z above the base and a
  /// "u_x" column.
  /// @p averaged_time: the DEM's averaging window (t0), for the rest rule.
  ProfileComparison
  compare_profiles(const CoarseGrainedProfile &dem,
                   const ContinuumProfile     &continuum,
                   const ComparisonRules      &rules,
                   double                      averaged_time);

  /// The DEM plug of the rules above (thickness from the surface, or
  /// half-width around the centre), over [z_low, z_high] of @p dem.
  double
  dem_plug(const CoarseGrainedProfile &dem,
           double                      z_low,
           double                      z_high,
           const ComparisonRules      &rules);
} // namespace cohflow::coupling
