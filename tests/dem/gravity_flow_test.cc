#include <dem/gravity_flow.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

using namespace cohflow::dem;

namespace
{
  /// A small layer that settles in a few t0: 200 disks of size ratio 2
  /// over a width of 12 d (about 10 d deep), h = 2e-3 t0.
  GravityFlowParameters
  small_layer(GravityFlowGeometry geometry, double angle)
  {
    GravityFlowParameters p;
    p.geometry          = geometry;
    p.n_particles       = 200;
    p.size_ratio        = 2;
    p.width             = 12;
    p.angle             = angle;
    p.time_step         = 2e-3;
    p.tolerance         = 1e-3;
    p.settling_max_time = 40;
    p.settling_speed    = 0.05;
    return p;
  }

  void
  run_for(GravityFlowCell &cell, double time)
  {
    const double end = cell.flow_time() + time;
    while (cell.flow_time() < end - 1e-12)
      cell.advance();
  }
} // namespace

// tan(10 deg) = 0.18 is below the yield friction of frictional disks (mu_1
// ~ 0.26 at mu_s = 0.4, docs/calibration_paper.md): a settled layer started
// from rest must stay at rest. Its mean velocity stays below 2e-3 sqrt(g d)
// (1e-3 of the flowing case below after 5 t0) at every check; the kinetic
// energy is not a test of rest here: a surface disk may roll (there is no
// rolling resistance) without the layer flowing.
TEST(GravityFlow, PlaneBelowYieldStaysAtRest)
{
  GravityFlowCell cell(small_layer(GravityFlowGeometry::inclined_plane, 10));
  cell.prepare();
  for (int k = 0; k < 6; ++k)
    {
      run_for(cell, 2);
      EXPECT_LT(std::abs(cell.mean_velocity()), 2e-3) << "t = " << 2 * k + 2;
    }
}

// A flowing start: the grains start sheared, u = rate z above the base
// (their mean velocity is rate times their mass-weighted mean z, exactly);
// below the yield angle the flowing layer decelerates and stops (h_stop:
// no slope below mu_1 keeps a layer flowing).
TEST(GravityFlow, AFlowingStartBelowYieldDeceleratesToRest)
{
  auto p               = small_layer(GravityFlowGeometry::inclined_plane, 10);
  p.initial_shear_rate = 0.2;
  GravityFlowCell cell(p);
  cell.prepare();
  const auto   s  = cell.snapshot();
  const double z0 = cell.base_surface();
  double       mz = 0, m = 0;
  for (std::size_t b = 0; b < p.n_particles; ++b)
    if (!s.is_wall[b])
      {
        const double mass = s.radius[b] * s.radius[b]; // rho pi = const
        mz += mass * std::max(s.position[b].y() - z0, 0.0);
        m += mass;
      }
  EXPECT_NEAR(cell.mean_velocity(), 0.2 * mz / m, 1e-12);
  EXPECT_GT(cell.mean_velocity(), 0.3); // a layer about 15 d deep
  const double u0 = cell.mean_velocity();
  run_for(cell, 2);
  EXPECT_LT(cell.mean_velocity(), 0.8 * u0);
  run_for(cell, 18);
  EXPECT_LT(std::abs(cell.mean_velocity()), 2e-3);
  GravityFlowParameters bad = p;
  bad.initial_shear_rate    = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// tan(30 deg) = 0.58 exceeds mu_2 ~ 0.56 of the table fit: the layer
// accelerates down the slope (+x) from rest.
TEST(GravityFlow, PlaneAboveYieldFlowsDownTheSlope)
{
  GravityFlowCell cell(small_layer(GravityFlowGeometry::inclined_plane, 30));
  cell.prepare();
  run_for(cell, 5);
  const double u5 = cell.mean_velocity();
  run_for(cell, 5);
  EXPECT_GT(u5, 0.1);
  EXPECT_GT(cell.mean_velocity(), u5);
}

// The base: grains settled below the roughness level are frozen into it,
// marked as wall in snapshots, never move, and do not count as the layer.
TEST(GravityFlow, FrozenGrainsFormTheRoughBase)
{
  GravityFlowCell cell(small_layer(GravityFlowGeometry::inclined_plane, 30));
  cell.prepare();
  const std::size_t n = cell.parameters().n_particles;
  EXPECT_GT(n - cell.n_free_grains(), 5u);
  EXPECT_LT(n - cell.n_free_grains(), n / 2);
  const Snapshot before = cell.snapshot();
  run_for(cell, 2);
  const Snapshot after       = cell.snapshot();
  double         frozen_area = 0, free_area = 0;
  for (std::size_t k = 0; k < n; ++k)
    {
      const double area =
        3.14159265358979323846 * after.radius[k] * after.radius[k];
      if (after.is_wall[k])
        {
          EXPECT_LT(before.position[k].y(), cell.base_surface());
          EXPECT_EQ(after.position[k], before.position[k]);
          frozen_area += area;
        }
      else
        free_area += area;
    }
  EXPECT_NEAR(cell.solid_depth(), free_area / cell.width(), 1e-9);
  EXPECT_GT(frozen_area, 0);
}

// The chute: gravity along x between the walls, the top wall pressed by
// sigma_c L and fixed in x; the layer flows along +x, the walls stay.
TEST(GravityFlow, ChuteFlowsAlongGravityBetweenTheWalls)
{
  auto p             = small_layer(GravityFlowGeometry::vertical_chute, 25);
  p.confining_stress = 5;
  GravityFlowCell cell(p);
  cell.prepare();
  const double gap = cell.top_surface() - cell.base_surface();
  EXPECT_GT(gap, 5);
  run_for(cell, 3);
  EXPECT_GT(cell.mean_velocity(), 0.05);
  EXPECT_EQ(cell.gravity(), Eigen::Vector2d(1, 0));
  // The gap changes only by dilatancy (a few % of it).
  EXPECT_NEAR(cell.top_surface() - cell.base_surface(), gap, 0.1 * gap);
}

// The chute's walls carry bumps of the grains' sizes (one per mean
// diameter), z = 0 at their mean top: the wall surface is above the flat
// row's by the bumps' mean radius (between d_min/2 and d_max/2); without
// roughness the walls are the flat rows.
TEST(GravityFlow, ChuteWallsCarryBumpsOfTheGrainsSizes)
{
  auto p              = small_layer(GravityFlowGeometry::vertical_chute, 25);
  p.confining_stress  = 5;
  p.settling_max_time = 5; // the geometry only
  GravityFlowCell rough(p);
  rough.prepare();
  p.base_roughness = 0;
  GravityFlowCell flat(p);
  flat.prepare();
  const Snapshot s = rough.snapshot(), f = flat.snapshot();
  std::size_t    rough_walls = 0, flat_walls = 0;
  for (std::size_t k = 0; k < s.n_disks(); ++k)
    rough_walls += s.is_wall[k];
  for (std::size_t k = 0; k < f.n_disks(); ++k)
    flat_walls += f.is_wall[k];
  EXPECT_EQ(rough_walls, flat_walls + 2 * 12); // 12 bumps per wall
  EXPECT_DOUBLE_EQ(flat.base_surface(), 0.5);
  // d in [2/3, 4/3] for size ratio 2 at unit mean: radii in [1/3, 2/3].
  EXPECT_GT(rough.base_surface() - 0.5, 1.0 / 3);
  EXPECT_LT(rough.base_surface() - 0.5, 2.0 / 3);
}

TEST(GravityFlow, BondNumberSetsTheMeanPairsAdhesionForce)
{
  auto p        = small_layer(GravityFlowGeometry::inclined_plane, 25);
  p.bond_number = 12;
  GravityFlowCell cell(p);
  EXPECT_DOUBLE_EQ(cell.mean_adhesion_force(), 12);
  EXPECT_DOUBLE_EQ(2 * 3.14159265358979323846 * cell.chi() * 0.5, 12);
}

TEST(GravityFlow, CheckpointResumesBitForBit)
{
  auto p        = small_layer(GravityFlowGeometry::inclined_plane, 30);
  p.bond_number = 5;
  GravityFlowCell first(p);
  first.prepare();
  run_for(first, 0.5);
  std::stringstream state;
  first.save_state(state);
  run_for(first, 0.5);

  GravityFlowCell second(p);
  second.load_state(state);
  run_for(second, 0.5);
  const Snapshot a = first.snapshot(), b = second.snapshot();
  ASSERT_EQ(a.n_disks(), b.n_disks());
  for (std::size_t k = 0; k < a.n_disks(); ++k)
    {
      EXPECT_EQ(a.position[k], b.position[k]) << "disk " << k;
      EXPECT_EQ(a.velocity[k], b.velocity[k]) << "disk " << k;
      EXPECT_EQ(a.is_wall[k], b.is_wall[k]) << "disk " << k;
    }
  EXPECT_EQ(first.flow_time(), second.flow_time());
}

TEST(GravityFlow, CheckpointOfOtherPhysicsIsRefused)
{
  auto            p = small_layer(GravityFlowGeometry::inclined_plane, 30);
  GravityFlowCell cell(p);
  cell.prepare();
  std::stringstream state;
  cell.save_state(state);
  p.angle = 20;
  GravityFlowCell other(p);
  try
    {
      other.load_state(state);
      FAIL() << "a checkpoint of another angle was accepted";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("angle"), std::string::npos)
        << e.what();
    }
}

TEST(GravityFlow, ValidationNamesTheField)
{
  auto p = small_layer(GravityFlowGeometry::inclined_plane, 95);
  try
    {
      GravityFlowCell cell(p);
      FAIL() << "an angle of 95 degrees was accepted";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("GravityFlowParameters.angle"),
                std::string::npos)
        << e.what();
    }
  p       = small_layer(GravityFlowGeometry::inclined_plane, 25);
  p.width = 1;
  EXPECT_THROW(GravityFlowCell{p}, std::invalid_argument);
}
