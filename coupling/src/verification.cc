#include <coupling/gravity_flow_output.h>
#include <coupling/verification.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    double
    relative(double value, double reference)
    {
      return reference != 0 ? (value - reference) / std::abs(reference) : nan;
    }

  } // namespace

  bool
  at_rest(double mean_velocity, double time, const ComparisonRules &rules)
  {
    return std::isfinite(mean_velocity) &&
           std::abs(mean_velocity) * time < rules.rest_displacement;
  }

  double
  continuum_velocity(const ContinuumProfile &c, double z)
  {
    return linear_at(c.z, c.u, z);
  }

  double
  dem_plug(const CoarseGrainedProfile &dem,
           double                      z_low,
           double                      z_high,
           const ComparisonRules      &rules)
  {
    const auto &rate    = dem.column("shear_rate").value;
    double      largest = 0;
    for (std::size_t k = 0; k < dem.y.size(); ++k)
      if (dem.y[k] >= z_low && dem.y[k] <= z_high && std::isfinite(rate[k]))
        largest = std::max(largest, std::abs(rate[k]));
    const double threshold = rules.plug_fraction * largest;
    if (!rules.chute)
      {
        // Down from the top of the sheared region while the rate is low.
        double edge = z_high;
        for (std::size_t k = dem.y.size(); k-- > 0;)
          if (dem.y[k] <= z_high && dem.y[k] >= z_low)
            {
              if (std::abs(rate[k]) > threshold)
                break;
              edge = dem.y[k];
            }
        return edge < z_high ? z_high + rules.exclusion - edge : 0.0;
      }
    // Out from the centre while the rate is low, on both sides.
    const double centre = 0.5 * (z_low + z_high);
    double       reach  = 0;
    for (std::size_t k = 0; k < dem.y.size(); ++k)
      if (dem.y[k] >= z_low && dem.y[k] <= z_high &&
          std::abs(rate[k]) > threshold)
        {
          const double d = std::abs(dem.y[k] - centre);
          reach          = reach == 0 ? d : std::min(reach, d);
        }
    return reach;
  }

  ProfileComparison
  compare_profiles(const CoarseGrainedProfile &dem,
                   const ContinuumProfile     &continuum,
                   const ComparisonRules      &rules,
                   double                      averaged_time)
  {
    ProfileComparison c;
    const double      depth = continuum.depth;
    c.z_low                 = rules.exclusion;
    c.z_high                = depth - rules.exclusion;
    const auto &u           = dem.column("u_x").value;
    double      diff2 = 0, norm2 = 0;
    for (std::size_t k = 0; k < dem.y.size(); ++k)
      if (dem.y[k] >= c.z_low && dem.y[k] <= c.z_high)
        {
          const double uc = continuum_velocity(continuum, dem.y[k]);
          if (!std::isfinite(uc) || !std::isfinite(u[k]))
            continue;
          diff2 += (uc - u[k]) * (uc - u[k]);
          norm2 += u[k] * u[k];
          ++c.n_points;
        }
    c.l2_error = norm2 > 0 ? std::sqrt(diff2 / norm2) : nan;

    c.flux_dem =
      trapezoid([&](double z) { return interpolate(dem, "u_x", z); }, 0, depth);
    c.flux_continuum =
      trapezoid([&](double z) { return continuum_velocity(continuum, z); },
                0,
                depth);
    c.flux_error = relative(c.flux_continuum, c.flux_dem);

    const double z_velocity = rules.chute ? 0.5 * depth : depth;
    c.velocity_dem          = interpolate(dem, "u_x", z_velocity);
    c.velocity_continuum    = continuum_velocity(continuum, z_velocity);
    c.velocity_error        = relative(c.velocity_continuum, c.velocity_dem);
    c.slip_dem =
      rules.chute ?
        0.5 * (interpolate(dem, "u_x", 0) + interpolate(dem, "u_x", depth)) :
        interpolate(dem, "u_x", 0);
    c.sheared_velocity_error =
      relative(c.velocity_continuum, c.velocity_dem - c.slip_dem);
    c.plug_dem       = dem_plug(dem, c.z_low, c.z_high, rules);
    c.plug_continuum = continuum.plug_thickness;

    c.dem_at_rest = at_rest(c.flux_dem / depth, averaged_time, rules);
    c.continuum_at_rest =
      at_rest(c.flux_continuum / depth, averaged_time, rules);
    if (c.dem_at_rest) // relative to a vanishing velocity: undefined; the
      // plug rule's rates are noise
      c.l2_error = c.flux_error = c.velocity_error = c.plug_dem =
        c.sheared_velocity_error                   = nan;
    return c;
  }
} // namespace cohflow::coupling
