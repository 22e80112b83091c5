#include <dem/local_solver.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace cohflow::dem;

namespace
{
  // Every result is a few flops from the inputs, all O(1): 1e-14 is a few
  // ulps of relative error.
  constexpr double tight = 1e-14;

  const LocalDelassus diagonal{2.0, 0.0, 6.0};
  // Positive definite with W_nt != 0 (det = 3*5 - 1.5^2 = 12.75).
  const LocalDelassus coupled{3.0, 1.5, 5.0};
  constexpr double    mu = 0.4;

  struct PostVelocity
  {
    double n, t;
  };

  PostVelocity
  velocity_after(double q_n, double q_t, const LocalDelassus &w, LocalImpulse r)
  {
    return {q_n + w.nn * r.n + w.nt * r.t, q_t + w.nt * r.n + w.tt * r.t};
  }
} // namespace

TEST(LocalSolver, OpenContactCarriesNoImpulse)
{
  for (const auto &w : {diagonal, coupled})
    {
      const auto r = solve_general_contact(0.3, -5.0, w, mu);
      EXPECT_EQ(r.n, 0.0);
      EXPECT_EQ(r.t, 0.0);
    }
  const auto r = solve_diagonal_contact(0.3, -5.0, diagonal, mu);
  EXPECT_EQ(r.n, 0.0);
  EXPECT_EQ(r.t, 0.0);
}

TEST(LocalSolver, DiagonalStickStopsTheContact)
{
  // -q/W = (0.5, 0.05): inside the cone 0.05 < 0.4 * 0.5.
  const auto r = solve_diagonal_contact(-1.0, -0.3, diagonal, mu);
  EXPECT_NEAR(r.n, 0.5, tight);
  EXPECT_NEAR(r.t, 0.05, tight);
  const auto u = velocity_after(-1.0, -0.3, diagonal, r);
  EXPECT_NEAR(u.n, 0.0, tight);
  EXPECT_NEAR(u.t, 0.0, tight);
}

TEST(LocalSolver, DiagonalSlidesOnBothSidesOfTheCone)
{
  for (const double sign : {1.0, -1.0})
    {
      // Stick would need |r_t| = 3/6 = 0.5 > 0.4 * 0.5 = 0.2.
      const auto r = solve_diagonal_contact(-1.0, -3.0 * sign, diagonal, mu);
      EXPECT_NEAR(r.n, 0.5, tight);
      EXPECT_NEAR(r.t, sign * mu * 0.5, tight);
      const auto u = velocity_after(-1.0, -3.0 * sign, diagonal, r);
      EXPECT_NEAR(u.n, 0.0, tight);
      EXPECT_LT(sign * u.t, 0.0); // slip opposes friction
    }
}

TEST(LocalSolver, GeneralStickIsTheInverseOfW)
{
  const double q_n = -2.0, q_t = -0.8;
  const auto   r = solve_general_contact(q_n, q_t, coupled, mu);
  // -W^{-1} q in closed form.
  EXPECT_NEAR(r.n, (5.0 * 2.0 - 1.5 * 0.8) / 12.75, tight);
  EXPECT_NEAR(r.t, (-1.5 * 2.0 + 3.0 * 0.8) / 12.75, tight);
  EXPECT_LE(std::abs(r.t), mu * r.n);
  const auto u = velocity_after(q_n, q_t, coupled, r);
  EXPECT_NEAR(u.n, 0.0, tight);
  EXPECT_NEAR(u.t, 0.0, tight);
}

TEST(LocalSolver, GeneralSlidesWithTheCoupledNormalImpulse)
{
  for (const double sign : {1.0, -1.0})
    {
      const double q_n = -1.0, q_t = -4.0 * sign;
      const auto   r = solve_general_contact(q_n, q_t, coupled, mu);
      // r_t = s mu r_n with u_n = 0: r_n = -q_n / (W_nn + s mu W_nt).
      const double r_n = 1.0 / (3.0 + sign * mu * 1.5);
      EXPECT_NEAR(r.n, r_n, tight);
      EXPECT_NEAR(r.t, sign * mu * r_n, tight);
      const auto u = velocity_after(q_n, q_t, coupled, r);
      EXPECT_NEAR(u.n, 0.0, tight);
      EXPECT_LT(sign * u.t, 0.0);
    }
}

TEST(LocalSolver, GeneralReducesToDiagonalWhenUncoupled)
{
  for (const double q_t : {-3.0, -0.3, 0.3, 3.0})
    {
      const auto a = solve_general_contact(-1.0, q_t, diagonal, mu);
      const auto b = solve_diagonal_contact(-1.0, q_t, diagonal, mu);
      EXPECT_NEAR(a.n, b.n, tight);
      EXPECT_NEAR(a.t, b.t, tight);
    }
}

TEST(LocalSolver, AdhesionHoldsTensionUpToTheLimit)
{
  // Separating free velocity q_n = 0.4 needs r_n = -0.2 to stop the
  // contact; the bond can give c = 0.5, so the contact stays closed.
  const double c = 0.5;
  const auto   r = solve_adhesive_contact<false>(0.4, 0.0, diagonal, mu, c);
  EXPECT_NEAR(r.n, -0.2, tight);
  EXPECT_NEAR(velocity_after(0.4, 0.0, diagonal, r).n, 0.0, tight);
}

TEST(LocalSolver, AdhesionBreaksAtTheTensionLimit)
{
  // q_n = 2 needs r_n = -1 < -c: the bond gives -c and the contact opens.
  const double c = 0.5;
  for (const bool general : {false, true})
    {
      const auto r = general ?
                       solve_adhesive_contact<true>(2.0, 0.3, coupled, mu, c) :
                       solve_adhesive_contact<false>(2.0, 0.3, diagonal, mu, c);
      EXPECT_NEAR(r.n, -c, tight);
      EXPECT_NEAR(r.t, 0.0, tight); // zero shifted normal: zero friction
      const auto &w = general ? coupled : diagonal;
      EXPECT_GT(velocity_after(2.0, 0.3, w, r).n, 0.0);
    }
}

TEST(LocalSolver, AdhesionShiftsTheCoulombCone)
{
  // Compressive r_n = 0.5, bond c = 0.5: threshold mu (r_n + c) = 0.4,
  // twice the cohesionless one; -q_t/W_tt = 0.3 sticks only with adhesion.
  const double c = 0.5;
  const auto   sticky =
    solve_adhesive_contact<false>(-1.0, -1.8, diagonal, mu, c);
  const auto no_bond = solve_diagonal_contact(-1.0, -1.8, diagonal, mu);
  EXPECT_NEAR(sticky.n, 0.5, tight);
  EXPECT_NEAR(sticky.t, 0.3, tight);
  EXPECT_NEAR(no_bond.t, 0.2, tight);

  // Sliding beyond the shifted cone: |r_t| = mu (r_n + c).
  const auto slide = solve_adhesive_contact<false>(-1.0, -6.0, diagonal, mu, c);
  EXPECT_NEAR(slide.t, mu * (slide.n + c), tight);

  // General block: slide on the shifted cone with u_n = 0.
  const auto g = solve_adhesive_contact<true>(-1.0, -6.0, coupled, mu, c);
  EXPECT_NEAR(g.t, mu * (g.n + c), tight);
  EXPECT_NEAR(velocity_after(-1.0, -6.0, coupled, g).n, 0.0, tight);
}

TEST(LocalSolver, ZeroAdhesionIsBitIdenticalToTheStandardLaw)
{
  for (const double q_n : {-1.0, -0.1, 0.2})
    for (const double q_t : {-4.0, -0.2, 0.0, 0.7, 5.0})
      {
        const auto a = solve_adhesive_contact<false>(q_n, q_t, diagonal, mu, 0);
        const auto b = solve_diagonal_contact(q_n, q_t, diagonal, mu);
        EXPECT_EQ(a.n, b.n);
        EXPECT_EQ(a.t, b.t);
        const auto c = solve_adhesive_contact<true>(q_n, q_t, coupled, mu, 0);
        const auto d = solve_general_contact(q_n, q_t, coupled, mu);
        EXPECT_EQ(c.n, d.n);
        EXPECT_EQ(c.t, d.t);
      }
}

TEST(LocalSolver, ConeProjectionIsTheClosestAdmissibleImpulse)
{
  const double c = 0.2;
  // Inside: unchanged.
  const auto inside = project_on_cone({1.0, 0.3}, mu, c);
  EXPECT_EQ(inside.n, 1.0);
  EXPECT_EQ(inside.t, 0.3);
  // Polar cone (mu |r_t| <= -(r_n + c)): the apex.
  const auto apex = project_on_cone({-2.0, 0.5}, mu, c);
  EXPECT_NEAR(apex.n, -c, tight);
  EXPECT_NEAR(apex.t, 0.0, tight);
  // Outside on either side: on the edge, and the correction is normal to it.
  for (const double sign : {1.0, -1.0})
    {
      const LocalImpulse r{0.5, 2.0 * sign};
      const auto         p = project_on_cone(r, mu, c);
      EXPECT_NEAR(std::abs(p.t), mu * (p.n + c), tight);
      // (r - p) . edge direction (1, s mu) = 0.
      EXPECT_NEAR((r.n - p.n) + sign * mu * (r.t - p.t), 0.0, tight);
    }
}

TEST(LocalSolver, FrictionlessConeProjectionKeepsTheNormalBound)
{
  // mu = 0: the cone is the half-line r_n >= -c, r_t = 0. An over-relaxed
  // opening (omega = 1.4 from r_n = 1 to 0 gives -0.4) must come back to
  // the bound, with and without adhesion (review of 57ce93c: the test
  // |r_t| <= mu (r_n + c) read 0 <= -0.0 and let it through).
  for (const double c : {0.0, 0.2})
    {
      const auto p = project_on_cone({-0.4 - c, 0.0}, 0.0, c);
      EXPECT_EQ(p.n, -c);
      EXPECT_EQ(p.t, 0.0);
      const auto inside = project_on_cone({0.7, 0.0}, 0.0, c);
      EXPECT_EQ(inside.n, 0.7);
    }
}
