// The scene registry and the scene interface without solving anything: the
// names the parameter file offers, the domains, the equilibrium stress and
// the steady-flow refusals.
#include <continuum/flow_scene.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace cohflow;

namespace
{
  std::unique_ptr<continuum::FlowScene>
  scene(const std::string &name)
  {
    continuum::FlowGeometry geometry;
    geometry.scene = name;
    return continuum::create_scene(geometry, coupling::GrainProperties());
  }
} // namespace

TEST(FlowScene, RegistryListsTheBuiltInScenes)
{
  EXPECT_EQ(continuum::scene_name_list(),
            "inclined plane|vertical chute|inclined channel");
  for (const auto &name : continuum::scene_names())
    {
      EXPECT_EQ(scene(name)->name(), name);
      EXPECT_FALSE(continuum::scene_description(name).empty());
    }
  try
    {
      scene("inclined plain");
      FAIL() << "an unknown scene was built";
    }
  catch (const continuum::UnknownScene &e)
    {
      EXPECT_NE(std::string(e.what()).find("vertical chute"),
                std::string::npos);
    }
}

TEST(FlowScene, EachSceneNamesItsSummaryQuantities)
{
  // The largest u and the plug: at the free surface and under it on a
  // plane or in a channel, on the centre line and around it in a chute.
  for (const std::string name : {"inclined plane", "inclined channel"})
    {
      EXPECT_EQ(scene(name)->summary_names().velocity, "surface velocity");
      EXPECT_EQ(scene(name)->summary_names().plug, "plug thickness");
    }
  EXPECT_EQ(scene("vertical chute")->summary_names().velocity,
            "centre velocity");
  EXPECT_EQ(scene("vertical chute")->summary_names().plug, "plug half-width");
}

TEST(FlowScene, EquilibriumBalancesTheWeight)
{
  // Inclined plane at 25 degrees, h = 40 mm, rho_b = 0.6 * 2500: the shear
  // stress at the base is the layer's weight along the slope, the pressure
  // its weight normal to it (the solver's body force and pressure).
  const auto   plane = scene("inclined plane");
  const auto   layer = plane->equilibrium();
  const double theta = 25 * 3.14159265358979323846 / 180;
  ASSERT_TRUE(layer);
  EXPECT_NEAR(layer->shear_stress(0),
              plane->body_force() * 0.04,
              1e-12 * layer->shear_stress(0));
  EXPECT_NEAR(layer->pressure(0), plane->max_pressure(), 1e-9);
  EXPECT_NEAR(plane->pressure(0, 0.01),
              1500 * 9.81 * std::cos(theta) * 0.03,
              1e-9);
  // The channel's cross-section has no 1D equilibrium, hence no reference.
  EXPECT_FALSE(scene("inclined channel")->equilibrium());
}

TEST(FlowScene, DomainsMatchTheirDiscretization)
{
  continuum::Discretization d;
  d.coarse_cells   = 8;
  d.periodic_strip = true;
  const auto chute = scene("vertical chute")->domain(d);
  EXPECT_EQ(chute.cells_x, 2u); // p4est needs two columns to be periodic
  EXPECT_TRUE(chute.periodic_x);
  EXPECT_TRUE(chute.flux_per_unit_width);
  EXPECT_DOUBLE_EQ(chute.s_min, -0.02);
  EXPECT_TRUE(chute.refine_rows_only); // the 1D problem: rows, not columns
  // Square cells on the finest mesh (8 x 2^3 rows over the 0.04 m width).
  EXPECT_DOUBLE_EQ(chute.x_max, 2 * 0.04 / (8 << d.global_refinements));
  const auto channel = scene("inclined channel")->domain(d);
  EXPECT_FALSE(channel.periodic_x); // a cross-section is never a strip
  EXPECT_FALSE(channel.refine_rows_only);
  EXPECT_EQ(channel.cells_x % 2, 0u); // y = 0 is a mesh line
  EXPECT_EQ(channel.walls.size(), 3u);
}

TEST(FlowScene, RefusesWhatCannotFlowSteadily)
{
  coupling::RheologyCoefficients c; // mu1 = 0.29, mu2 = 0.80
  continuum::FlowGeometry        g;
  g.angle          = 40; // tan = 0.84 > mu2
  const auto steep = continuum::create_scene(g, coupling::GrainProperties())
                       ->refuse_steady_flow(c);
  ASSERT_TRUE(steep);
  EXPECT_EQ(steep->parameter, "Angle");
  EXPECT_FALSE(scene("inclined plane")->refuse_steady_flow(c));
  g.scene         = "vertical chute";
  g.half_width    = 0.05; // rho_b g W / P = 1.47 > mu2
  const auto wide = continuum::create_scene(g, coupling::GrainProperties())
                      ->refuse_steady_flow(c);
  ASSERT_TRUE(wide);
  EXPECT_EQ(wide->parameter, "Confining pressure");
}

TEST(FlowScene, PlugIsReadFromTheStressFreeEnd)
{
  // From the end at s = 1 the stress stays below the yield stress down to
  // s = 0.5 (stress - yield = -1 there) and is above it at s = 0.25 (+1):
  // the edge is interpolated half-way, at s = 0.375, 0.625 below the end.
  std::vector<continuum::ProfilePoint> profile(5);
  for (unsigned int i = 0; i < profile.size(); ++i)
    {
      profile[i].s            = 1 - 0.25 * i;
      profile[i].yield_stress = 2;
      profile[i].stress       = i < 2 ? 0.0 : i == 2 ? 1.0 : 3.0;
    }
  std::vector<const continuum::ProfilePoint *> walk;
  for (const auto &pt : profile)
    walk.push_back(&pt);
  auto plug = continuum::plug_from_stress_free_end(walk, 1, 1);
  EXPECT_TRUE(plug.flowing);
  EXPECT_NEAR(plug.thickness, 0.625, 1e-12);
  for (auto &pt : profile)
    pt.stress = 0;
  plug = continuum::plug_from_stress_free_end(walk, 1, 1);
  EXPECT_FALSE(plug.flowing);
  EXPECT_EQ(plug.thickness, 1);
}
