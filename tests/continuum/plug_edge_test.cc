// The plug edge. Plane and chute: from the equilibrium stress, which is
// exact where the flow is 1D, against the closed-form yield points of the
// laws. Channel: the finite-element estimator, stated and tested where the
// exact edge is known.
#include <continuum/flow_scene.h>
#include <coupling/rheology_analytic.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flow_cases.h"

using namespace cohflow;
using namespace cohflow::testing;

namespace
{
  /// The cohesive mu(I) law's yield stress is tau(0, p) = mu1 p + k0 (fc/d)
  /// cos(phi1) with sin(phi1) = mu1 (c = k0 eta p at Ic = 0, eta = fc/(p
  /// d)): on a plane it meets rho_b g sin(theta)(h - z) where p = k0 (fc/d)
  /// cos(phi1) / (tan(theta) - mu1).
  double
  cohesive_plane_edge(const FlowCase &c)
  {
    const auto  &k  = c.rheology.coefficients;
    const auto  &gr = c.rheology.grains;
    const double p  = k.k0 * gr.adhesion_force / gr.diameter *
                     std::sqrt(1 - k.mu1 * k.mu1) /
                     (std::tan(c.theta()) - k.mu1);
    return p / (c.rho_b() * c.problem.geometry.gravity * std::cos(c.theta()));
  }

  FlowCase
  cohesive_plane(double depth, double angle, double adhesion_force)
  {
    FlowCase c               = cohesive_plane_case(adhesion_force);
    c.problem.geometry.depth = depth;
    c.problem.geometry.angle = angle;
    return c;
  }

  coupling::ShearLayer
  plane_layer(const FlowCase &c)
  {
    return coupling::inclined_plane_layer(c.problem.geometry.depth,
                                          c.theta(),
                                          c.rho_b(),
                                          c.problem.geometry.gravity);
  }

  // The plane parameter sets of the tests: the default scene, steep and
  // shallow, gentle and deep (3 m at 17 degrees: a plug of 86 mm, where
  // the finite-element estimate at 3 refinements is 10 % too thick), near
  // arrest by angle (18.5 degrees: plug 31 of 40 mm) and by depth (9 mm:
  // plug 8.1 mm), a thick plug (fc = 3 N/m) and a strong drive (35
  // degrees).
  struct PlaneSet
  {
    const char *name;
    double      depth, angle, adhesion_force;
  };
  const std::vector<PlaneSet> plane_sets = {{"default", 0.04, 25, 1},
                                            {"steep shallow", 0.02, 30, 1},
                                            {"gentle deep", 3.0, 17, 1},
                                            {"arrest by angle", 0.04, 18.5, 1},
                                            {"arrest by depth", 0.009, 25, 1},
                                            {"thick plug", 0.04, 25, 3},
                                            {"strong drive", 0.04, 35, 1}};
} // namespace

TEST(PlugEdge, EquilibriumEdgeIsTheClosedFormYieldPoint)
{
  // Bisected to adjacent doubles: the closed forms to a few round-offs.
  constexpr double round_off = 1e-13;
  for (const auto &set : plane_sets)
    {
      SCOPED_TRACE(set.name);
      const auto   c = cohesive_plane(set.depth, set.angle, set.adhesion_force);
      const auto   plug = continuum::equilibrium_plug(*c.law(), plane_layer(c));
      const double edge = cohesive_plane_edge(c);
      EXPECT_TRUE(plug.flowing);
      EXPECT_NEAR(plug.thickness, edge, round_off * edge);
    }
  // Constant cohesion, tau = mu(I) p + c.
  const auto   cc   = constant_cohesion_case(40);
  const auto   plug = continuum::equilibrium_plug(*cc.law(), plane_layer(cc));
  const double zp =
    coupling::constant_cohesion_plug_thickness(40,
                                               cc.rho_b(),
                                               cc.problem.geometry.gravity,
                                               cc.theta(),
                                               cc.rheology.coefficients.mu1);
  EXPECT_NEAR(plug.thickness, zp, round_off * zp);
  // Chute: |x| < x_c = mu1 P / (rho_b g).
  const auto ch         = chute_case();
  const auto g          = ch.problem.geometry;
  const auto chute_plug = continuum::equilibrium_plug(
    *ch.law(),
    coupling::vertical_chute_layer(
      g.half_width, g.confining_pressure, ch.rho_b(), g.gravity));
  const double xc = ch.rheology.coefficients.mu1 * g.confining_pressure /
                    (ch.rho_b() * g.gravity);
  EXPECT_NEAR(chute_plug.thickness, xc, round_off * xc);
  // Bagnold yields everywhere below the surface (sigma - tau(0, p) = (tan
  // theta - mu1) p > 0): no plug; and a cohesive layer thinner than its
  // plug does not flow, the plug is the layer.
  const auto bagnold = bagnold_case();
  EXPECT_EQ(
    continuum::equilibrium_plug(*bagnold.law(), plane_layer(bagnold)).thickness,
    0);
  const auto thin = constant_cohesion_case(40, 0.8 * zp);
  const auto thin_plug =
    continuum::equilibrium_plug(*thin.law(), plane_layer(thin));
  EXPECT_FALSE(thin_plug.flowing);
  EXPECT_EQ(thin_plug.thickness, 0.8 * zp);
}

TEST(PlugEdge, SummaryPlugIsTheExactEdgeOnThePlane)
{
  // The solver's summary at 8 coarse cells x 3 refinements (the issue's
  // "refinement 3") reports the exact edge whatever the mesh; the
  // finite-element estimate is kept beside it (measured against the exact
  // edge: -0.2 % on the default scene, +10 % on the gentle deep plane,
  // -3.5 % under the strong drive: cells of 0.6, 47 and 0.6 mm).
  for (const auto &set : plane_sets)
    {
      SCOPED_TRACE(set.name);
      const auto   c = cohesive_plane(set.depth, set.angle, set.adhesion_force);
      const auto   s = c.run();
      const double edge = cohesive_plane_edge(c);
      EXPECT_TRUE(s.converged) << s.diagnosis;
      EXPECT_EQ(s.plug_method, "equilibrium");
      // The target is 1 %; the edge is bisected to round-off.
      EXPECT_NEAR(s.plug_thickness, edge, 1e-12 * edge);
      EXPECT_TRUE(s.flowing);
      // The estimate from the solution exists and is in the right place
      // to within a few cells.
      const double cell = set.depth / 64;
      EXPECT_NEAR(s.plug_thickness_from_solution, edge, 3 * cell);
    }
}

TEST(PlugEdge, SummaryPlugHalfWidthIsTheExactEdgeInTheChute)
{
  const auto   c  = chute_case();
  const auto   g  = c.problem.geometry;
  const auto   s  = c.run();
  const double xc = c.rheology.coefficients.mu1 * g.confining_pressure /
                    (c.rho_b() * g.gravity);
  EXPECT_EQ(s.plug_method, "equilibrium");
  EXPECT_NEAR(s.plug_thickness, xc, 1e-12 * xc);
  // The estimate: 9.91 against 9.85 mm at 4 x 2^3 cells (docs/flow.md).
  EXPECT_NEAR(s.plug_thickness_from_solution, xc, 0.01 * xc);
}

TEST(PlugEdge, ChannelEstimatorIsTheLinearCrossingOfTheYieldMargin)
{
  // The estimator the channel keeps: walking from the stress-free end, the
  // first profile point where eta_eff |grad u| reaches the yield stress,
  // the edge linearly interpolated in between. Exact for a margin linear in
  // s (the plane's, for a constant yield stress).
  std::vector<continuum::ProfilePoint> profile;
  for (int i = 0; i <= 10; ++i)
    {
      continuum::ProfilePoint pt;
      pt.s            = 0.1 * (10 - i); // from the end s = 1 to the wall
      pt.stress       = 2.0 * (1 - pt.s);
      pt.yield_stress = 0.7; // the edge at s = 0.65
      profile.push_back(pt);
    }
  std::vector<const continuum::ProfilePoint *> walk;
  for (const auto &pt : profile)
    walk.push_back(&pt);
  const auto plug = continuum::plug_from_stress_free_end(walk, 1.0, 1.0);
  EXPECT_TRUE(plug.flowing);
  EXPECT_NEAR(plug.thickness, 0.35, 1e-12);
}

TEST(PlugEdge, ChannelReportsItsEstimatorAndAPlugNoThinnerThanThePlanes)
{
  // The small cohesive channel of the regression cases (2h wide, 27
  // degrees): no 1D equilibrium, so the plug on the centre line comes from
  // the finite-element stress. The side walls carry part of the weight, so
  // the centre line's shear stress is below the plane's and its plug is no
  // thinner than the plane's exact edge (6.65 mm at fc = 1 N/m; measured
  // 8.73 mm), and it
  // lies inside the layer.
  FlowCase c                                  = channel_case();
  c.model                                     = "cohesive mu(I)";
  c.rheology.grains.adhesion_force            = 1.0;
  c.problem.discretization.coarse_cells       = 2;
  c.problem.discretization.global_refinements = 2;
  c.problem.discretization.adaptive_cycles    = 1;
  c.problem.solver.tolerance                  = 1e-10;
  c.problem.solver.linear_tolerance           = 1e-10;
  const auto s                                = c.run();
  ASSERT_TRUE(s.converged) << s.diagnosis;
  EXPECT_EQ(s.plug_method, "finite-element stress");
  EXPECT_EQ(s.plug_thickness, s.plug_thickness_from_solution);
  const auto plane = cohesive_plane(0.04, 27, 1.0);
  EXPECT_GE(s.plug_thickness, 0.99 * cohesive_plane_edge(plane));
  EXPECT_LT(s.plug_thickness, 0.04);
}
