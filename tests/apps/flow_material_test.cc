// A continuum scene that uses a DEM table says which material (grains,
// adhesion rule, break distance) its law inherits: README command (1)'s
// scene, whose shipped table predates recording it in the table, reads it
// from the table's campaign parameters.

#include <deal.II/base/parameter_handler.h>

#include <continuum/flow_summary.h>

#include <flow_parameters.h>
#include <gtest/gtest.h>
#include <parameter_file.h>

#include <filesystem>

using namespace cohflow;

namespace
{
  /// The law of a shipped scene, parsed from the repository root (where
  /// scenes name their tables from); the working directory is restored.
  std::shared_ptr<const coupling::Rheology>
  law_of_scene(const std::string &scene)
  {
    const auto here = std::filesystem::current_path();
    std::filesystem::current_path(COHFLOW_SOURCE_DIR);
    dealii::ParameterHandler prm;
    apps::FlowParameters::declare_parameters(prm);
    apps::parse_parameter_file(prm, scene);
    apps::FlowParameters parameters;
    parameters.parse_parameters(prm);
    std::filesystem::current_path(here);
    return parameters.law;
  }
} // namespace

TEST(FlowMaterial, TheDefaultSceneSaysTheMaterialOfItsTable)
{
  const auto law = law_of_scene("data/scenes/inclined_plane_dem.prm");
  ASSERT_TRUE(law);
  EXPECT_EQ(continuum::inherited_material(*law),
            "size ratio 10 (uniform area), mu_s 0.4, adhesion rule 'contact "
            "history', break distance 0.0001 d");
}

TEST(FlowMaterial, AClosedFormLawHasNone)
{
  const auto law = law_of_scene("data/scenes/inclined_plane_cohesive.prm");
  ASSERT_TRUE(law);
  EXPECT_EQ(continuum::inherited_material(*law), "");
}
