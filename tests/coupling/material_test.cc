#include <coupling/material.h>
#include <coupling/rheology_table.h>
#include <dem/shear_cell.h>

#include <gtest/gtest.h>
#include <scratch.h>

using namespace cohflow;
using namespace cohflow::coupling;

namespace
{
  GrainMaterial
  history(double delta)
  {
    dem::ShearCellParameters p;
    p.adhesion_rule          = dem::AdhesionRule::contact_history;
    p.adhesion_gap_tolerance = delta;
    return material_of(p);
  }
} // namespace

TEST(GrainMaterial, NamesTheRuleAndBreakDistanceOfACell)
{
  const GrainMaterial m = history(1e-4);
  EXPECT_EQ(m.adhesion_rule, "contact history");
  EXPECT_EQ(m.break_distance, 1e-4);
  EXPECT_EQ(m.size_ratio, dem::ShearCellParameters().size_ratio);
  EXPECT_NE(describe(m).find("break distance 0.0001 d"), std::string::npos)
    << describe(m);
}

TEST(GrainMaterial, AMismatchNamesBothValues)
{
  EXPECT_NO_THROW(require_same_material(
    history(1e-4), "table", history(1e-4), "scene", "combine them"));
  GrainMaterial held = history(1e-3);
  held.adhesion_rule = "held bond";
  const auto d       = differences(history(1e-4), held, "table", "scene");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0],
            "adhesion rule 'contact history' (table) against "
            "'held bond' (scene)");
  EXPECT_EQ(d[1], "break distance 0.0001 d (table) against 0.001 d (scene)");
  try
    {
      require_same_material(history(1e-4), "table", held, "scene", "fit");
      FAIL() << "two materials were accepted together";
    }
  catch (const MaterialMismatch &e)
    {
      EXPECT_NE(std::string(e.what()).find("cannot fit"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("0.001 d (scene)"),
                std::string::npos);
    }
}

TEST(GrainMaterial, TravelsWithATableAndIsAbsentInOlderOnes)
{
  const auto file =
    cohflow::testing::scratch_directory("material") / "table.h5";
  RheologyTable t({0.01, 0.1}, {0, 10}, 1);
  write_table(file, t);
  EXPECT_FALSE(read_table(file).provenance.material.has_value());
  t.provenance.material = history(1e-5);
  write_table(file, t);
  const auto back = read_table(file).provenance.material;
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(*back == history(1e-5));
  EXPECT_NE(table_info(read_table(file)).find("break distance 1e-05 d"),
            std::string::npos);
}
