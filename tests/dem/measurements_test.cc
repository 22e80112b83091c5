// Measurements against closed forms on hand-built snapshots.

#include <dem/measurements.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace cohflow::dem;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  void
  add_disk(Snapshot       &s,
           double          x,
           double          y,
           double          r,
           bool            wall = false,
           Eigen::Vector2d v    = {0, 0})
  {
    s.position.emplace_back(x, y);
    s.velocity.push_back(v);
    s.radius.push_back(r);
    s.omega.push_back(0);
    s.is_wall.push_back(wall);
  }

  void
  add_contact(Snapshot &s, std::size_t i, std::size_t j, double fn, double ft)
  {
    ContactRecord c;
    c.i      = i;
    c.j      = j;
    c.branch = s.position[j] - s.position[i];
    c.normal = c.branch.normalized();
    c.f_n    = fn;
    c.f_t    = ft;
    c.gap    = c.branch.norm() - s.radius[i] - s.radius[j];
    s.contacts.push_back(c);
  }

  // A cell of width 10 with one wall disk of radius 0.5 at y = 0 and one at
  // y = 10: the gap between the walls is [0.5, 9.5].
  Snapshot
  walled_cell()
  {
    Snapshot s;
    s.cell_width = 10;
    add_disk(s, 5, 0, 0.5, true);
    add_disk(s, 5, 10, 0.5, true);
    return s;
  }
} // namespace

TEST(Measurements, ControlVolumeExcludesTheWallLayers)
{
  const Snapshot s   = walled_cell();
  const Band     gap = gap_between_walls(s);
  EXPECT_DOUBLE_EQ(gap.y_min, 0.5);
  EXPECT_DOUBLE_EQ(gap.y_max, 9.5);
  const Band cv = control_volume(s, 1.0);
  EXPECT_DOUBLE_EQ(cv.y_min, 1.5);
  EXPECT_DOUBLE_EQ(cv.y_max, 8.5);
  EXPECT_THROW(control_volume(s, 4.5), std::invalid_argument);
  Snapshot no_walls;
  add_disk(no_walls, 0, 0, 1);
  EXPECT_THROW(gap_between_walls(no_walls), std::invalid_argument);
}

TEST(Measurements, TwoDisksWithKnownForceGiveKnownStress)
{
  // Horizontal contact, branch (2, 0), compressive f_n = 3, f_t = 0.5:
  // sigma = l (x) f / A with A = 10 * 7.
  Snapshot s = walled_cell();
  add_disk(s, 2, 4, 1);
  add_disk(s, 4, 4, 1);
  add_contact(s, 2, 3, 3.0, 0.5);
  const Band            cv    = control_volume(s, 1.0);
  const Eigen::Matrix2d sigma = stress_tensor(s, cv);
  EXPECT_NEAR(sigma(0, 0), 2 * 3.0 / 70, 1e-15);
  EXPECT_NEAR(sigma(0, 1), 2 * 0.5 / 70, 1e-15); // f_t along t = (0, 1)
  EXPECT_NEAR(sigma(1, 0), 0, 1e-15);
  EXPECT_NEAR(sigma(1, 1), 0, 1e-15);

  // Symmetric part [[6, 0.5], [0.5, 0]]/70: p = 3/70, q = hypot(3, 0.5)/70.
  const StressInvariants inv = invariants(sigma);
  EXPECT_NEAR(inv.p, 3.0 / 70, 1e-15);
  EXPECT_NEAR(inv.q, std::hypot(3.0, 0.5) / 70, 1e-15);
  EXPECT_NEAR(inv.major_direction, 0.5 * std::atan2(1.0, 6.0), 1e-14);
}

TEST(Measurements, StraddlingContactCountsWithItsBranchFractionInside)
{
  // Vertical contact from y = 0.5 to 2.5 across the band edge at 1.5: half
  // of the branch is inside, sigma_yy = 0.5 * 2 * f_n / A.
  Snapshot s = walled_cell();
  add_disk(s, 2, 0.5, 1);
  add_disk(s, 2, 2.5, 1);
  add_contact(s, 2, 3, 4.0, 0.0);
  const Band cv = control_volume(s, 1.0);
  EXPECT_DOUBLE_EQ(fraction_inside(0.5, 2.5, cv), 0.5);
  EXPECT_NEAR(stress_tensor(s, cv)(1, 1), 0.5 * 2 * 4.0 / 70, 1e-15);
  EXPECT_DOUBLE_EQ(fraction_inside(1.0, 1.0, cv), 0.0);
  EXPECT_DOUBLE_EQ(fraction_inside(3.0, 3.0, cv), 1.0);
}

TEST(Measurements, AdhesiveTensionGivesNegativePressure)
{
  Snapshot s = walled_cell();
  add_disk(s, 2, 4, 1);
  add_disk(s, 4, 4, 1);
  add_contact(s, 2, 3, -1.5, 0.0);
  EXPECT_NEAR(invariants(stress_tensor(s, control_volume(s, 1.0))).p,
              -1.5 / 70,
              1e-15);
}

TEST(Measurements, InvariantsOfAKnownTensor)
{
  Eigen::Matrix2d sigma;
  sigma << 2, 1, 1, 0; // eigenvalues 1 +- sqrt(2)
  const StressInvariants inv = invariants(sigma);
  EXPECT_NEAR(inv.p, 1.0, 1e-15);
  EXPECT_NEAR(inv.q, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(inv.ratio(), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(inv.major_direction, pi / 8, 1e-15);
}

TEST(Measurements, DiskSlabAreaIsExact)
{
  const double r = 2.0;
  EXPECT_NEAR(area_in_band(0, r, {-5, 5}), pi * r * r, 1e-13);
  EXPECT_NEAR(area_in_band(0, r, {0, 5}), 0.5 * pi * r * r, 1e-13);
  EXPECT_DOUBLE_EQ(area_in_band(0, r, {3, 5}), 0.0);
  // Segment of height r/2 from the top: r^2 acos(1/2) - (r/2) r sin(60 deg).
  EXPECT_NEAR(area_in_band(0, r, {1, 9}),
              r * r * pi / 3 - 0.5 * r * r * std::sqrt(3.0) / 2,
              1e-13);
}

TEST(Measurements, PackingFractionOfLatticesInArbitraryBands)
{
  // Square lattice, spacing 2r: nu = pi/4 in any band whose height is a
  // multiple of the spacing, whatever its offset (tests the segment areas).
  const double r = 0.5;
  Snapshot     square;
  square.cell_width = 8 * 2 * r;
  for (int row = 0; row < 12; ++row)
    for (int col = 0; col < 8; ++col)
      add_disk(square, (col + 0.5) * 2 * r, row * 2 * r, r);
  EXPECT_NEAR(packing_fraction(square, {2.37, 2.37 + 4 * 2 * r}),
              pi / 4,
              1e-13);

  // Triangular lattice, rows sqrt(3) r apart, shifted by r: nu =
  // pi / (2 sqrt 3).
  Snapshot     hex;
  const double h = std::sqrt(3.0) * r;
  hex.cell_width = 8 * 2 * r;
  for (int row = 0; row < 14; ++row)
    for (int col = 0; col < 8; ++col)
      add_disk(hex, (col + 0.5 * (row % 2)) * 2 * r, row * h, r);
  EXPECT_NEAR(packing_fraction(hex, {3.1, 3.1 + 5 * h}),
              pi / (2 * std::sqrt(3.0)),
              1e-13);
}

TEST(Measurements, CoordinationAndFloatingCountForceBearingContactsOnly)
{
  // Triangle 2-3-4 (each disk 2 contacts), disk 5 touches 4 only, disk 6
  // touches 5 with a negligible force: Z over the 5 free disks =
  // (2+2+3+1+0)/5 and disks 5 and 6 float.
  Snapshot s = walled_cell();
  add_disk(s, 2, 4, 0.5);
  add_disk(s, 3, 4, 0.5);
  add_disk(s, 2.5, 4 + std::sqrt(0.75), 0.5);
  add_disk(s, 3.5, 4 + std::sqrt(0.75), 0.5);
  add_disk(s, 4.5, 4 + std::sqrt(0.75), 0.5);
  add_contact(s, 2, 3, 1.0, 0);
  add_contact(s, 3, 4, 2.0, 0);
  add_contact(s, 4, 2, 1.0, 0.5);
  add_contact(s, 4, 5, -0.5, 0); // adhesive: bears force
  add_contact(s, 5, 6, 1e-9, 0);
  const auto bearing = force_bearing(s, 1e-3);
  EXPECT_EQ(bearing, (std::vector<bool>{true, true, true, true, false}));
  const Connectivity c = connectivity(s, control_volume(s, 1.0), bearing);
  EXPECT_EQ(c.n_disks, 5u);
  EXPECT_DOUBLE_EQ(c.coordination, 8.0 / 5);
  EXPECT_DOUBLE_EQ(c.floating_fraction, 2.0 / 5);
}

TEST(Measurements, IsotropicFabricHasNoAnisotropy)
{
  std::vector<Eigen::Vector2d> normals;
  for (int k = 0; k < 12; ++k)
    normals.emplace_back(std::cos(k * pi / 12), std::sin(k * pi / 12));
  const Fabric f = fabric(normals);
  EXPECT_NEAR(f.anisotropy, 0, 1e-15);
  EXPECT_NEAR(f.tensor.trace(), 1, 1e-15);
}

TEST(Measurements, TwoDirectionFabricHasClosedFormAnisotropy)
{
  // 3/4 of the normals along theta = 0.3 (either sign), 1/4 perpendicular:
  // F1 = 3/4, F2 = 1/4, a_c = 2 (F1 - F2) = 1, theta_c = 0.3.
  const Eigen::Vector2d        a(std::cos(0.3), std::sin(0.3));
  const Eigen::Vector2d        b(-a.y(), a.x());
  std::vector<Eigen::Vector2d> normals{a, -a, a, b};
  const Fabric                 f = fabric(normals);
  EXPECT_NEAR(f.anisotropy, 1.0, 1e-15);
  EXPECT_NEAR(f.direction, 0.3, 1e-14);
}

TEST(Measurements, FabricRecoversTheFourierDistribution)
{
  // Normals at the quantiles of P(theta) = [1 + a cos 2(theta - tc)] / pi:
  // the fabric of that distribution has a_c = a, theta_c = tc. Midpoint
  // quantiles of a smooth periodic density converge spectrally, so 2000
  // normals match to 1e-9.
  const double                 a = 0.4, tc = 2.2;
  const int                    n = 2000;
  std::vector<Eigen::Vector2d> normals;
  for (int k = 0; k < n; ++k)
    {
      // CDF in phi = theta - tc from -pi/2: (phi + pi/2 + a/2 sin 2 phi)/pi.
      const double u   = (k + 0.5) / n;
      double       phi = pi * u - 0.5 * pi;
      for (int it = 0; it < 50; ++it)
        phi -= (phi + 0.5 * pi + 0.5 * a * std::sin(2 * phi) - pi * u) /
               (1 + a * std::cos(2 * phi));
      normals.emplace_back(std::cos(phi + tc), std::sin(phi + tc));
    }
  const Fabric f = fabric(normals);
  EXPECT_NEAR(f.anisotropy, a, 1e-9);
  EXPECT_NEAR(f.direction, tc, 1e-9);
}

namespace
{
  // A column of disks between the walls, each moving with v_x = v(y).
  template <typename Velocity>
  Snapshot
  sheared_column(Velocity v)
  {
    Snapshot s = walled_cell();
    for (int k = 0; k < 90; ++k)
      {
        const double y = 0.55 + 0.1 * k;
        add_disk(s, 5, y, 0.05, false, {v(y), 0});
      }
    return s;
  }
} // namespace

TEST(Measurements, LinearProfileGivesItsSlopeAndNoBand)
{
  const Snapshot  s    = sheared_column([](double y) { return 0.3 * y - 1; });
  const Band      gap  = gap_between_walls(s);
  const Band      cv   = control_volume(s, 1.0);
  const auto      prof = velocity_profile(s, gap, 18);
  const LinearFit fit  = fit_profile(prof, cv);
  EXPECT_NEAR(fit.slope, 0.3, 1e-12);
  EXPECT_NEAR(fit.intercept, -1, 1e-12);
  EXPECT_NEAR(fit.r_squared, 1, 1e-12);
  const BandCheck check = detect_shear_band(prof, cv);
  EXPECT_FALSE(check.shear_band);
  EXPECT_NEAR(check.slope_ratio, 1, 1e-9);
  EXPECT_NEAR(inertial_number(fit.slope, 2.0, 4.0, 1.0), 0.3 * 2 * 2, 1e-12);
}

TEST(Measurements, TwoSlopeProfileIsFlaggedAsAShearBand)
{
  // Slope 1 up to y = 5, then 0.05: a band in the lower half. The line
  // through it still explains > 80% of the variance; the local slopes
  // (about 1, 0.5, 0.05 in thirds) are what show it.
  const Snapshot s =
    sheared_column([](double y) { return y < 5 ? y : 5 + 0.05 * (y - 5); });
  const Band      cv    = control_volume(s, 1.0);
  const auto      prof  = velocity_profile(s, gap_between_walls(s), 18);
  const BandCheck check = detect_shear_band(prof, cv);
  EXPECT_TRUE(check.shear_band);
  EXPECT_GT(check.r_squared, 0.8);
  EXPECT_GT(check.slope_ratio, 10);
}

TEST(Measurements, PlugFlowWithStagnantLayerIsFlagged)
{
  // Part of the band does not move at all: a zero local slope.
  const Snapshot  s    = sheared_column([](double y) { return y < 6 ? 0 : y; });
  const Band      cv   = control_volume(s, 1.0);
  const auto      prof = velocity_profile(s, gap_between_walls(s), 18);
  const BandCheck check = detect_shear_band(prof, cv);
  EXPECT_TRUE(check.shear_band);
  EXPECT_TRUE(std::isinf(check.slope_ratio));
}

TEST(Measurements, MeasureCombinesEverythingOnOneSnapshot)
{
  // Square lattice between two walls, uniformly compressed horizontally
  // (each horizontal contact carries f) and sheared linearly.
  Snapshot     s;
  const double r = 0.5;
  s.cell_width   = 10;
  for (int col = 0; col < 10; ++col)
    {
      add_disk(s, col + 0.5, 0, r, true);
      add_disk(s, col + 0.5, 11, r, true);
    }
  const std::size_t first = s.n_disks();
  for (int row = 1; row <= 10; ++row)
    for (int col = 0; col < 10; ++col)
      add_disk(s, col + 0.5, row, r, false, {0.2 * row, 0});
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 10; ++col)
      {
        const std::size_t i = first + 10 * row + col;
        const std::size_t j = first + 10 * row + (col + 1) % 10;
        add_contact(s, i, j, 2.0, 0);
        s.contacts.back().branch = {1, 0}; // minimum image across x
        s.contacts.back().normal = {1, 0};
        s.contacts.back().gap    = 0;
      }
  MeasurementSettings settings;
  settings.wall_exclusion = 2.0;
  settings.n_profile_bins = 10;
  settings.chi            = 0.1;
  const CellMeasurement m = measure(s, settings);

  // Gap [0.5, 10.5], band [2.5, 8.5]: rows 3..8, 6 rows x 10 contacts.
  EXPECT_NEAR(m.stress(0, 0), 6 * 10 * 1 * 2.0 / (10 * 6), 1e-13);
  EXPECT_NEAR(m.invariants.ratio(), 1, 1e-13);
  EXPECT_NEAR(m.packing_fraction, pi / 4, 1e-13);
  EXPECT_DOUBLE_EQ(m.connectivity.coordination, 2);
  EXPECT_DOUBLE_EQ(m.connectivity.floating_fraction, 0);
  EXPECT_NEAR(m.fabric.anisotropy, 2, 1e-15);
  EXPECT_NEAR(m.profile_fit.slope, 0.2, 1e-12);
  EXPECT_NEAR(m.inertial_number, 0.2, 1e-12);
  EXPECT_NEAR(m.adhesion_index, pi * 0.1 / m.invariants.p, 1e-15);
}

TEST(Measurements, StressAverageIsTheMeanOverSnapshots)
{
  // Steps with f_n = 1 and f_n = 3 on the same contact: the interval mean
  // is that of f_n = 2; measure() takes p and eta from it.
  Snapshot a = walled_cell();
  add_disk(a, 2, 4, 1);
  add_disk(a, 4, 4, 1);
  add_contact(a, 2, 3, 1.0, 0.0);
  Snapshot b        = a;
  b.contacts[0].f_n = 3.0;
  StressAverage average(1.0);
  EXPECT_THROW(average.mean(), std::logic_error);
  average.add(a);
  average.add(b);
  EXPECT_EQ(average.n(), 2u);
  EXPECT_NEAR(average.mean()(0, 0), 2 * 2.0 / 70, 1e-15);

  MeasurementSettings settings;
  settings.wall_exclusion = 1.0;
  settings.chi            = 0.2;
  const CellMeasurement m = measure(b, settings, average.mean());
  EXPECT_NEAR(m.invariants.p, 2.0 / 70, 1e-15);
  EXPECT_NEAR(m.instant_stress(0, 0), 2 * 3.0 / 70, 1e-15);
  EXPECT_NEAR(m.adhesion_index, pi * 0.2 * 70 / 2.0, 1e-12);
  average.reset();
  EXPECT_EQ(average.n(), 0u);
}

TEST(Measurements, AnIntervalNetworkCountsACollisionWhateverTheStep)
{
  // Disks 2-3 in an enduring contact (force 1 every step); disks 3-4
  // collide once with impulse J = 0.2 (force J / h in one step). Over an
  // interval T = 1 split into 10 steps (h = 0.1) or 100 (h = 0.01) the
  // collision's mean force is J / T = 0.2 both times, above the threshold:
  // Z = 4 contacts / 3 disks for either h, while a snapshot sees the
  // collision in one step of n.
  for (const unsigned int n : {10u, 100u})
    {
      const double    h = 1.0 / n;
      IntervalNetwork network;
      for (unsigned int step = 0; step < n; ++step)
        {
          Snapshot s = walled_cell();
          add_disk(s, 2, 4, 0.5);
          add_disk(s, 3, 4, 0.5);
          add_disk(s, 4, 4, 0.5);
          add_contact(s, 2, 3, 1.0, 0);
          if (step == n / 2)
            add_contact(s, 3, 4, 0.2 / h, 0);
          else
            add_contact(s, 3, 4, 0, 0); // listed, not bearing
          network.add(s);
          if (step + 1 == n)
            {
              const Band         cv = control_volume(s, 1.0);
              const Connectivity c  = network.connectivity(s, cv, 1e-3);
              EXPECT_EQ(network.n_steps(), n);
              EXPECT_EQ(c.n_disks, 3u);
              EXPECT_DOUBLE_EQ(c.coordination, 4.0 / 3) << "h = " << h;
              EXPECT_DOUBLE_EQ(c.floating_fraction, 2.0 / 3);
              // The last snapshot alone misses the collision.
              EXPECT_DOUBLE_EQ(
                connectivity(s, cv, force_bearing(s, 1e-3)).coordination,
                2.0 / 3);
            }
        }
      network.reset();
      EXPECT_EQ(network.n_steps(), 0u);
    }
}

TEST(Measurements, AnIntervalNetworkIgnoresPairsBelowTheThreshold)
{
  // A pair with a mean force below 1e-3 of the mean over the pairs does
  // not bear, as in a snapshot.
  IntervalNetwork network;
  Snapshot        s = walled_cell();
  add_disk(s, 2, 4, 0.5);
  add_disk(s, 3, 4, 0.5);
  add_disk(s, 4, 4, 0.5);
  add_contact(s, 2, 3, 1.0, 0);
  add_contact(s, 3, 4, 1e-6, 0);
  network.add(s);
  network.add(s);
  const Connectivity c = network.connectivity(s, control_volume(s, 1.0), 1e-3);
  EXPECT_DOUBLE_EQ(c.coordination, 2.0 / 3);
}
