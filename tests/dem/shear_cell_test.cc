#include <dem/shear_cell.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

using namespace cohflow::dem;

namespace
{
  /// A cell small and coarse enough for a unit test: 250 disks, I = 0.2,
  /// h = 2e-3 t0 (strain 4e-4 per step), tolerance 1e-3.
  ShearCellParameters
  small_cell(double eta)
  {
    ShearCellParameters p;
    p.n_particles           = 250;
    p.inertial_number       = 0.2;
    p.adhesion_index        = eta;
    p.time_step             = 2e-3;
    p.tolerance             = 1e-3;
    p.compaction_time_step  = 5e-3;
    p.compaction_max_sweeps = 200;
    p.compaction_max_time   = 60;
    p.record_interval       = 0.25;
    return p;
  }

  /// Tiny and quickly compacted: for tests of bits, not of physics.
  ShearCellParameters
  tiny_cell()
  {
    auto p                = small_cell(0.0);
    p.n_particles         = 80;
    p.compaction_max_time = 8;
    return p;
  }

  bool
  all_finite(const Snapshot &s)
  {
    for (std::size_t d = 0; d < s.n_disks(); ++d)
      if (!s.position[d].allFinite() || !s.velocity[d].allFinite() ||
          !std::isfinite(s.omega[d]))
        return false;
    for (const auto &c : s.contacts)
      if (!std::isfinite(c.f_n) || !std::isfinite(c.f_t))
        return false;
    return true;
  }

  void
  expect_identical(const Snapshot &a, const Snapshot &b)
  {
    ASSERT_EQ(a.n_disks(), b.n_disks());
    ASSERT_EQ(a.contacts.size(), b.contacts.size());
    EXPECT_EQ(a.time, b.time);
    for (std::size_t d = 0; d < a.n_disks(); ++d)
      {
        EXPECT_EQ(a.position[d], b.position[d]) << "disk " << d;
        EXPECT_EQ(a.velocity[d], b.velocity[d]) << "disk " << d;
        EXPECT_EQ(a.omega[d], b.omega[d]) << "disk " << d;
      }
    for (std::size_t k = 0; k < a.contacts.size(); ++k)
      {
        EXPECT_EQ(a.contacts[k].f_n, b.contacts[k].f_n) << "contact " << k;
        EXPECT_EQ(a.contacts[k].f_t, b.contacts[k].f_t) << "contact " << k;
      }
  }

  // The checkpoint fixtures were written by builds for the default x86-64
  // target: an uninterrupted run reproduces their steps bit for bit only
  // with the same arithmetic (an engine built with COHFLOW_DEM_ARCH fuses
  // multiply-adds).
#ifdef COHFLOW_DEM_ARCH
#  define skip_unless_default_arithmetic()                       \
    GTEST_SKIP() << "engine built with -march=" COHFLOW_DEM_ARCH \
                    ": the fixture's steps are not reproducible bit for bit"
#else
#  define skip_unless_default_arithmetic() static_cast<void>(0)
#endif

  void
  advance(ShearCell &cell, int steps)
  {
    for (int s = 0; s < steps; ++s)
      cell.advance();
  }
} // namespace

TEST(ShearCellParameters, ValidateNamesTheField)
{
  ShearCellParameters p;
  EXPECT_NO_THROW(p.validate());
  p.size_ratio = 0.5;
  try
    {
      p.validate();
      FAIL() << "size_ratio < 1 accepted";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("size_ratio"), std::string::npos);
    }
  p          = ShearCellParameters();
  p.friction = -0.1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p                 = ShearCellParameters();
  p.inertial_number = 0;
  EXPECT_THROW(ShearCell{p}, std::invalid_argument);
  // A break distance beyond the contact alert would be capped silently.
  p                        = ShearCellParameters();
  p.adhesion_gap_tolerance = p.contact_alert;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(ShearCell, ShortShearRunsWithAndWithoutAdhesion)
{
  double packing[2] = {0, 0};
  for (const int with_adhesion : {0, 1})
    {
      ShearCell cell(small_cell(with_adhesion ? 10.0 : 0.0));
      cell.prepare();
      // Compaction under sigma_n reaches a dense packing (2D polydisperse,
      // mu = 0.4: about 0.8 measured between the wall surfaces).
      EXPECT_GT(cell.bulk_packing_fraction(), 0.75);
      EXPECT_NEAR(cell.nominal_inertial_number(), 0.2, 1e-12);

      double dilation_sum = 0;
      int    records      = 0;
      cell.run_until(2.0, [&](const ShearCell &c) {
        EXPECT_TRUE(all_finite(c.snapshot()));
        // Penetration stays below 2% of the smallest diameter at tolerance
        // 1e-3 (measured ~0.5%).
        EXPECT_LT(c.max_overlap(), 0.02 * c.d_min());
        if (c.strain() > 1.0)
          {
            dilation_sum += c.bulk_packing_fraction();
            ++records;
          }
      });
      EXPECT_EQ(cell.n_records(), 8u);
      EXPECT_GE(cell.strain(), 2.0);
      EXPECT_EQ(cell.summary().steps_not_converged, 0u);
      // The wall speed is imposed; dilatancy lowers the nominal I a bit.
      EXPECT_GT(cell.nominal_inertial_number(), 0.1);
      EXPECT_LT(cell.nominal_inertial_number(), 0.2);
      packing[with_adhesion] = dilation_sum / records;
    }
  // Adhesion loosens the flowing packing (the paper's Fig. 5: nu falls
  // with eta at given I); at eta = 10 the drop is ~0.08 here, far above
  // the record-to-record noise (~0.01).
  EXPECT_LT(packing[1], packing[0] - 0.03);
}

TEST(ShearCell, ResumedRunIsBitIdentical)
{
  // Dry, cohesive under contact history and held bonds (the pairs' bonds
  // are state), and cohesive with the conjugate-gradient NLGS (its
  // directions are not).
  auto cohesive            = tiny_cell();
  cohesive.adhesion_index  = 10;
  cohesive.adhesion_rule   = AdhesionRule::contact_history;
  auto held                = cohesive;
  held.adhesion_rule       = AdhesionRule::held_bond;
  auto accelerated         = cohesive;
  accelerated.acceleration = Acceleration::conjugate_gradient;
  for (const auto &parameters : {tiny_cell(), cohesive, held, accelerated})
    {
      SCOPED_TRACE(parameters.adhesion_index);
      SCOPED_TRACE(name_of(parameters.adhesion_rule));
      SCOPED_TRACE(name_of(parameters.acceleration));
      ShearCell reference(parameters);
      reference.prepare();
      advance(reference, 100);
      std::stringstream checkpoint;
      reference.save_state(checkpoint);
      advance(reference, 150);

      ShearCell resumed(parameters);
      resumed.load_state(checkpoint);
      advance(resumed, 150);
      expect_identical(reference.snapshot(), resumed.snapshot());
      EXPECT_EQ(reference.strain(), resumed.strain());
      EXPECT_EQ(reference.summary().total_sweeps,
                resumed.summary().total_sweeps);
    }
}

TEST(ShearCell, CheckpointOfOtherPhysicsIsRefused)
{
  ShearCell cell(tiny_cell());
  cell.prepare();
  std::stringstream checkpoint;
  cell.save_state(checkpoint);
  auto other            = tiny_cell();
  other.inertial_number = 0.1;
  ShearCell wrong(other);
  EXPECT_THROW(wrong.load_state(checkpoint), std::runtime_error);
  std::stringstream garbage("not a checkpoint");
  EXPECT_THROW(ShearCell(tiny_cell()).load_state(garbage), std::runtime_error);

  // The adhesion rule is physics too where adhesion acts: refused, naming
  // it; a cohesionless checkpoint resumes under either rule.
  auto cohesive           = tiny_cell();
  cohesive.adhesion_index = 10;
  ShearCell         wet(cohesive);
  std::stringstream wet_checkpoint;
  wet.prepare();
  wet.save_state(wet_checkpoint);
  auto other_rule              = cohesive;
  other_rule.adhesion_rule     = AdhesionRule::gap_tolerance;
  auto dry_other_rule          = tiny_cell();
  dry_other_rule.adhesion_rule = AdhesionRule::gap_tolerance;
  checkpoint.clear();
  checkpoint.seekg(0);
  EXPECT_NO_THROW(ShearCell(dry_other_rule).load_state(checkpoint));
  try
    {
      ShearCell(other_rule).load_state(wet_checkpoint);
      FAIL() << "no exception";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("adhesion_rule"), std::string::npos)
        << e.what();
    }
}

TEST(ShearCell, VersionTwoCheckpointResumesBitIdentically)
{
  skip_unless_default_arithmetic();
  // tests/dem/data/shear_cell_v2.checkpoint: tiny_cell() after prepare()
  // and 100 steps, written by 64812a7 (raw-struct v2 format, before the size
  // law existed). Reading it must recover the physics check and continue
  // exactly as an uninterrupted run of today's code.
  std::ifstream old(COHFLOW_SOURCE_DIR
                    "/tests/dem/data/shear_cell_v2.checkpoint",
                    std::ios::binary);
  ASSERT_TRUE(old) << "fixture missing";
  ShearCell resumed(tiny_cell());
  resumed.load_state(old);
  advance(resumed, 150);

  ShearCell reference(tiny_cell());
  reference.prepare();
  advance(reference, 250);
  expect_identical(reference.snapshot(), resumed.snapshot());

  // The v2 physics check still refuses other physics, naming the field.
  old.clear();
  old.seekg(0);
  auto other     = tiny_cell();
  other.size_law = SizeDistribution::Law::uniform_area_fraction;
  try
    {
      ShearCell(other).load_state(old);
      FAIL() << "no exception";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("size_distribution"),
                std::string::npos)
        << e.what();
    }
}

TEST(ShearCell, VersionFourEngineCheckpointResumesBitIdentically)
{
  skip_unless_default_arithmetic();
  // tests/dem/data/shear_cell_v3_engine_v4.checkpoint: tiny_cell() at
  // eta = 10 under contact history after prepare() and 100 steps, written
  // by 9d78c4b (engine v4: settings without the NLGS acceleration).
  auto cohesive           = tiny_cell();
  cohesive.adhesion_index = 10;
  cohesive.adhesion_rule  = AdhesionRule::contact_history;
  std::ifstream old(COHFLOW_SOURCE_DIR
                    "/tests/dem/data/shear_cell_v3_engine_v4.checkpoint",
                    std::ios::binary);
  ASSERT_TRUE(old) << "fixture missing";
  ShearCell resumed(cohesive);
  resumed.load_state(old);
  EXPECT_EQ(resumed.engine().settings().acceleration, Acceleration::none);
  advance(resumed, 150);

  ShearCell reference(cohesive);
  reference.prepare();
  advance(reference, 250);
  expect_identical(reference.snapshot(), resumed.snapshot());
}

TEST(ShearCell, AreaFractionLawGivesMostlySmallDisks)
{
  // P(d < <d>) is 0.68 for the area-fraction law and 0.44 for the
  // area-uniform one at d_max = 10 d_min; with 250 disks the binomial std
  // is 0.03, so 0.56 separates them by 4 std either way.
  for (const auto law : {SizeDistribution::Law::uniform_area,
                         SizeDistribution::Law::uniform_area_fraction})
    {
      auto p                = small_cell(0.0);
      p.size_law            = law;
      p.compaction_max_time = 1;
      ShearCell cell(p);
      cell.prepare();
      const Snapshot s     = cell.snapshot();
      std::size_t    small = 0, free = 0;
      for (std::size_t d = 0; d < s.n_disks(); ++d)
        if (!s.is_wall[d])
          {
            ++free;
            small += 2 * s.radius[d] < 1.0; // the unit is the mean diameter
          }
      ASSERT_EQ(free, p.n_particles);
      const double fraction = double(small) / free;
      if (law == SizeDistribution::Law::uniform_area)
        EXPECT_LT(fraction, 0.56);
      else
        EXPECT_GT(fraction, 0.56);
    }
}

TEST(ShearCell, AdhesionOffEqualsZeroAdhesionThroughTheCohesivePath)
{
  ShearCell plain(tiny_cell());
  auto      p                      = tiny_cell();
  p.cohesive_path_without_adhesion = true;
  ShearCell cohesive(p);
  plain.prepare();
  cohesive.prepare();
  const auto count_adhesion_lines = [](const ShearCell &c) {
    int n = 0;
    for (const auto &line : c.active_effects())
      n += line.find("adhesion") != std::string::npos;
    return n;
  };
  EXPECT_EQ(count_adhesion_lines(plain), 0);
  EXPECT_EQ(count_adhesion_lines(cohesive), 1); // really the other branch
  advance(plain, 300);
  advance(cohesive, 300);
  expect_identical(plain.snapshot(), cohesive.snapshot());
}

TEST(ShearCell, ShearStartsFromTheLinearProfileAtTheTargetI)
{
  ShearCell cell(tiny_cell());
  cell.prepare();
  const double h = cell.height(), v = cell.top_wall_velocity();
  EXPECT_DOUBLE_EQ(v, 0.2 * h); // v_x = I H from the compacted height
  const auto snap = cell.snapshot();
  for (std::size_t d = 0; d < snap.n_disks(); ++d)
    {
      if (snap.is_wall[d])
        continue;
      const double s =
        std::clamp((snap.position[d].y() - cell.bottom_surface()) / h,
                   0.0,
                   1.0);
      EXPECT_DOUBLE_EQ(snap.velocity[d].x(), v * s) << "disk " << d;
    }
  // One record per interval, one observer call per step.
  int steps = 0, records = 0;
  cell.run_until(
    0.5,
    [&](const ShearCell &) { ++records; },
    [&](const ShearCell &) { ++steps; });
  EXPECT_EQ(records, 2);
  EXPECT_EQ(std::uint64_t(steps), cell.summary().steps);
  EXPECT_NEAR(cell.shear_time(), steps * 2e-3, 1e-9);
}
