#pragma once

// Reference solutions for fully developed flows (design §5): closed forms
// for the Bagnold profile, the constant-cohesion plug and the vertical
// chute, and a semi-analytic profile for any law (root bracketing per depth
// plus quadrature), which is the reference for pressure-dependent cohesion.
// Independent of the finite-element code: the tests compare the two.

#include <coupling/rheology.h>

#include <functional>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// A fully developed shear layer, parametrized by the distance s from the
  /// rough wall (u = 0 at s = 0) to the stress-free end s = length (a free
  /// surface or the centre line of a channel). The shear stress and the
  /// pressure are known from the momentum balance alone.
  struct ShearLayer
  {
    std::function<double(double)> shear_stress; ///< sigma(s) [Pa]
    std::function<double(double)> pressure;     ///< p(s) [Pa]
    double                        length = 0;   ///< [m]
  };

  /// Inclined plane of depth h at angle theta [rad], bulk density
  /// rho_b = nu rho_s: sigma = rho_b g sin(theta)(h - z),
  /// p = rho_b g cos(theta)(h - z), s = z.
  ShearLayer
  inclined_plane_layer(double depth,
                       double angle,
                       double bulk_density,
                       double gravity);

  /// Vertical chute between walls at x = +-W under a uniform confining
  /// pressure P: sigma = rho_b g |x|, p = P, s = W - |x| (half channel).
  ShearLayer
  vertical_chute_layer(double half_width,
                       double confining_pressure,
                       double bulk_density,
                       double gravity);

  struct ReferencePoint
  {
    double       s        = 0; ///< distance from the wall
    double       pressure = 0;
    double       stress   = 0;
    double       I        = 0; ///< root on the stable (first, rising) branch
    double       velocity = 0;
    unsigned int n_roots  = 0;     ///< sign changes of tau(I) - sigma
    bool         plug     = false; ///< sigma <= tau(0, p): no shear
  };

  struct ReferenceProfile
  {
    std::vector<ReferencePoint> points;
    bool                        flowing = false; ///< some point shears
    bool multiple_roots = false; ///< some depth has several solutions
    bool no_steady_flow = false; ///< some depth has no root (tau < sigma)
    /// Thickness of the unsheared region next to the stress-free end.
    double plug_thickness = 0;
    /// "" or a sentence for the user (non-unique, no steady flow, ...).
    std::string diagnosis;

    /// u(s) by linear interpolation of the table.
    double
    velocity(double s) const;

    /// integral of u over [0, length] (trapezoid rule).
    double
    flux() const;
  };

  /// Solves tau(I, p(s)) = sigma(s) for I at n_intervals+1 points (bracketing
  /// on a log grid, then bisection; the smallest rising root is the stable
  /// branch) and integrates gammadot = (I/d) sqrt(p/rho_s) from the wall.
  /// Pressures below @p pressure_floor times the largest pressure are
  /// clamped to it, as in the finite-element solver.
  ReferenceProfile
  semi_analytic_profile(const Rheology   &law,
                        const ShearLayer &layer,
                        unsigned int      n_intervals    = 4000,
                        double            pressure_floor = 1e-9);

  /// Bagnold: uniform I_theta = I0 (tan(theta) - mu1)/(mu2 - tan(theta)).
  double
  bagnold_inertial_number(const RheologyCoefficients &c, double tan_theta);

  /// u(z) = (2/3)(I_theta/d) sqrt(nu g cos(theta)) [h^1.5 - (h - z)^1.5].
  double
  bagnold_velocity(const RheologyCoefficients &c,
                   const GrainProperties      &grains,
                   double                      depth,
                   double                      angle,
                   double                      packing_fraction,
                   double                      gravity,
                   double                      z);

  /// zeta_p = c / (rho_b g cos(theta) (tan(theta) - mu1)) for tau = mu p + c.
  double
  constant_cohesion_plug_thickness(double cohesion,
                                   double bulk_density,
                                   double gravity,
                                   double angle,
                                   double mu1);

  /// Vertical chute, cohesionless: plug for |x| < x_c = mu1 P/(rho_b g);
  /// outside, u = (I0/d) sqrt(P/rho_s) [(|x| - W) + ((mu2 - mu1)/m)
  /// ln((mu2 - m|x|)/(mu2 - m W))] with m = rho_b g / P.
  double
  vertical_chute_velocity(const RheologyCoefficients &c,
                          const GrainProperties      &grains,
                          double                      half_width,
                          double                      confining_pressure,
                          double                      bulk_density,
                          double                      gravity,
                          double                      x);
} // namespace cohflow::coupling
