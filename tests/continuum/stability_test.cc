// Hard cases (ctest label `stability`): each ends with a finite answer or a
// clear diagnosis, never NaN or a hang.
#include <coupling/rheology_analytic.h>

#include <gtest/gtest.h>

#include <cmath>

#include "flow_cases.h"

using namespace cohflow;
using namespace cohflow::testing;

namespace
{
  void
  expect_finite(const continuum::FlowSummary &s)
  {
    EXPECT_TRUE(std::isfinite(s.surface_velocity));
    EXPECT_TRUE(std::isfinite(s.flux));
    EXPECT_TRUE(std::isfinite(s.final_residual));
    for (const auto &p : s.profile)
      ASSERT_TRUE(std::isfinite(p.u) && std::isfinite(p.viscosity))
        << "at s = " << p.s;
  }

  // Vertical chute at a uniform adhesion index eta = fc/(P d).
  FlowCase
  chute_at_eta(double eta, double half_width)
  {
    FlowCase c                       = chute_case();
    c.model                          = "cohesive mu(I)";
    c.rheology.grains.adhesion_force = eta * 500 * 1e-3;
    c.problem.geometry.half_width    = half_width;
    return c;
  }
} // namespace

TEST(Stability, Eta30NonMonotoneStaticChuteIsReported)
{
  // At eta = 30, tau(I) < tau(0) for every I > 0 (the flow curve only
  // decreases from the yield stress 432 Pa): wall stress 368 Pa is held.
  const auto s = chute_at_eta(30, 0.025).run();
  expect_finite(s);
  EXPECT_FALSE(s.flowing);
  EXPECT_NE(s.diagnosis.find("non-monotone"), std::string::npos) << s.diagnosis;
}

TEST(Stability, Eta30NonMonotoneBeyondYieldHasNoSteadyFlow)
{
  // Wall stress 441 Pa above the yield stress 432 Pa, which no I can carry.
  const auto s = chute_at_eta(30, 0.03).run();
  expect_finite(s);
  EXPECT_FALSE(s.converged);
  EXPECT_NE(s.diagnosis.find("no steady flow"), std::string::npos)
    << s.diagnosis;
}

TEST(Stability, NearArrestAngleConverges)
{
  // tan(theta) = 1.01 mu1: I_theta = 1.1e-3, a very flat flow curve.
  auto c                   = bagnold_case(3);
  c.problem.geometry.angle = std::atan(1.01 * 0.29) * 180 / pi;
  const auto s             = c.run();
  expect_finite(s);
  ASSERT_TRUE(s.converged) << s.diagnosis;
  // The regularization changes tau by (eps/gammadot)^2/2 and I by that
  // divided by d ln(tau)/d ln(I) ~ I/I0 ~ 0.01 here: the error is 100 times
  // the Bagnold case's (measured 3.4e-4 against 1e-5); allow 1e-3.
  EXPECT_LT(s.reference_l2_error.value(), 1e-3);
}

TEST(Stability, PlugThickerThanTheLayer)
{
  const double zp = coupling::constant_cohesion_plug_thickness(
    40, 1500, 9.81, 25 * pi / 180, 0.29);
  const auto s = constant_cohesion_case(40, 0.5 * zp).run();
  expect_finite(s);
  EXPECT_TRUE(s.converged) << s.diagnosis;
  EXPECT_FALSE(s.flowing);
  EXPECT_NE(s.diagnosis.find("no flow"), std::string::npos);
  EXPECT_NEAR(s.plug_thickness, 0.5 * zp, 1e-12);
}

TEST(Stability, SmallEpsilonStillConverges)
{
  auto c                                      = constant_cohesion_case(40);
  c.problem.solver.regularization             = 1e-6;
  c.problem.solver.continuation_steps         = 5;
  c.problem.discretization.global_refinements = 4;
  const auto s                                = c.run();
  expect_finite(s);
  // Plug viscosity tau_y/eps ~ 1e8 Pa s: either the residual reaches the
  // tolerance or the solver says it did not.
  if (!s.converged)
    {
      EXPECT_NE(s.diagnosis.find("did not reach"), std::string::npos);
    }
  EXPECT_LT(s.final_residual, 1e-5);
  const double zp = coupling::constant_cohesion_plug_thickness(
    40, c.rho_b(), 9.81, c.theta(), 0.29);
  // As in the epsilon = 1e-3 test (same mesh): the plug edge to 1 %.
  EXPECT_NEAR(s.plug_thickness, zp, 0.01 * zp);
}

TEST(Stability, VeryThinLayer)
{
  // Two grain diameters deep: the continuum is questionable, the numerics
  // must not be.
  auto c                   = bagnold_case(3);
  c.problem.geometry.depth = 2e-3;
  const auto s             = c.run();
  expect_finite(s);
  EXPECT_TRUE(s.converged) << s.diagnosis;
  // Bagnold scales exactly with h^1.5: same relative error as at 40 mm.
  EXPECT_LT(s.reference_l2_error.value(), 1e-4);
}

TEST(Stability, CohesiveInertialNumberNearOneIsClamped)
{
  // tan(theta) = 0.79, just below mu2: I_theta ~ 9.5, so Ic = I/sqrt(1 +
  // alpha eta) exceeds 1 where eta is small (deep in the layer).
  auto c                   = cohesive_plane_case(0.05);
  c.problem.geometry.angle = std::atan(0.79) * 180 / pi;
  const auto s             = c.run();
  expect_finite(s);
  EXPECT_GT(s.ic_clamped_points, 0u);
  EXPECT_NE(s.diagnosis.find("clamped"), std::string::npos) << s.diagnosis;
}
