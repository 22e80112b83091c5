// `cohflow verify` end to end, with a short real DEM inclined plane (small
// and short: a test of the pipeline, not of the physics), and its
// refusals.

#include <coupling/json.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../scratch.h"
#include "cohflow_process.h"

namespace
{
  namespace fs = std::filesystem;

  using cohflow::testing::read_file;
  using cohflow::testing::run_cohflow;

  /// A case on the shipped table, with a DEM flow of 150 disks over 10 d
  /// (the table's grains) and a loose steady rule; @p dem_extra goes into
  /// subsection DEM, @p verification_extra into subsection Verification.
  fs::path
  write_case(const std::string &name,
             const std::string &dem_extra          = "",
             const std::string &verification_extra = "")
  {
    const auto file = cohflow::testing::scratch_file("verify", name + ".prm");
    std::ofstream(file)
      << "subsection Scene\n  set Scene = inclined plane\n  set Angle = 25\n"
      << "end\nsubsection Grains\n  set Adhesion force = 0\nend\n"
      << "subsection Rheology\n  set Model = DEM table fit\n"
      << "  set Table file = " << COHFLOW_SOURCE_DIR
      << "/data/rheology/paper_np1000_history/table.h5\nend\n"
      << "subsection Discretization\n  set Global refinements = 2\nend\n"
      << "subsection DEM\n"
      << "  subsection Sample\n    set Number of particles = 150\n"
      << "    set Width = 10\n  end\n"
      << "  subsection Numerics\n    set Time step = 0.002\n"
      << "    set Tolerance = 0.001\n  end\n"
      << "  subsection Settling\n    set Max time = 30\n"
      << "    set Calm speed = 0.05\n  end\n"
      << "  subsection Run\n    set Record interval = 0.25\n"
      << "    set Steady window = 2\n    set Steady tolerance = 0.5\n"
      << "    set Averaging time = 2\n    set Maximum flow time = 40\n  end\n"
      << "  subsection Coarse graining\n    set Snapshots per block = 2\n"
      << "  end\n  subsection Output\n    set Snapshot interval = 0\n  end\n"
      << dem_extra << "end\n"
      << "subsection Verification\n"
      << verification_extra << "end\n";
    return file;
  }
} // namespace

TEST(Verify, ShortRealPlaneRunsThroughThePipelineAndIsReused)
{
  const auto  dir = cohflow::testing::scratch_directory("verify") / "plane";
  std::string errors;
  ASSERT_EQ(run_cohflow("verify " + write_case("plane").string() +
                          " --output " + dir.string() + " --quiet --force",
                        errors),
            0)
    << errors;
  for (const char *file : {"verify.json",
                           "verify.txt",
                           "comparison.csv",
                           "dem/summary.json",
                           "dem/profile.csv",
                           "dem/parameters.prm",
                           "continuum/summary.json"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  const std::string json = read_file(dir / "verify.json");
  using cohflow::coupling::json::find_number;
  const double l2 = find_number(json, "l2_error");
  EXPECT_TRUE(std::isfinite(l2) && l2 > 0) << json;
  EXPECT_TRUE(std::isfinite(find_number(json, "flux_error"))) << json;
  EXPECT_TRUE(std::isfinite(find_number(json, "velocity_error"))) << json;
  EXPECT_GT(find_number(json, "points"), 5) << json;
  EXPECT_GT(find_number(json, "local_points"), 5) << json;
  // The continuum ran on the DEM's layer.
  EXPECT_DOUBLE_EQ(find_number(json, "depth"),
                   find_number(read_file(dir / "dem/summary.json"),
                               "equivalent_depth"));

  // The same case pointed at that DEM result reuses it: same numbers.
  const auto again = cohflow::testing::scratch_directory("verify") / "again";
  ASSERT_EQ(run_cohflow("verify " +
                          write_case("reuse",
                                     "",
                                     "  set DEM result = " +
                                       (dir / "dem").string() + "\n")
                            .string() +
                          " --output " + again.string() + " --quiet --force",
                        errors),
            0)
    << errors;
  const std::string reused = read_file(again / "verify.json");
  EXPECT_NE(reused.find("\"dem_reused\": true"), std::string::npos);
  EXPECT_DOUBLE_EQ(find_number(reused, "l2_error"), l2);

  // A DEM flow of another seed is not that result: refused, naming it.
  EXPECT_EQ(run_cohflow("verify " +
                          write_case("other",
                                     "  subsection Sample\n    set Seed = 7\n"
                                     "  end\n",
                                     "  set DEM result = " +
                                       (dir / "dem").string() + "\n")
                            .string() +
                          " --output " +
                          (dir.parent_path() / "other").string() +
                          " --quiet --force",
                        errors),
            2);
  EXPECT_NE(errors.find("other parameters"), std::string::npos) << errors;
  EXPECT_NE(errors.find("Seed"), std::string::npos) << errors;
}

// The table was measured with d_max/d_min = 10: a DEM flow of other grains
// would test another material, and is refused before any work.
TEST(Verify, RefusesDemGrainsOtherThanTheTables)
{
  const auto  dir = cohflow::testing::scratch_directory("verify") / "grains";
  std::string errors;
  EXPECT_EQ(run_cohflow("verify " +
                          write_case("grains",
                                     "  subsection Sample\n"
                                     "    set Maximum diameter = 2\n  end\n")
                            .string() +
                          " --output " + dir.string() + " --quiet --force",
                        errors),
            2);
  EXPECT_NE(errors.find("size ratio 10 (table) against 2 (DEM flow)"),
            std::string::npos)
    << errors;
  EXPECT_NE(errors.find("grains.prm:"), std::string::npos) << errors;
  EXPECT_FALSE(fs::exists(dir / "dem"));
}

// The shipped case runs from a clean checkout on its shipped DEM result
// (data/verification/plane_cohesionless, reused after checking that its
// parameters are the case's), into finite errors.
TEST(Verify, ShippedCaseRunsOnItsShippedDemResult)
{
  const auto  dir = cohflow::testing::scratch_directory("verify") / "shipped";
  std::string errors;
  const std::string command =
    "cd " + std::string(COHFLOW_SOURCE_DIR) + " && " +
    std::string(COHFLOW_BINARY) +
    " verify data/scenes/verify/plane_cohesionless.prm --output " +
    dir.string() + " --quiet --force";
  const int status = std::system((command + " > /dev/null 2> " +
                                  (dir.parent_path() / "shipped.err").string())
                                   .c_str());
  errors           = read_file(dir.parent_path() / "shipped.err");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << errors;
  const std::string json = read_file(dir / "verify.json");
  EXPECT_NE(json.find("\"dem_reused\": true"), std::string::npos) << json;
  using cohflow::coupling::json::find_number;
  EXPECT_TRUE(std::isfinite(find_number(json, "l2_error"))) << json;
  EXPECT_GT(find_number(json, "points"), 50) << json;
}
