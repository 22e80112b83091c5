#include <coupling/gravity_flow_output.h>
#include <coupling/verification.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../scratch.h"

using namespace cohflow::coupling;

namespace
{
  /// A DEM-like profile of u(z) on [-1, depth + 2] with spacing 0.25, its
  /// shear rate by central differences (as derive_profile does).
  template <typename F>
  CoarseGrainedProfile
  profile_of(F u, double depth)
  {
    CoarseGrainedProfile p;
    ProfileColumn        velocity{"u_x", {}, {}}, rate{"shear_rate", {}, {}};
    for (double z = -1; z <= depth + 2 + 1e-9; z += 0.25)
      {
        p.y.push_back(z);
        velocity.value.push_back(u(z));
        velocity.standard_error.push_back(0.01);
        rate.value.push_back((u(z + 1e-4) - u(z - 1e-4)) / 2e-4);
        rate.standard_error.push_back(0.01);
      }
    p.columns = {velocity, rate};
    return p;
  }

  template <typename F>
  ContinuumProfile
  continuum_of(F u, double depth, int n = 400)
  {
    ContinuumProfile c;
    c.depth = depth;
    for (int k = 0; k <= n; ++k)
      {
        c.z.push_back(depth * k / n);
        c.u.push_back(u(depth * k / n));
      }
    return c;
  }

  /// Bagnold: u ~ h^1.5 - (h - z)^1.5.
  double
  bagnold(double z, double h)
  {
    return std::pow(h, 1.5) - std::pow(std::max(0.0, h - z), 1.5);
  }
} // namespace

// The same profile on both sides: every error vanishes (to the
// interpolation of a 400-interval continuum profile, < 1e-4).
TEST(Verification, IdenticalProfilesHaveNoError)
{
  const double h = 20;
  const auto   u = [h](double z) { return bagnold(z, h); };
  const auto   c =
    compare_profiles(profile_of(u, h), continuum_of(u, h), {}, 200);
  EXPECT_LT(c.l2_error, 1e-4);
  EXPECT_LT(std::abs(c.flux_error), 1e-4);
  EXPECT_LT(std::abs(c.velocity_error), 1e-4);
  EXPECT_DOUBLE_EQ(c.z_low, 3);
  EXPECT_DOUBLE_EQ(c.z_high, h - 3);
  EXPECT_EQ(c.n_points, std::size_t((h - 6) / 0.25) + 1);
}

// A continuum 10 % faster everywhere: L2, flux and surface errors are all
// exactly 0.1 (by their definitions), up to the trapezoidal rule's error on
// the Bagnold profile (< 1e-4 at 400 intervals).
TEST(Verification, ScaledProfileHasItsScaleAsError)
{
  const double h = 20;
  const auto   u = [h](double z) { return bagnold(z, h); };
  const auto   c =
    compare_profiles(profile_of(u, h),
                     continuum_of([&](double z) { return 1.1 * u(z); }, h),
                     {},
                     200);
  EXPECT_NEAR(c.l2_error, 0.1, 1e-4);
  EXPECT_NEAR(c.flux_error, 0.1, 1e-4);
  EXPECT_NEAR(c.velocity_error, 0.1, 1e-4);
  // The flux of the Bagnold profile: h^2.5 - h^2.5 / 2.5.
  EXPECT_NEAR(c.flux_dem, std::pow(h, 2.5) * 0.6, 1e-3 * std::pow(h, 2.5));
}

// A DEM layer that slips at its base by s = 2 over the continuum's
// no-slip profile: the slip is measured, and the velocity above it agrees
// (to the interpolation, < 1e-4 of it).
TEST(Verification, WallSlipIsMeasuredAndSeparatedFromTheShear)
{
  const double h = 20, s = 2;
  const auto   u = [h](double z) { return bagnold(std::max(z, 0.0), h); };
  const auto   c =
    compare_profiles(profile_of([&](double z) { return s + u(z); }, h),
                     continuum_of(u, h),
                     {},
                     200);
  EXPECT_NEAR(c.slip_dem, s, 1e-9);
  EXPECT_LT(std::abs(c.sheared_velocity_error), 1e-4);
  EXPECT_NEAR(c.velocity_error, -s / (s + u(h)), 1e-4);
  // A chute: the mean of both walls' slip.
  ComparisonRules chute;
  chute.chute     = true;
  const auto wall = [h](double z) {
    return z <= 0 ? 1.0 : z >= h ? 3.0 : 1 + 2 * z / h;
  };
  EXPECT_NEAR(
    compare_profiles(profile_of(wall, h), continuum_of(wall, h), chute, 200)
      .slip_dem,
    2,
    1e-9);
}

// A DEM layer at rest (its grains creep 1e-5 d in 200 t0) against a
// continuum that flows: no relative error (undefined), the layer at rest
// named; against one at rest too, both are. The rest rule's threshold is
// 0.01 d over the averaging time.
TEST(Verification, ALayerAtRestHasNoRelativeError)
{
  const double h    = 20;
  const auto   rest = [](double z) { return 5e-8 * z / 20; };
  const auto   flow = [h](double z) { return bagnold(z, h); };
  const auto   c =
    compare_profiles(profile_of(rest, h), continuum_of(flow, h), {}, 200);
  EXPECT_TRUE(c.dem_at_rest);
  EXPECT_FALSE(c.continuum_at_rest);
  EXPECT_TRUE(std::isnan(c.l2_error));
  EXPECT_TRUE(std::isnan(c.flux_error));
  EXPECT_TRUE(std::isnan(c.velocity_error));
  EXPECT_TRUE(std::isnan(c.plug_dem));
  EXPECT_GT(c.velocity_continuum, 10);
  const auto both =
    compare_profiles(profile_of(rest, h), continuum_of(rest, h), {}, 200);
  EXPECT_TRUE(both.dem_at_rest && both.continuum_at_rest);
  ComparisonRules rules;
  EXPECT_TRUE(at_rest(0.99 * rules.rest_displacement / 200, 200, rules));
  EXPECT_FALSE(at_rest(1.01 * rules.rest_displacement / 200, 200, rules));
  // A slow flow that does move its grains is not at rest.
  const auto slow = [](double z) { return 1e-3 * z; };
  EXPECT_FALSE(
    compare_profiles(profile_of(slow, h), continuum_of(slow, h), {}, 200)
      .dem_at_rest);
}

// A plane with a plug: sheared below z = 12, rigid above (u constant); the
// DEM plug is the rigid part, 8 d (to the profile spacing 0.25 d).
TEST(Verification, PlugOfAPlaneIsTheUnshearedTop)
{
  const double h = 20, edge = 12;
  const auto   u = [&](double z) {
    const double s = std::min(z, edge);
    return s * (2 * edge - s);
  };
  ComparisonRules rules;
  const auto      p = profile_of(u, h);
  EXPECT_NEAR(dem_plug(p, 3, h - 3, rules), h - edge, 0.5);
  // Without a plug: none reported.
  EXPECT_DOUBLE_EQ(
    dem_plug(profile_of([](double z) { return z; }, h), 3, h - 3, rules), 0);
}

// A chute with a central plug of half-width 4 in a gap of 30.
TEST(Verification, PlugOfAChuteIsItsCentralHalfWidth)
{
  const double gap = 30, half = 4, centre = 15;
  const auto   u = [&](double z) {
    const double x = std::max(0.0, std::abs(z - centre) - half);
    return 100 - x * x;
  };
  ComparisonRules rules;
  rules.chute = true;
  EXPECT_NEAR(dem_plug(profile_of(u, gap), 3, gap - 3, rules), half, 0.5);
}

// write_csv and read_profile_csv round-trip (12 significant digits), and
// a damaged file is refused naming its line.
TEST(Verification, ProfileCsvRoundTripsAndDamageIsLocated)
{
  const auto p    = profile_of([](double z) { return 0.5 * z; }, 10);
  const auto file = cohflow::testing::scratch_file("verification", "p.csv");
  {
    std::ofstream out(file);
    p.write_csv(out);
  }
  const auto q = read_profile_csv(file);
  ASSERT_EQ(q.y.size(), p.y.size());
  for (std::size_t k = 0; k < p.y.size(); ++k)
    EXPECT_NEAR(q.column("u_x").value[k], p.column("u_x").value[k], 1e-10);
  {
    std::ofstream out(file, std::ios::app);
    out << "1,2,x,4,5\n";
  }
  try
    {
      read_profile_csv(file);
      FAIL() << "a damaged profile was read";
    }
  catch (const std::runtime_error &e)
    {
      const std::string line = ":" + std::to_string(p.y.size() + 2) + ":";
      EXPECT_NE(std::string(e.what()).find(line), std::string::npos)
        << e.what();
    }
}
