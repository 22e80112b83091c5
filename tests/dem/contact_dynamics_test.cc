#include <dem/contact_dynamics.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace cohflow::dem;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  SolverSettings
  tight_settings(double h = 1e-3)
  {
    SolverSettings s;
    s.time_step  = h;
    s.tolerance  = 1e-12;
    s.max_sweeps = 20000;
    return s;
  }

  /// A fixed row of touching disks of radius 0.5 centred on y = @p y, as
  /// one cluster spanning the periodic width @p width.
  std::size_t
  add_fixed_row(ContactDynamics &engine, double width, double y)
  {
    std::vector<Eigen::Vector2d> offsets;
    std::vector<double>          radii;
    const int                    n = static_cast<int>(std::round(width));
    for (int k = 0; k < n; ++k)
      {
        offsets.emplace_back(k + 0.5 - 0.5 * width, 0.0);
        radii.push_back(0.5);
      }
    const auto wall =
      engine.add_cluster({0.5 * width, y}, offsets, radii, 1.0, 1.0);
    for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
      engine.impose_velocity(wall, dof, 0.0);
    return wall;
  }

  /// Disk resting on top of a fixed huge disk (a flat rough incline to
  /// 1e-6 over the distances travelled here), gravity tilted by @p angle.
  struct Incline
  {
    ContactDynamics engine{tight_settings()};
    std::size_t     disk = 0;

    Incline(double angle, bool lock_rotation)
    {
      const double big = 1e5;
      disk             = engine.add_disk({0.0, 0.5}, 0.5, 1.0);
      add_cluster_base(big);
      if (lock_rotation)
        engine.impose_velocity(disk, Dof::rotation, 0.0);
      engine.enable_gravity({std::sin(angle), -std::cos(angle)});
    }

    void
    add_cluster_base(double big)
    {
      const auto base =
        engine.add_cluster({0.0, -big}, {{0.0, 0.0}}, {big}, 1.0, 1.0);
      for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
        engine.impose_velocity(base, dof, 0.0);
    }

    void
    run(int steps)
    {
      for (int s = 0; s < steps; ++s)
        engine.step();
    }
  };
} // namespace

TEST(ContactDynamics, AdhesiveBondHoldsBelowTheAdhesionForce)
{
  // f_c = 2 pi chi sqrt(R R) = pi chi = 1 for chi = 1/pi. Every rule: a
  // touching pair is at contact for each.
  for (const auto rule : {AdhesionRule::gap_tolerance,
                          AdhesionRule::contact_history,
                          AdhesionRule::held_bond})
    for (const double pull : {0.9, 1.1})
      {
        SCOPED_TRACE(name_of(rule));
        ContactDynamics engine(tight_settings());
        engine.enable_adhesion(1 / pi, 1e-9, rule);
        const auto a = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
        const auto b = engine.add_disk({1.0, 0.0}, 0.5, 1.0);
        engine.set_external_force(a, {-pull, 0}, 0);
        engine.set_external_force(b, {pull, 0}, 0);
        engine.step();
        const double m = engine.mass(a), h = 1e-3;
        const double separation_rate =
          engine.velocity(b).x() - engine.velocity(a).x();
        if (pull < 1)
          {
            // Zero up to the rounding of the free velocity h F / m ~ 1e-3
            // (an FMA build leaves 1e-20).
            EXPECT_NEAR(separation_rate, 0.0, 1e-15);
            for (int s = 0; s < 200; ++s)
              engine.step();
            EXPECT_EQ(engine.position(b).x() - engine.position(a).x(), 1.0);
            EXPECT_NEAR(engine.snapshot().contacts.at(0).f_n, -pull, 1e-12);
          }
        else
          {
            // First step: the bond gives at most f_c; relative velocity
            // 2 h (F - f_c) / m (a few ulps).
            EXPECT_NEAR(separation_rate, 2 * h * (pull - 1) / m, 1e-15);
            for (int s = 0; s < 200; ++s)
              engine.step();
            // Once open the pair feels nothing: the relative velocity after
            // step k is u_k = 2 h (k F - f_c) / m, and theta = 1/2 moves the
            // gap by h (u_{k-1} + u_k) / 2 per step.
            double expected = 0, u_previous = 0;
            for (int k = 1; k <= 201; ++k)
              {
                const double u_k = 2 * h * (k * pull - 1) / m;
                expected += 0.5 * h * (u_previous + u_k);
                u_previous = u_k;
              }
            const double gap =
              engine.position(b).x() - engine.position(a).x() - 1;
            EXPECT_NEAR(gap, expected, 1e-9 * expected);
          }
      }
}

TEST(ContactDynamics, OnlyTheGapToleranceRuleCapturesAnOpenPair)
{
  // Two disks at rest, a gap of half the tolerance apart, no force: the
  // gap-tolerance rule pulls them shut (the capture that makes its results
  // depend on h); under the bond rules they never touched and stay put.
  const double tolerance = 1e-3, gap = 0.5 * tolerance;
  for (const auto rule : {AdhesionRule::gap_tolerance,
                          AdhesionRule::contact_history,
                          AdhesionRule::held_bond})
    {
      SCOPED_TRACE(name_of(rule));
      ContactDynamics engine(tight_settings());
      engine.enable_adhesion(1 / pi, tolerance, rule);
      const auto a = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
      const auto b = engine.add_disk({1.0 + gap, 0.0}, 0.5, 1.0);
      for (int s = 0; s < 100; ++s)
        engine.step();
      const double now = engine.position(b).x() - engine.position(a).x() - 1;
      if (rule == AdhesionRule::gap_tolerance)
        EXPECT_LT(now, 1e-12); // closed (anticipation stops it at contact)
      else
        {
          EXPECT_EQ(engine.position(b).x(), 1.0 + gap);
          EXPECT_EQ(engine.velocity(a).norm() + engine.velocity(b).norm(), 0.0);
        }
    }
}

TEST(ContactDynamics, ABondMadeByATouchHoldsUntilTheBreakDistance)
{
  // Disk b arrives at a resting disk a (e = 0: they move on together,
  // overlapping by theta h u as Moreau-Jean does), then the two are pulled
  // apart with 0.9 f_c: the touch bonded them, so the pull is resisted
  // although the pair was open when the run began. With 1.1 f_c the bond
  // breaks once the gap exceeds the break distance and never pulls again:
  // the separation speed then grows by exactly 2 h F / m per step.
  for (const auto rule :
       {AdhesionRule::contact_history, AdhesionRule::held_bond})
    for (const double pull : {0.9, 1.1})
      {
        SCOPED_TRACE(name_of(rule) + " " + std::to_string(pull));
        ContactDynamics engine(tight_settings());
        engine.enable_adhesion(1 / pi, 1e-6, rule);
        const auto a = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
        const auto b = engine.add_disk({1.01, 0.0}, 0.5, 1.0);
        engine.set_velocity(b, {-1.0, 0.0}, 0.0);
        for (int s = 0; s < 50; ++s)
          engine.step();
        const double u_closed = engine.velocity(b).x() - engine.velocity(a).x();
        ASSERT_NEAR(u_closed, 0.0, 1e-14); // they met and move together
        const double touching = engine.position(b).x() - engine.position(a).x();
        engine.set_external_force(a, {-pull, 0}, 0);
        engine.set_external_force(b, {pull, 0}, 0);
        for (int s = 0; s < 200; ++s)
          engine.step();
        const double now = engine.position(b).x() - engine.position(a).x();
        const double u   = engine.velocity(b).x() - engine.velocity(a).x();
        if (pull < 1)
          {
            // Both disks drift at -1/2: positions round, the pair does not
            // open.
            EXPECT_NEAR(now, touching, 1e-12);
            EXPECT_NEAR(u, 0.0, 1e-14);
            // A held bond closes back even the rounding of the positions
            // (an ulp of x ~ 0.1 over theta h^2, times m: ~1e-11).
            const double f_tolerance =
              rule == AdhesionRule::held_bond ? 1e-9 : 1e-12;
            EXPECT_NEAR(engine.snapshot().contacts.at(0).f_n,
                        -pull,
                        f_tolerance);
          }
        else
          {
            EXPECT_GT(now - 1, 1e-3); // broke and kept separating
            // The bond pulled (with f_c on each disk) for t_bond of the 200
            // steps: u = 2 (F T - f_c t_bond) / m. The break distance is the
            // tolerance from the collision's overlap (5e-4 here), so t_bond
            // is the time to open by 1e-6 under the net pull, sqrt(tol m /
            // (F - f_c)) = 2.8e-3, give or take a step -- not the 0.063 it
            // takes to cross the overlap as well.
            const double m      = engine.mass(a);
            const double t_bond = pull * 200 * 1e-3 - 0.5 * u * m;
            EXPECT_GT(t_bond, 0);
            EXPECT_LT(t_bond, std::sqrt(1e-6 * m / (pull - 1)) + 2e-3);
            engine.step();
            const double du =
              engine.velocity(b).x() - engine.velocity(a).x() - u;
            EXPECT_NEAR(du, 2 * 1e-3 * pull / engine.mass(a), 1e-15);
          }
      }
}

TEST(ContactDynamics, AHeldBondSurvivesTheCreepOfAPressedSlidingPair)
{
  // Disk b lands on the fixed disk a at u = 1 (the first negative mid-step
  // gap, -5e-4 from this start, stays as the overlap), then slides over it at
  // v_t = 0.1 pressed by f_c. The velocity-level constraint lets the gap creep
  // by ~(h v_t)^2 / 2 per step out of the overlap: 3e-5 in 1500 steps, beyond
  // the break distance 1e-5. Then b is pulled off with 0.5 f_c. Under contact
  // history the crept bond is gone and b leaves; held at its reference gap it
  // resists the pull.
  const double h = 2e-3, break_distance = 1e-5;
  for (const auto rule :
       {AdhesionRule::contact_history, AdhesionRule::held_bond})
    {
      SCOPED_TRACE(name_of(rule));
      ContactDynamics engine(tight_settings(h));
      engine.enable_adhesion(1 / pi, break_distance, rule); // f_c = 1
      const auto a = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
      for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
        engine.impose_velocity(a, dof, 0.0);
      const auto b = engine.add_disk({0.0, 1.0105}, 0.5, 1.0);
      engine.set_velocity(b, {0.0, -1.0}, 0.0);
      engine.impose_velocity(b, Dof::x, 0.1);
      engine.impose_velocity(b, Dof::rotation, 0.0);
      for (int s = 0; s < 6; ++s)
        engine.step();
      const double landed = engine.snapshot().contacts.at(0).gap;
      ASSERT_NEAR(landed, -5e-4, 1e-5);
      engine.set_external_force(b, {0.0, -1.0}, 0);
      for (int s = 0; s < 1500; ++s)
        engine.step();
      const double crept = engine.snapshot().contacts.at(0).gap - landed;
      const auto  &bonds = engine.bond_statistics();
      EXPECT_EQ(bonds.bonded_contacts, 1500u); // the landing step bonded it
      engine.set_external_force(b, {0.0, 0.5}, 0);
      for (int s = 0; s < 200; ++s)
        engine.step();
      const double gap = (engine.position(b) - engine.position(a)).norm() - 1;
      if (rule == AdhesionRule::contact_history)
        {
          EXPECT_GT(crept, 2 * break_distance);
          EXPECT_GT(bonds.lapsed_while_pressed, 0u); // reported as such
          EXPECT_GT(gap, 1e-2); // pulled off: 0.5 f_c / m t^2 / 2 ~ 0.04
        }
      else
        {
          // Closed back every step: what is left is the creep of the step
          // since, below (h v_t)^2 / 2 = 2e-8.
          EXPECT_LT(std::abs(crept), 2e-8);
          EXPECT_EQ(bonds.lapsed_while_pressed, 0u);
          EXPECT_LT(gap, landed + break_distance);
        }
    }
}

TEST(ContactDynamics, LockedDiskSticksOnAnInclineBelowTheFrictionAngle)
{
  Incline incline(std::atan(0.3), true); // tan(theta) = 0.3 < mu_s = 0.4
  incline.run(300);
  // Exact zero is expected from the closed form; 1e-12 allows rounding.
  EXPECT_LT(incline.engine.velocity(incline.disk).norm(), 1e-12);
  EXPECT_NEAR(incline.engine.position(incline.disk).y(), 0.5, 1e-12);
}

TEST(ContactDynamics, LockedDiskSlidesWithTheCoulombAcceleration)
{
  const double theta = std::atan(0.7);
  Incline      incline(theta, true);
  incline.run(300);
  const double a = std::sin(theta) - 0.4 * std::cos(theta);
  const double t = incline.engine.time();
  // The base's curvature tilts the normal by x/R ~ 1e-7 over this run.
  EXPECT_NEAR(incline.engine.velocity(incline.disk).x(), a * t, 1e-6 * a * t);
  EXPECT_NEAR(incline.engine.velocity(incline.disk).y(), 0.0, 1e-7);
}

TEST(ContactDynamics, FreeDiskRollsWithoutSlipBelowThreeMu)
{
  // Solid disk: a = (2/3) g sin(theta) while tan(theta) < 3 mu_s.
  const double theta = std::atan(0.7);
  Incline      incline(theta, false);
  incline.run(300);
  const double t = incline.engine.time();
  const double v = incline.engine.velocity(incline.disk).x();
  EXPECT_NEAR(v, 2.0 / 3.0 * std::sin(theta) * t, 1e-6 * v);
  // Rolling: the contact point is at rest, omega R = -v.
  EXPECT_NEAR(incline.engine.angular_velocity(incline.disk) * 0.5, -v, 1e-9);
}

TEST(ContactDynamics, ObliqueCollisionConservesMomentumAndDoesNotRebound)
{
  ContactDynamics engine(tight_settings(1e-3));
  const auto      a = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
  const auto      b = engine.add_disk({1.3, 0.4}, 0.3, 2.0);
  engine.set_velocity(a, {1.0, 0.2}, 3.0);
  engine.set_velocity(b, {-2.0, -0.5}, -1.0);
  const auto momentum = [&] {
    return Eigen::Vector2d(engine.mass(a) * engine.velocity(a) +
                           engine.mass(b) * engine.velocity(b));
  };
  const Eigen::Vector2d p0      = momentum();
  bool                  touched = false;
  for (int s = 0; s < 1000; ++s)
    {
      engine.step();
      // Roundoff of a few impulse updates on O(1) momenta.
      EXPECT_NEAR((momentum() - p0).norm(), 0.0, 1e-13);
      const auto snap = engine.snapshot();
      for (const auto &c : snap.contacts)
        if (c.f_n > 0)
          {
            touched = true;
            // Zero restitution with gap anticipation: a compressive impulse
            // leaves exactly the approach speed that closes the mid-step
            // gap by the end of the step, g / (h/2) (or removes the set
            // share of an overlap), and no rebound (NLGS converged to
            // 1e-12, velocities O(1)).
            const Eigen::Vector2d dv = snap.velocity[c.j] - snap.velocity[c.i];
            const double          share = engine.settings().overlap_recovery;
            const double          approach =
              (c.gap > 0 ? c.gap : share * c.gap) / (0.5 * 1e-3);
            EXPECT_NEAR(dv.dot(c.normal), -approach, 1e-9);
          }
    }
  EXPECT_TRUE(touched);
}

TEST(ContactDynamics, KineticEnergyNeverIncreasesWithoutRestitution)
{
  SolverSettings settings = tight_settings(2e-3);
  settings.periodic_width = 8.0;
  settings.tolerance      = 1e-10;
  ContactDynamics engine(settings);
  std::mt19937_64 rng(5);
  const auto      uniform = [&] { return (rng() >> 11) * 0x1.0p-53; };
  // A loose gas of 40 disks between two fixed rough walls.
  std::vector<Eigen::Vector2d> placed;
  std::vector<double>          radii;
  while (placed.size() < 40)
    {
      const Eigen::Vector2d x(8.0 * uniform(), 1.2 + 5.6 * uniform());
      const double          r  = 0.15 + 0.3 * uniform();
      bool                  ok = true;
      for (std::size_t k = 0; k < placed.size(); ++k)
        {
          Eigen::Vector2d d = x - placed[k];
          d.x() -= 8.0 * std::round(d.x() / 8.0);
          ok = ok && d.norm() > r + radii[k];
        }
      if (!ok)
        continue;
      const auto disk = engine.add_disk(x, r, 1.0);
      engine.set_velocity(disk, {4 * uniform() - 2, 4 * uniform() - 2}, 0.0);
      placed.push_back(x);
      radii.push_back(r);
    }
  add_fixed_row(engine, 8.0, 0.0);
  add_fixed_row(engine, 8.0, 8.0);

  const double initial_energy = engine.kinetic_energy();
  double       energy         = initial_energy;
  std::size_t  contacts_seen  = 0;
  for (int s = 0; s < 1500; ++s)
    {
      engine.step();
      const double next = engine.kinetic_energy();
      // Converged NLGS: dE = r.u+ - r.W.r/2 <= 0; allow roundoff only.
      EXPECT_LE(next, energy * (1 + 1e-12)) << "step " << s;
      energy = next;
      contacts_seen += engine.last_step().n_active;
      EXPECT_TRUE(engine.last_step().converged);
    }
  EXPECT_GT(contacts_seen, 100u);          // collisions did happen
  EXPECT_LT(energy, 0.9 * initial_energy); // and dissipated
}

TEST(ContactDynamics, ActiveEffectsListWhatIsOn)
{
  ContactDynamics engine(tight_settings());
  engine.add_disk({0, 0}, 0.5, 1.0);
  const auto plain = engine.active_effects();
  EXPECT_EQ(plain.size(), 2u); // contact law and bodies only
  engine.enable_adhesion(0.1, 1e-6, AdhesionRule::contact_history);
  engine.enable_gravity({0, -1});
  const auto effects = engine.active_effects();
  ASSERT_EQ(effects.size(), 4u);
  EXPECT_NE(effects[1].find("adhesion"), std::string::npos);
  EXPECT_NE(effects[2].find("gravity"), std::string::npos);
}

TEST(ContactDynamics, OverlapRecoveryPushesOutGentlyOrNotAtAll)
{
  const double overlap = 1e-3;
  for (const double share : {0.0, 0.01})
    {
      auto settings             = tight_settings();
      settings.overlap_recovery = share;
      ContactDynamics engine(settings);
      const auto      a       = engine.add_disk({0.0, 0.0}, 0.5, 1.0);
      const auto      b       = engine.add_disk({1.0 - overlap, 0.0}, 0.5, 1.0);
      double          fastest = 0;
      for (int s = 0; s < 300; ++s)
        {
          engine.step();
          fastest =
            std::max(fastest, engine.velocity(b).x() - engine.velocity(a).x());
        }
      if (share == 0)
        {
          // No push-out: the overlap stays, no energy is injected.
          EXPECT_EQ(engine.position(b).x(), 1.0 - overlap);
          EXPECT_EQ(fastest, 0.0);
        }
      else
        {
          // The overlap is removed, at a separation speed of at most
          // share * overlap / (h/2) = 0.02 (the energy the recovery
          // injects: why it is off by default).
          const double left =
            1.0 - (engine.position(b).x() - engine.position(a).x());
          EXPECT_LT(left, 0.0);
          EXPECT_GT(fastest, 0.0);
          EXPECT_LE(fastest, share * overlap / 0.5e-3 * (1 + 1e-9));
        }
    }
}

TEST(ContactDynamics, SummarySaysLoudlyWhenStepsDidNotConverge)
{
  // A budget of one sweep cannot settle a dense pile of 3 disks on a wall.
  auto settings           = tight_settings();
  settings.max_sweeps     = 1;
  settings.periodic_width = 4.0;
  ContactDynamics engine(settings);
  // Two disks resting on the wall disks below them, one on top of both.
  engine.add_disk({0.5, 0.5}, 0.5, 1.0);
  engine.add_disk({1.5, 0.5}, 0.5, 1.0);
  engine.add_disk({1.0, 0.5 + std::sqrt(0.75)}, 0.5, 1.0);
  add_fixed_row(engine, 4.0, -0.5);
  engine.enable_gravity({0.0, -1.0});
  engine.step();
  // The first step starts from zero impulses: one sweep changes them all.
  EXPECT_FALSE(engine.last_step().converged);
  EXPECT_EQ(engine.last_step().sweeps, 1u);
  EXPECT_EQ(engine.summary().sweeps_histogram[0], 1u); // one step, 1 sweep
  EXPECT_GT(engine.summary().steps_not_converged, 0u);
  EXPECT_NE(describe(engine.summary()).find("NOT converged"),
            std::string::npos);
}

TEST(ContactDynamics, SweepHistogramBinsByPowersOfTwo)
{
  SolverSummary summary;
  for (const unsigned int sweeps : {1u, 2u, 3u, 4u, 7u, 8u, 2000u, 100000u})
    summary.add_step(sweeps);
  EXPECT_EQ(summary.sweeps_histogram[0], 1u);  // 1
  EXPECT_EQ(summary.sweeps_histogram[1], 2u);  // 2, 3
  EXPECT_EQ(summary.sweeps_histogram[2], 2u);  // 4, 7
  EXPECT_EQ(summary.sweeps_histogram[3], 1u);  // 8
  EXPECT_EQ(summary.sweeps_histogram[10], 1u); // 1024 <= 2000 < 2048
  EXPECT_EQ(summary.sweeps_histogram[15], 1u); // overflow bin
  summary.steps = 8;
  EXPECT_EQ(describe_sweep_distribution(summary),
            "[1,2): 12.5% [2,4): 25% [4,8): 25% [8,16): 12.5% "
            "[1024,2048): 12.5% [32768,inf): 12.5%");
}

namespace
{
  /// A vertical column of @p n unit disks resting on a fixed one under unit
  /// gravity, at rest and exactly touching: after one step every disk is
  /// at rest and contact k (from the bottom) carries the weight of the
  /// n - k disks above it.
  struct Column
  {
    ContactDynamics engine;
    int             n;

    Column(const SolverSettings &settings, int n_disks)
      : engine(settings)
      , n(n_disks)
    {
      const auto floor = engine.add_disk({0.0, -0.5}, 0.5, 1.0);
      for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
        engine.impose_velocity(floor, dof, 0.0);
      for (int k = 0; k < n; ++k)
        engine.add_disk({0.0, 0.5 + k}, 0.5, 1.0);
      engine.enable_gravity({0.0, -1.0});
    }
  };
} // namespace

TEST(ContactDynamics, ConjugateGradientSettlesAColumnInFewerSweeps)
{
  // Gauss-Seidel carries the load down a chain of n contacts in O(n^2)
  // sweeps; the conjugate directions in O(n). Both must reach the static
  // forces: the last sweep's change is below 1e-11 of the mean, and the
  // error left is at most that over (1 - contraction), ~n^2 1e-11 = 1e-8.
  const int    n    = 30;
  const double mass = pi * 0.25;
  unsigned int sweeps[2];
  for (const auto acceleration :
       {Acceleration::none, Acceleration::conjugate_gradient})
    {
      SCOPED_TRACE(name_of(acceleration));
      auto settings         = tight_settings();
      settings.tolerance    = 1e-11;
      settings.max_sweeps   = 200000;
      settings.acceleration = acceleration;
      Column column(settings, n);
      column.engine.step();
      ASSERT_TRUE(column.engine.last_step().converged);
      sweeps[static_cast<int>(acceleration)] = column.engine.last_step().sweeps;
      const auto s                           = column.engine.snapshot();
      ASSERT_EQ(s.contacts.size(), static_cast<std::size_t>(n));
      for (const auto &c : s.contacts)
        {
          const auto   upper = std::max(c.i, c.j); // disk 0 is the floor
          const double above = n - static_cast<int>(upper) + 1;
          EXPECT_NEAR(c.f_n, above * mass, 1e-6 * n * mass) << upper;
          EXPECT_NEAR(c.f_t, 0.0, 1e-12);
        }
      for (std::size_t d = 1; d < s.n_disks(); ++d)
        EXPECT_LT(s.velocity[d].norm(), 1e-6) << d;
    }
  EXPECT_LT(3 * sweeps[1], sweeps[0])
    << "plain " << sweeps[0] << ", conjugate gradient " << sweeps[1];
}

TEST(ContactDynamics, AccelerationNamesRoundTrip)
{
  for (const auto a : {Acceleration::none, Acceleration::conjugate_gradient})
    EXPECT_EQ(value_named<Acceleration>(name_of(a)), a);
  EXPECT_THROW(value_named<Acceleration>("multigrid"), std::invalid_argument);
}

TEST(ContactDynamics,
     ConjugateGradientOutOfSweepsKeepsMomentumAndImpulsesTogether)
{
  // Three sweeps cannot settle 30 disks: the step ends unconverged, and the
  // velocities must still be those the stored impulses give, disk by disk:
  // v_y = -g h + h (f_below - f_above) / m (a correction applied to the
  // bodies after the last sweep would break it).
  const int    n    = 30;
  const double mass = pi * 0.25, h = 1e-3;
  auto         settings = tight_settings(h);
  settings.max_sweeps   = 3;
  settings.acceleration = Acceleration::conjugate_gradient;
  Column column(settings, n);
  column.engine.step();
  ASSERT_FALSE(column.engine.last_step().converged);
  const auto          s = column.engine.snapshot();
  std::vector<double> f_below(s.n_disks(), 0), f_above(s.n_disks(), 0);
  for (const auto &c : s.contacts)
    {
      const auto upper = std::max(c.i, c.j), lower = std::min(c.i, c.j);
      f_below[upper] += c.f_n;
      f_above[lower] += c.f_n;
    }
  double largest = 0;
  for (std::size_t d = 1; d < s.n_disks(); ++d)
    largest = std::max(largest, std::abs(f_below[d] - f_above[d]));
  EXPECT_GT(largest, 0.1 * mass) << "the impulses did move";
  for (std::size_t d = 1; d < s.n_disks(); ++d)
    EXPECT_NEAR(s.velocity[d].y(),
                -h + h * (f_below[d] - f_above[d]) / mass,
                1e-12)
      << d;
}
