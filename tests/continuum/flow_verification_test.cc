// The continuum solver against physics: closed forms, the semi-analytic
// profile, convergence under refinement and as epsilon -> 0.
#include <coupling/rheology_analytic.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "flow_cases.h"

using namespace cohflow;
using namespace cohflow::testing;

namespace
{
  /// Two solves of one problem that must agree to the solvers' tolerances
  /// (Newton 1e-7 ||F||, CG 1e-8): flux to 1e-6 relative, the error
  /// against the reference to 1e-6.
  void
  expect_same_solution(const continuum::FlowSummary &a,
                       const continuum::FlowSummary &b)
  {
    EXPECT_NEAR(a.flux, b.flux, 1e-6 * b.flux);
    EXPECT_NEAR(a.reference_l2_error.value(),
                b.reference_l2_error.value(),
                1e-6);
  }
} // namespace

TEST(FlowVerification, BagnoldConvergesAtTheExpectedOrder)
{
  // u ~ h^1.5 - (h - z)^1.5 has u'' ~ (h - z)^-1/2 at the free surface: u is
  // in H^s only for s < 2, so Q2 converges in L2 at order 2 (not 3) on
  // uniform meshes: the best approximation on the top cell of size H is
  // H^1.5 * H^0.5.
  std::vector<double> errors, sizes;
  for (unsigned int r = 1; r <= 4; ++r)
    {
      const auto s = bagnold_case(r).run();
      ASSERT_TRUE(s.converged) << s.diagnosis;
      EXPECT_EQ(s.reference, "Bagnold closed form");
      errors.push_back(s.reference_l2_error.value());
      sizes.push_back(0.04 / (4 << r));
    }
  for (std::size_t i = 1; i < errors.size(); ++i)
    {
      const double order =
        std::log(errors[i - 1] / errors[i]) / std::log(sizes[i - 1] / sizes[i]);
      // Order 2 expected; 1.8 leaves room for the pre-asymptotic range.
      EXPECT_GT(order, 1.8) << "refinement " << i;
      EXPECT_LT(order, 2.6) << "refinement " << i;
    }
  // 64 cells in depth: the error is below 1e-5 (measured 2e-6).
  EXPECT_LT(errors.back(), 1e-5);
}

TEST(FlowVerification, BagnoldSurfaceVelocityAndMeanVelocity)
{
  const auto   c  = bagnold_case(3);
  const auto   s  = c.run();
  const auto   l  = c.law();
  const double us = coupling::bagnold_velocity(
    l->coefficients(), l->grains(), 0.04, c.theta(), 0.6, 9.81, 0.04);
  // Nodal values of Q2 are accurate to ~ the L2 error (1e-5 here).
  EXPECT_NEAR(s.surface_velocity, us, 1e-4 * us);
  // Mean velocity = 3/5 of the surface velocity (flux per unit width / h).
  EXPECT_NEAR(s.flux / 0.04, 0.6 * us, 1e-4 * us);
  EXPECT_LT(s.plug_thickness, 1e-3 * 0.04);
  EXPECT_TRUE(s.flowing);
}

TEST(FlowVerification, ConstantCohesionPlugThickness)
{
  auto c                                      = constant_cohesion_case(40);
  c.problem.discretization.global_refinements = 4;
  const auto   s                              = c.run();
  const double zp = coupling::constant_cohesion_plug_thickness(
    40, c.rho_b(), 9.81, c.theta(), 0.29);
  ASSERT_TRUE(s.converged) << s.diagnosis;
  // The summary's plug is the equilibrium's exact edge. The solution's own
  // (where the FE stress crosses the yield stress, inside the cell with the
  // kink of u): measured 2.7 % low with 32 cells, 0.3 % with 64 and 128
  // cells (zeta_p = 17.0 mm); 1 % at 64 cells.
  EXPECT_NEAR(s.plug_thickness, zp, 1e-12 * zp);
  EXPECT_NEAR(s.plug_thickness_from_solution, zp, 0.01 * zp);
  // The velocity matches the semi-analytic profile (kink at the plug edge:
  // O(H^1.5) convergence; 1e-3 relative at this resolution).
  EXPECT_LT(s.reference_l2_error.value(), 1e-3);
}

TEST(FlowVerification, NoFlowBelowTheCohesiveHStop)
{
  const double zp = coupling::constant_cohesion_plug_thickness(
    40, 1500, 9.81, 25 * pi / 180, 0.29);
  const auto c = constant_cohesion_case(40, 0.8 * zp);
  const auto s = c.run();
  EXPECT_FALSE(s.flowing);
  EXPECT_NE(s.diagnosis.find("no flow"), std::string::npos) << s.diagnosis;
  // A regularized plug creeps at gammadot <~ epsilon: u_s <= epsilon h
  // times O(1) (tau/(tau_y - tau) stays below 5 here).
  EXPECT_LT(s.surface_velocity, 5 * 1e-3 * 0.8 * zp);
  EXPECT_TRUE(std::isfinite(s.surface_velocity));
  // The reference does not flow (u_ref = 0): no relative L2 error.
  EXPECT_FALSE(s.reference.empty());
  EXPECT_FALSE(s.reference_l2_error.has_value());
  EXPECT_EQ(s.to_text().find("L2"), std::string::npos) << s.to_text();
  EXPECT_NE(s.to_json().find("\"reference_l2_error\": null"),
            std::string::npos);
}

TEST(FlowVerification, VerticalChuteClosedForm)
{
  const auto   c  = chute_case();
  const auto   s  = c.run();
  const double xc = 0.29 * 500 / (c.rho_b() * 9.81);
  ASSERT_TRUE(s.converged) << s.diagnosis;
  EXPECT_EQ(s.reference, "vertical chute closed form");
  // The chute's largest u is on its centre line, in the plug's middle.
  EXPECT_EQ(s.names.velocity, "centre velocity");
  EXPECT_EQ(s.names.plug, "plug half-width");
  // Plug half-width mu1 P/(rho_b g) = 9.85 mm: exact in the summary, to
  // 1 % from the solution's stress crossing (9.91 mm).
  EXPECT_NEAR(s.plug_thickness, xc, 1e-12 * xc);
  EXPECT_NEAR(s.plug_thickness_from_solution, xc, 0.01 * xc);
  // Smooth profile apart from the kink at x_c: 1e-3 relative L2 at 32 cells.
  EXPECT_LT(s.reference_l2_error.value(), 1e-3);
  EXPECT_NEAR(s.surface_velocity,
              s.reference_surface_velocity,
              1e-3 * s.reference_surface_velocity);
}

TEST(FlowVerification, PressureDependentCohesionMatchesSemiAnalyticProfile)
{
  const auto c = cohesive_plane_case(1.0);
  const auto s = c.run();
  ASSERT_TRUE(s.converged) << s.diagnosis;
  EXPECT_EQ(s.rheology, "cohesive mu(I)");
  EXPECT_NE(s.reference.find("semi-analytic"), std::string::npos);
  // The reference is independent code (root bracketing per depth plus the
  // trapezoid rule on 8000 intervals, error ~1e-6). The FE profile has a
  // kink at the plug edge; 64 cells give ~3e-5 (measured), allow 1e-3.
  EXPECT_LT(s.reference_l2_error.value(), 1e-3);
  EXPECT_NEAR(s.surface_velocity,
              s.reference_surface_velocity,
              1e-3 * s.reference_surface_velocity);
  // Plug edge (where tau(0, p) = tan(theta) p): the summary's is the
  // equilibrium's, the reference's is resolved to its grid (h/8000 = 5
  // um); the solution's stress crossing to 5 % (measured 0.2 %).
  EXPECT_NEAR(s.plug_thickness, s.reference_plug_thickness, 0.04 / 8000);
  EXPECT_NEAR(s.plug_thickness_from_solution,
              s.reference_plug_thickness,
              0.05 * s.reference_plug_thickness);
  EXPECT_GT(s.plug_thickness, 0.1 * 0.04);
}

TEST(FlowVerification, RegularizationErrorVanishesAsEpsilonDecreases)
{
  // Bingham-like plug: the regularized solution creeps in the plug at
  // gammadot ~ epsilon; its error against the exact profile falls with
  // epsilon until the discretization error dominates.
  std::vector<double> errors;
  for (double eps : {1e-1, 1e-2, 1e-3})
    {
      auto c                              = constant_cohesion_case(40);
      c.problem.solver.regularization     = eps;
      c.problem.solver.continuation_steps = 1;
      const auto s                        = c.run();
      ASSERT_TRUE(s.converged) << eps << ": " << s.diagnosis;
      errors.push_back(s.reference_l2_error.value());
    }
  EXPECT_LT(errors[1], 0.5 * errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

TEST(FlowVerification, PeriodicStripEqualsZeroFluxStrip)
{
  // The 2D periodic version of the inclined plane: periodic sides and
  // zero-flux sides give the same y-independent solution, to solver
  // tolerance (Newton to 1e-7 ||F||, CG 1e-8: 1e-6 relative margin).
  auto       c                            = cohesive_plane_case(1.0);
  const auto a                            = c.run();
  c.problem.discretization.periodic_strip = true;
  const auto b                            = c.run();
  ASSERT_TRUE(a.converged && b.converged) << b.diagnosis;
  // Two columns of cells, the right side identified with the left one.
  EXPECT_EQ(b.n_cells, 2 * a.n_cells);
  EXPECT_NEAR(b.flux, a.flux, 1e-6 * a.flux);
  EXPECT_NEAR(b.surface_velocity,
              a.surface_velocity,
              1e-6 * a.surface_velocity);
  EXPECT_NEAR(b.reference_l2_error.value(), a.reference_l2_error.value(), 1e-6);
}

TEST(FlowVerification, AStripIsRefinedAlongItsProfileOnly)
{
  // The plane's 1D problem on one column of cells: each refinement doubles
  // the rows, so Q2 has 3 DoFs per node across the depth (2 x rows + 1
  // nodes), not (2 x rows + 1)^2. Its banded matrix is factorized
  // (Linear solver = automatic); AMG-CG on the same mesh gives the same
  // solution to the solvers' tolerances (Newton 1e-7 ||F||, CG 1e-8).
  auto c = cohesive_plane_case(1.0);
  for (const unsigned int r : {3u, 5u})
    {
      c.problem.discretization.global_refinements = r;
      const auto s                                = c.run();
      ASSERT_TRUE(s.converged) << s.diagnosis;
      const std::size_t rows = 8u << r;
      EXPECT_EQ(s.n_cells, rows);
      EXPECT_EQ(s.n_dofs, 3 * (2 * rows + 1));
      EXPECT_EQ(s.linear_iterations, 0u) << "direct solves";
      c.problem.solver.linear_solver = continuum::LinearSolver::amg_cg;
      const auto amg                 = c.run();
      c.problem.solver.linear_solver = continuum::LinearSolver::automatic;
      ASSERT_TRUE(amg.converged) << amg.diagnosis;
      EXPECT_GT(amg.linear_iterations, 0u);
      expect_same_solution(amg, s);
    }
}

TEST(FlowVerification, AtTheRoundOffFloorNewtonGoesOnWhileItsUpdateFalls)
{
  // The round-off floor of ||R||/||F|| grows 4x per refinement and 10x per
  // decade of 1/epsilon: here (r9, epsilon = 1e-6) it is 9.8e-3, above the
  // 1e-3 to which grid sequencing solves the coarse meshes and above what
  // the previous epsilon stage leaves. The residual cannot tell those
  // states from the discrete solution; the Newton updates can. Either path
  // must end at the discrete solution, whose error against the
  // unregularized reference is the regularization's own, 9.22e-9, give or
  // take the mesh's (~2e-9 at r9: 1.07e-8 at r8, 9.38e-9 at r9) and the
  // rounding of the solution itself (~3e-9: 1.27e-8 and 1.23e-8 at r10 and
  // r11, where it dominates): 0.4 x 9.22e-9 = 3.7e-9. Stopping at the floor
  // at once gave 6.7e-8 (sequenced) and 1.05e-7 (one mesh).
  auto c                                      = cohesive_plane_case(1.0);
  c.problem.discretization.global_refinements = 9;
  c.problem.solver.regularization             = 1e-6;
  const auto sequenced                        = c.run();
  c.problem.solver.coarse_mesh_levels         = 0;
  const auto one_mesh                         = c.run();
  ASSERT_TRUE(sequenced.converged && one_mesh.converged) << sequenced.diagnosis;
  ASSERT_TRUE(sequenced.regularization_error);
  const double regularization = *sequenced.regularization_error;
  std::cout << "round-off floor " << sequenced.roundoff_floor << ", L2 "
            << sequenced.reference_l2_error.value() << " (sequenced), "
            << one_mesh.reference_l2_error.value()
            << " (one mesh), regularization error " << regularization
            << std::endl;
  // The premise: the floor is above the coarse meshes' tolerance.
  EXPECT_GT(sequenced.roundoff_floor, 1e-3);
  EXPECT_GE(sequenced.newton_iterations_last_stage, 1u);
  for (const auto &s : {sequenced, one_mesh})
    EXPECT_NEAR(s.reference_l2_error.value(),
                regularization,
                0.4 * regularization);
}

TEST(FlowVerification, AConvergedProfileAsInitialGuessConvergesAtOnce)
{
  // Started from its own converged profile (the summary's samples,
  // interpolated linearly between the 7 per cell), the plane skips the
  // coarse meshes and Picard steps and is done in at most two Newton steps,
  // at the same solution; from u = 0 it takes ~19.
  auto       c    = cohesive_plane_case(1.0);
  const auto cold = c.run();
  ASSERT_TRUE(cold.converged);
  for (const auto &p : cold.profile)
    c.problem.solver.initial_profile.emplace_back(p.s, p.u);
  const auto warm = c.run();
  ASSERT_TRUE(warm.converged) << warm.diagnosis;
  EXPECT_EQ(warm.picard_iterations, 0u);
  EXPECT_LE(warm.newton_iterations, 2u);
  EXPECT_GT(cold.newton_iterations, 10u);
  expect_same_solution(warm, cold);
}

TEST(FlowVerification, RoundOffFloorScalesWithPlugViscosityAndMesh)
{
  // The round-off floor of |R|/|F| (the residual of the exact discrete
  // solution rounded to doubles, estimated from the tangent, the solution
  // and the unit round-off) is set by the plug: K_ij ~ eta_plug =
  // tau_y/epsilon against F_i ~ f h^2, so it grows by 4 per global
  // refinement and by 10 per decade of 1/epsilon. On the default cohesive
  // plane (387 DoFs) it lies far below the tolerance (the criterion does
  // not act there); it reaches 1e-2 at 1.3e6 DoFs (docs/flow.md).
  auto       c                                = cohesive_plane_case(1.0);
  const auto r3                               = c.run();
  c.problem.discretization.global_refinements = 4;
  const auto r4                               = c.run();
  c.problem.discretization.global_refinements = 3;
  c.problem.solver.regularization             = 1e-2;
  const auto coarse_epsilon                   = c.run();
  ASSERT_TRUE(r3.converged && r4.converged && coarse_epsilon.converged);
  ASSERT_GT(r3.roundoff_floor, 0);
  std::cout << "round-off floors: " << r3.roundoff_floor << " (r3), "
            << r4.roundoff_floor << " (r4), " << coarse_epsilon.roundoff_floor
            << " (r3, epsilon = 1e-2)" << std::endl;
  // Measured 2.4e-9, 9.8e-9 and 2.4e-10 (at the final states).
  EXPECT_LT(r3.roundoff_floor, 0.1 * c.problem.solver.tolerance);
  // 4 and 10 up to how the plug's viscosity varies over the few last
  // iterates where the floor is evaluated and the plug edge moves by a
  // cell: a factor 1.5 either way.
  EXPECT_GT(r4.roundoff_floor / r3.roundoff_floor, 4 / 1.5);
  EXPECT_LT(r4.roundoff_floor / r3.roundoff_floor, 4 * 1.5);
  EXPECT_GT(r3.roundoff_floor / coarse_epsilon.roundoff_floor, 10 / 1.5);
  EXPECT_LT(r3.roundoff_floor / coarse_epsilon.roundoff_floor, 10 * 1.5);
}

TEST(FlowVerification, AccurateSolutionsAtTheRoundOffFloorConverge)
{
  // The default cohesive plane with a stiff plug (viscosity tau_y/epsilon):
  // the round-off floor of |R|/|F| lies above 100 times the tolerance, at
  // 2.4e-5 for epsilon = 1e-7 (tolerance 1e-7), at 2.4e-7 for epsilon =
  // 1e-5 with tolerance 1e-9. Newton reaches it in ~10 steps on the final
  // mesh, then can only wander about it: a test that looks for the floor
  // only below 100 tolerance reported failure after 127 Newton steps (40
  // on every continuation stage) although the solution is as accurate as
  // the discretization allows.
  const std::vector<std::pair<double, double>> cases = {{1e-7, 1e-7},
                                                        {1e-5, 1e-9}};
  for (const auto &[epsilon, tolerance] : cases)
    {
      auto c                          = cohesive_plane_case(1.0);
      c.problem.solver.regularization = epsilon;
      c.problem.solver.tolerance      = tolerance;
      const auto s                    = c.run();
      SCOPED_TRACE("epsilon " + std::to_string(epsilon));
      ASSERT_TRUE(s.converged) << s.diagnosis;
      EXPECT_TRUE(s.converged_at_roundoff_floor);
      EXPECT_GT(s.final_residual, 100 * tolerance);
      EXPECT_LE(s.final_residual, 2 * s.roundoff_floor);
      EXPECT_EQ(s.convergence_test, "round-off floor");
      // The worst case of the rounding lies above its expected value and at
      // most sqrt(3 n) = 8.7 times it for Q2 rows of n <= 25 entries
      // (measured 3.4-3.5 on the planes).
      EXPECT_GT(s.roundoff_bound, s.roundoff_floor);
      EXPECT_LT(s.roundoff_bound, std::sqrt(3.0 * 25) * s.roundoff_floor);
      EXPECT_NE(s.diagnosis.find("converged to the round-off floor ("),
                std::string::npos)
        << s.diagnosis;
      // Measured 43 and 24 steps over the three meshes (20 at epsilon =
      // 1e-3: the plug edge's damped phase grows with log(1/epsilon));
      // wandering at the floor costs 40 per stage.
      EXPECT_LT(s.newton_iterations, 60u);
      // Measured 3.2e-7 and 2.7e-7 against the semi-analytic profile (8.1e-6
      // at epsilon = 1e-3, the regularization's error): as accurate as the
      // unconverged runs were, bounded with a factor 3.
      EXPECT_LT(s.reference_l2_error.value(), 1e-6);
    }
}

TEST(FlowVerification, AnUnfinishedSolveIsNotConverged)
{
  // Three Newton steps and no continuation: far above the round-off floor
  // (|R|/|F| ~ 1e-2 against a floor ~ 1e-9), which must not pass for
  // convergence.
  auto c                                 = cohesive_plane_case(1.0);
  c.problem.solver.max_newton_iterations = 3;
  c.problem.solver.continuation_steps    = 0;
  const auto s                           = c.run();
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.converged_at_roundoff_floor);
  EXPECT_GT(s.final_residual, 100 * s.roundoff_floor);
  EXPECT_NE(s.diagnosis.find("did not reach"), std::string::npos)
    << s.diagnosis;
}

TEST(FlowVerification, LineSearchOnThePotentialGivesTheSameSolution)
{
  // The line search changes the path, not the solution: the damped steps
  // chosen by the dissipation potential's slope (the default) and by
  // halving on ||R|| end at the same discrete solution to solver tolerance
  // (1e-6 relative, as above). On this plane the potential's slope does
  // choose steps: the interpolated coarse plug edge is cut back to the
  // yield surface (docs/performance.md).
  auto c = cohesive_plane_case(1.0);
  ASSERT_TRUE(c.problem.solver.line_search_on_energy);
  const auto energy                      = c.run();
  c.problem.solver.line_search_on_energy = false;
  const auto residual                    = c.run();
  ASSERT_TRUE(energy.converged && residual.converged) << energy.diagnosis;
  // Damped steps chosen by the potential (energy_steps counts only
  // lambda < 1), and the path never left the increasing flow curve.
  EXPECT_GT(energy.energy_steps, 0u);
  EXPECT_EQ(energy.energy_fallbacks, 0u);
  EXPECT_EQ(residual.energy_steps, 0u);
  // The potential's damped steps are not halvings of 1: its lengths are
  // bisection points (e.g. 0.28, 0.11), halving on ||R|| gives 2^-k.
  bool bisected = false;
  for (const auto &step : energy.history)
    bisected =
      bisected || (step.step_length < 1 &&
                   std::abs(std::log2(step.step_length) -
                            std::round(std::log2(step.step_length))) > 1e-9);
  EXPECT_TRUE(bisected);
  EXPECT_NEAR(energy.flux, residual.flux, 1e-6 * residual.flux);
  EXPECT_NEAR(energy.surface_velocity,
              residual.surface_velocity,
              1e-6 * residual.surface_velocity);
  EXPECT_NEAR(energy.plug_thickness, residual.plug_thickness, 1e-9);
}

TEST(FlowVerification, RegularizationErrorEstimateIsTheErrorNoMeshRemoves)
{
  // The regularized law's exact 1D profile against the unregularized one
  // is the error a solution keeps as the mesh is refined; where it
  // dominates, the estimate is the measured L2 error against the
  // semi-analytic profile. Measured (8 coarse cells; estimate / measured):
  // default plane at epsilon = 1e-3, 8.94e-6 / 8.11e-6 (3 refinements),
  // 8.94e-6 / 9.3e-6 (5); near arrest by depth (h = 9 mm), 1.13e-2 /
  // 1.11e-2 and 1.13e-2 / 1.13e-2. 25 % either way covers the mesh's share
  // at 3 refinements.
  auto c = cohesive_plane_case(1.0);
  for (const double depth : {0.04, 0.009})
    {
      SCOPED_TRACE("depth " + std::to_string(depth));
      c.problem.geometry.depth = depth;
      const auto s             = c.run();
      ASSERT_TRUE(s.regularization_error.has_value());
      const double ratio =
        *s.regularization_error / s.reference_l2_error.value();
      EXPECT_GT(ratio, 0.8);
      EXPECT_LT(ratio, 1.25);
      // Above the stated accuracy 1e-3 a warning; below it, a note that
      // the regularization is most of the error.
      const bool warned =
        s.diagnosis.find("warning: the regularization") != std::string::npos;
      EXPECT_EQ(warned, *s.regularization_error > 1e-3) << s.diagnosis;
      EXPECT_NE(s.diagnosis.find("the regularization (epsilon = 0.001) alone "
                                 "changes the profile by"),
                std::string::npos)
        << s.diagnosis;
    }
  // Linear in epsilon (the plug creeps at epsilon sigma / tau_y, the
  // sheared zone moves by O(epsilon) where its rate is O(epsilon)):
  // measured 8.94e-6 and 9.09e-8 at 1e-3 and 1e-5 on the default plane.
  c.problem.geometry.depth        = 0.04;
  const auto coarse               = c.run();
  c.problem.solver.regularization = 1e-5;
  const auto   fine               = c.run();
  const double decades =
    std::log10(*coarse.regularization_error / *fine.regularization_error);
  EXPECT_NEAR(decades, 2, 0.1);
  // The channel has no 1D equilibrium: the plug's creep bound.
  auto channel                                      = c;
  channel.problem.geometry.scene                    = "inclined channel";
  channel.problem.geometry.half_width               = 0.04;
  channel.problem.discretization.coarse_cells       = 2;
  channel.problem.discretization.global_refinements = 2;
  channel.problem.discretization.adaptive_cycles    = 0;
  channel.problem.solver.regularization             = 1e-3;
  const auto ch                                     = channel.run();
  ASSERT_TRUE(ch.regularization_error.has_value());
  EXPECT_DOUBLE_EQ(*ch.regularization_error,
                   1e-3 * ch.plug_thickness / ch.surface_velocity);
}

// An Accuracy target: epsilon is lowered from Regularization by decades
// until the regularization's own error is at most half the target, and the
// solution then meets the target against the semi-analytic profile where
// the mesh resolves it (the paper's law on the default plane, 4
// refinements: 8.9e-6 at epsilon = 1e-3, 8.9e-7 at 1e-4, so 1e-5 with
// 9.1e-8 of its own). A target the regularization cannot reach in 6
// decades is said to be out of reach, with the error it got to.
TEST(FlowVerification, AnAccuracyTargetChoosesTheRegularization)
{
  auto c                                      = cohesive_plane_case(1.0);
  c.problem.discretization.global_refinements = 4;
  c.problem.solver.accuracy                   = 1e-6;
  const auto s                                = c.run();
  EXPECT_TRUE(s.converged) << s.diagnosis;
  EXPECT_NEAR(s.epsilon, 1e-5, 1e-17);
  EXPECT_DOUBLE_EQ(s.accuracy, 1e-6);
  ASSERT_TRUE(s.regularization_error.has_value());
  EXPECT_LE(*s.regularization_error, 0.5e-6);
  EXPECT_LE(s.reference_l2_error.value(), 1e-6);
  EXPECT_EQ(s.diagnosis.find("out of reach"), std::string::npos) << s.diagnosis;

  c.problem.discretization.global_refinements = 2;
  c.problem.solver.accuracy                   = 1e-13;
  const auto unreachable                      = c.run();
  EXPECT_NEAR(unreachable.epsilon, 1e-9, 1e-21); // 6 decades below 1e-3
  EXPECT_NE(unreachable.diagnosis.find("the accuracy target 1e-13 is out of "
                                       "reach of the regularization"),
            std::string::npos)
    << unreachable.diagnosis;
}

// The flux of a mu(I) channel like the shipped scene (27
// degrees, 8 cm wide and 4 cm deep, no adaptive cycles): on uniform meshes
// its successive differences halve with h (first order: the corners
// where the side walls meet the free surface), on meshes graded toward
// those sides with power 2 they fall four-fold (second order). Measured,
// refinements 2-6: uniform 5.9e-3 ... 3.4e-4 relative, graded 4.0e-4 ...
// 1.3e-6 (docs/flow.md). The bounds: 2 +- 0.5 and 4 +- 0.5 for the ratio
// of the differences over refinements 2, 3, 4.
TEST(FlowVerification, AGradedChannelMeshConvergesTheFluxAtSecondOrder)
{
  FlowCase   c     = channel_case();
  const auto ratio = [&](double grading) {
    c.problem.discretization.grading = grading;
    std::vector<double> flux;
    for (unsigned int r = 2; r <= 4; ++r)
      {
        c.problem.discretization.global_refinements = r;
        const auto s                                = c.run();
        EXPECT_TRUE(s.converged) << s.diagnosis;
        flux.push_back(s.flux);
      }
    return (flux[1] - flux[0]) / (flux[2] - flux[1]);
  };
  EXPECT_NEAR(ratio(1), 2, 0.5);
  EXPECT_NEAR(ratio(2), 4, 0.5);
}

TEST(FlowVerification, TheChannelSolvedDirectlyEqualsItsAmgSolution)
{
  // Linear solver = direct on a 2D cross-section (a sparse factorization,
  // not banded): the same solution as ML AMG-CG, to the solvers'
  // tolerances (Newton 1e-7 ||F||, CG 1e-8).
  FlowCase c                                  = channel_case();
  c.problem.discretization.global_refinements = 2;
  const auto amg                              = c.run();
  c.problem.solver.linear_solver              = continuum::LinearSolver::direct;
  const auto direct                           = c.run();
  ASSERT_TRUE(amg.converged && direct.converged) << direct.diagnosis;
  EXPECT_EQ(amg.linear_solver, "AMG CG");
  EXPECT_EQ(direct.linear_solver, "direct");
  EXPECT_EQ(direct.linear_iterations, 0u);
  EXPECT_NEAR(direct.flux, amg.flux, 1e-6 * amg.flux);
  EXPECT_NEAR(direct.surface_velocity,
              amg.surface_velocity,
              1e-6 * amg.surface_velocity);
}
