// The campaign's per-I entries reach the cells: a parsed parameter file's
// `Shear strains` and `Time steps` set each cell's strain, time step and the
// proportionally scaled record interval and transient.

#include <deal.II/base/parameter_handler.h>

#include <calibrate_parameters.h>
#include <gtest/gtest.h>

using namespace cohflow::apps;

namespace
{
  CalibrateParameters
  parsed(const std::string &text)
  {
    dealii::ParameterHandler prm;
    CalibrateParameters::declare_parameters(prm);
    prm.parse_input_from_string(text);
    CalibrateParameters p;
    p.parse_parameters(prm);
    return p;
  }
} // namespace

TEST(CalibrateParameters, PerInertialNumberStrainsAndTimeStepsReachTheCells)
{
  const auto p = parsed("subsection Run\n"
                        "  set Shear strain    = 2\n"
                        "  set Record interval = 0.05\n"
                        "end\n"
                        "subsection Measurements\n"
                        "  set Transient strain = 0.5\n"
                        "end\n"
                        "subsection Campaign\n"
                        "  set Inertial numbers = 0.01, 0.1\n"
                        "  set Adhesion indices = 0, 5\n"
                        "  set Shear strains    = 4, 8\n"
                        "  set Time steps       = 0.02, 0.002\n"
                        "end\n");
  ASSERT_EQ(p.campaign.shear_strains.size(), 2u);
  ASSERT_EQ(p.campaign.time_steps.size(), 2u);
  const double strain[] = {4, 8}, h[] = {0.02, 0.002};
  for (std::size_t i = 0; i < 2; ++i)
    {
      const auto s = p.cell_setup(i);
      EXPECT_EQ(s.cell.shear_strain, strain[i]);
      EXPECT_EQ(s.cell.time_step, h[i]);
      // Same number of records and the same transient share at every I.
      EXPECT_DOUBLE_EQ(s.cell.record_interval, 0.05 * strain[i] / 2);
      EXPECT_DOUBLE_EQ(s.rules.transient_strain, 0.5 * strain[i] / 2);
    }
}

TEST(CalibrateParameters, WithoutPerInertialNumberEntriesTheRunValuesApply)
{
  const auto p = parsed("subsection Numerics\n"
                        "  set Time step = 0.003\n"
                        "end\n"
                        "subsection Run\n"
                        "  set Shear strain = 2\n"
                        "end\n"
                        "subsection Campaign\n"
                        "  set Inertial numbers = 0.01, 0.1\n"
                        "  set Adhesion indices = 0, 5\n"
                        "end\n");
  for (std::size_t i = 0; i < 2; ++i)
    {
      EXPECT_EQ(p.cell_setup(i).cell.shear_strain, 2);
      EXPECT_EQ(p.cell_setup(i).cell.time_step, 0.003);
    }
}

TEST(CalibrateParameters, TheShippedTablesSayTheirMaterial)
{
  // Written before tables recorded it: the material comes from the campaign
  // parameters, a parameter they predate at its value before it existed
  // (paper_np1000 ran before `Adhesion rule` existed, under gap tolerance).
  const std::string data = std::string(COHFLOW_SOURCE_DIR) + "/data/rheology/";
  const auto        history =
    table_material(cohflow::coupling::read_table(data + "paper_np1000_history/"
                                                        "table.h5"));
  ASSERT_TRUE(history.has_value());
  EXPECT_EQ(history->adhesion_rule, "contact history");
  EXPECT_EQ(history->break_distance, 1e-4);
  EXPECT_EQ(history->size_ratio, 10);
  EXPECT_EQ(history->friction, 0.4);
  const auto first = table_material(
    cohflow::coupling::read_table(data + "paper_np1000/table.h5"));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->adhesion_rule, "gap tolerance");
  // Not measured by DEM: no material.
  EXPECT_FALSE(
    table_material(cohflow::coupling::read_table(data + "closed_form_paper.h5"))
      .has_value());
}
