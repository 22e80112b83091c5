// The semi-analytic profile (root bracketing + quadrature) against the
// closed forms it must reproduce, and its diagnoses.
#include <coupling/rheology_analytic.h>
#include <coupling/rheology_registry.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace cohflow::coupling;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  RheologyParameters
  grains_1mm(double adhesion_force = 0)
  {
    RheologyParameters p;
    p.grains.adhesion_force = adhesion_force;
    return p;
  }

  struct Plane
  {
    double h = 0.04, theta = 25 * pi / 180, nu = 0.6, g = 9.81;
    double
    rho_b() const
    {
      return nu * 2500;
    }
  };
} // namespace

TEST(AnalyticProfiles, SemiAnalyticReproducesBagnold)
{
  const Plane p;
  const auto  law   = create_rheology("mu(I)", grains_1mm());
  const auto  layer = inclined_plane_layer(p.h, p.theta, p.rho_b(), p.g);
  const auto  ref   = semi_analytic_profile(*law, layer, 4000);
  EXPECT_TRUE(ref.flowing);
  EXPECT_FALSE(ref.multiple_roots);
  EXPECT_TRUE(ref.diagnosis.empty()) << ref.diagnosis;
  const double Ith =
    bagnold_inertial_number(law->coefficients(), std::tan(p.theta));
  EXPECT_NEAR(ref.points[100].I, Ith, 1e-12);
  const double us = bagnold_velocity(
    law->coefficients(), law->grains(), p.h, p.theta, p.nu, p.g, p.h);
  // Trapezoid rule on a sqrt(h - z) integrand: error ~ (h/n)^1.5 relative,
  // 1.3e-5 for n = 4000; 1e-4 is the margin.
  EXPECT_NEAR(ref.points.back().velocity, us, 1e-4 * us);
  // Mean velocity is 3/5 of the surface velocity.
  EXPECT_NEAR(ref.flux() / p.h, 0.6 * us, 1e-4 * us);
}

TEST(AnalyticProfiles, ConstantCohesionPlugThickness)
{
  const Plane p;
  auto        prm           = grains_1mm();
  prm.coefficients.cohesion = 40;
  const auto law            = create_rheology("constant cohesion", prm);
  const auto ref =
    semi_analytic_profile(*law,
                          inclined_plane_layer(p.h, p.theta, p.rho_b(), p.g),
                          4000);
  const double zp =
    constant_cohesion_plug_thickness(40, p.rho_b(), p.g, p.theta, 0.29);
  // Plug edge resolved to one interval h/4000 = 1e-5 m.
  EXPECT_NEAR(ref.plug_thickness, zp, p.h / 4000 + 1e-12);
  EXPECT_GT(zp, 0.1 * p.h);
  // Below the cohesive h_stop = zeta_p nothing flows.
  const auto still = semi_analytic_profile(
    *law, inclined_plane_layer(0.9 * zp, p.theta, p.rho_b(), p.g), 400);
  EXPECT_FALSE(still.flowing);
  EXPECT_EQ(still.points.back().velocity, 0.0);
  EXPECT_NE(still.diagnosis.find("no flow"), std::string::npos);
}

TEST(AnalyticProfiles, SemiAnalyticReproducesVerticalChute)
{
  // m W = 0.59 < mu2 and x_c ~ W/2: a wide shear zone.
  const double W = 0.02, P = 500, rho_b = 1500, g = 9.81;
  const auto   law = create_rheology("mu(I)", grains_1mm());
  const auto   ref =
    semi_analytic_profile(*law, vertical_chute_layer(W, P, rho_b, g), 4000);
  const double xc = 0.29 * P / (rho_b * g);
  EXPECT_NEAR(ref.plug_thickness, xc, W / 4000 + 1e-12);
  const double uc = vertical_chute_velocity(
    law->coefficients(), law->grains(), W, P, rho_b, g, 0.0);
  // The integrand is smooth here (no sqrt at a free surface) with a kink at
  // x_c: trapezoid error O((W/n)^2) ~ 1e-8 relative; 1e-5 is the margin.
  EXPECT_NEAR(ref.points.back().velocity, uc, 1e-5 * uc);
  for (double s : {0.002, 0.005, 0.01})
    EXPECT_NEAR(ref.velocity(s),
                vertical_chute_velocity(
                  law->coefficients(), law->grains(), W, P, rho_b, g, W - s),
                1e-5 * uc);
}

TEST(AnalyticProfiles, PressureDependentCohesionHasASurfacePlug)
{
  const Plane  p;
  const double fc  = 2.0; // eta = fc/(p d) ~ 4 at the base, large at the top
  const auto   law = create_rheology("cohesive mu(I)", grains_1mm(fc));
  const auto   ref =
    semi_analytic_profile(*law,
                          inclined_plane_layer(p.h, p.theta, p.rho_b(), p.g),
                          4000);
  ASSERT_TRUE(ref.flowing) << ref.diagnosis;
  // At the surface p -> 0, Ic -> 0: c -> k0 fc/d, so the plug is that of a
  // cohesion c0 cos(phi1) (tau = mu p + c cos(phi')) at I = 0.
  const double c0 = 0.02 * fc / 1e-3 * std::sqrt(1 - 0.29 * 0.29);
  const double zp =
    constant_cohesion_plug_thickness(c0, p.rho_b(), p.g, p.theta, 0.29);
  // The plug edge is where tau(0, p) = sigma; c depends on p only through
  // Ic, which is 0 at I = 0, so the estimate is exact up to one interval.
  EXPECT_NEAR(ref.plug_thickness, zp, p.h / 4000 + 1e-12);
  // Cohesion slows the flow compared with Bagnold.
  const auto plain = create_rheology("mu(I)", grains_1mm());
  const auto bag =
    semi_analytic_profile(*plain,
                          inclined_plane_layer(p.h, p.theta, p.rho_b(), p.g),
                          4000);
  EXPECT_LT(ref.points.back().velocity, bag.points.back().velocity);
}

TEST(AnalyticProfiles, NoSteadyFlowAboveMu2IsDiagnosed)
{
  const Plane p;
  const auto  law = create_rheology("mu(I)", grains_1mm());
  const auto  ref = semi_analytic_profile(
    *law, inclined_plane_layer(p.h, std::atan(0.85), p.rho_b(), p.g), 100);
  EXPECT_TRUE(ref.no_steady_flow);
  EXPECT_NE(ref.diagnosis.find("no steady flow"), std::string::npos);
  for (const auto &q : ref.points)
    EXPECT_TRUE(std::isfinite(q.velocity));
}
