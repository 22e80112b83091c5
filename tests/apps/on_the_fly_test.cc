// `cohflow flow` with Rheology/Model = on the fly: the loop with the
// closed-form stand-in for DEM (its test double: cells that cost nothing),
// and a tiny real case with DEM shear cells.

#include <coupling/json.h>
#include <coupling/rheology_table.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../scratch.h"
#include "cohflow_process.h"

namespace
{
  namespace fs = std::filesystem;

  using cohflow::testing::read_file;
  using cohflow::testing::run_cohflow;

  /// The cohesionless plane at 25 degrees (Bagnold: I is the same at every
  /// depth) with @p model; @p extra is appended.
  fs::path
  write_plane(const std::string &name,
              const std::string &rheology,
              const std::string &extra = "")
  {
    const auto file = cohflow::testing::scratch_file("otf", name + ".prm");
    std::ofstream(file)
      << "subsection Scene\n  set Scene = inclined plane\n  set Angle = 25\n"
      << "end\nsubsection Grains\n  set Adhesion force = 0\nend\n"
      << "subsection Rheology\n"
      << rheology << "end\n"
      << "subsection Discretization\n  set Global refinements = 3\nend\n"
      << extra;
    return file;
  }

  const std::string closed_form_loop =
    "subsection On the fly\n  set Micro model = closed form\n"
    "  set Closed-form error = 0.005\n  set Tolerance = 0.02\nend\n"
    "subsection Micro cell\n  subsection Campaign\n"
    "    set Inertial numbers = 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, "
    "0.2, 0.5\n    set Adhesion indices = 0\n  end\nend\n";

  /// The plane on the fly from @p table, cells by the closed-form stand-in.
  fs::path
  closed_form_plane(const std::string &name, const fs::path &table)
  {
    return write_plane(name,
                       "  set Model = on the fly\n  set Table file = " +
                         table.string() + "\n",
                       closed_form_loop);
  }

  std::vector<double>
  profile_u(const fs::path &csv)
  {
    std::ifstream       in(csv);
    std::string         line;
    std::vector<double> u;
    std::getline(in, line);
    std::size_t column = 0;
    for (std::stringstream h(line); std::getline(h, line, ','); ++column)
      if (line == "u")
        break;
    while (std::getline(in, line))
      {
        std::stringstream row(line);
        std::string       cell;
        for (std::size_t c = 0; c <= column; ++c)
          std::getline(row, cell, ',');
        u.push_back(std::stod(cell));
      }
    return u;
  }
} // namespace

// From an empty table the loop asks only for the cells around the flow's
// I (the Bagnold plane's I is about 0.1 at every depth: the nodes around
// it and their outer neighbours, which the cubic's slopes read; none below
// 0.02 of the 9 I nodes), and the final profile is the micro law's. Bound: a
// q/p error e moves the plane's I by e mu / (I dmu/dI) = 4.9 e here (mu(I) with
// mu1 = 0.34, mu2 = 0.85, I0 = 0.279 at tan 25); the answered error estimates
// stay below the 2 % tolerance, so the profile must be within 10 %, and
// is within 1 % (measured 0.2 %). Rerun on the persisted table: no cell.
TEST(OnTheFly, ClosedFormMicroModelGivesItsLawsProfileWithFewCells)
{
  const auto dir   = cohflow::testing::scratch_directory("otf");
  const auto table = dir / "table.h5";
  fs::remove(table);
  std::string errors;
  const auto  loop = closed_form_plane("loop", table);
  ASSERT_EQ(run_cohflow("flow " + loop.string() + " --output " +
                          (dir / "loop").string() + " --quiet --force",
                        errors),
            0)
    << errors;
  const auto t = cohflow::coupling::read_table(table);
  EXPECT_GE(t.runs().size(), 2u);
  EXPECT_LT(t.runs().size(), t.n_cells());
  for (const auto &run : t.runs())
    EXPECT_GE(run.target_inertial_number, 0.02)
      << "a cell the flow does not need";

  // The micro model's law itself: mu1, mu2 raised by the default shift.
  const auto truth = write_plane("truth",
                                 "  set Model = cohesive mu(I)\n"
                                 "  set mu1 = 0.34\n  set mu2 = 0.85\n");
  ASSERT_EQ(run_cohflow("flow " + truth.string() + " --output " +
                          (dir / "truth").string() + " --quiet --force",
                        errors),
            0)
    << errors;
  const auto a = profile_u(dir / "loop" / "profile.csv");
  const auto b = profile_u(dir / "truth" / "profile.csv");
  ASSERT_EQ(a.size(), b.size());
  double d2 = 0, n2 = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    {
      d2 += (a[k] - b[k]) * (a[k] - b[k]);
      n2 += b[k] * b[k];
    }
  EXPECT_LT(std::sqrt(d2 / n2), 0.01);

  // Again, on the table it left: answered from it, no new cell.
  ASSERT_EQ(run_cohflow("flow " + loop.string() + " --output " +
                          (dir / "again").string() + " --quiet --force",
                        errors),
            0)
    << errors;
  EXPECT_EQ(cohflow::coupling::read_table(table).runs().size(),
            t.runs().size());
  const std::string json = read_file(dir / "again" / "on_the_fly.json");
  EXPECT_NE(json.find("\"cells_run\": 0"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"cells_run\": 1"), std::string::npos) << json;
}

// --resume: a finished flow is left alone ("nothing to resume", exit 0,
// nothing rewritten); one that stopped before its results (here: their
// summary removed, as a signal before the end leaves it) runs again and
// asks the table, which has every cell it finished, for nothing new.
TEST(OnTheFly, ResumeLeavesAFinishedRunAloneAndRecomputesNoCell)
{
  const auto dir   = cohflow::testing::scratch_directory("otf_resume");
  const auto table = dir / "table.h5";
  const auto out   = dir / "run";
  fs::remove(table);
  fs::remove_all(out);
  std::string       errors;
  const auto        loop = closed_form_plane("resume", table);
  const std::string command =
    "flow " + loop.string() + " --output " + out.string();
  ASSERT_EQ(run_cohflow(command + " --quiet", errors), 0) << errors;
  const std::size_t cells = cohflow::coupling::read_table(table).runs().size();
  ASSERT_GE(cells, 2u);
  const auto written = fs::last_write_time(out / "summary.json");

  // (The driver's "nothing to resume ... is finished" goes to stdout:
  // DriverTest.ResumeOfAFinishedRunRewritesNothing.)
  const auto json_written = fs::last_write_time(out / "on_the_fly.json");
  ASSERT_EQ(run_cohflow(command + " --resume", errors), 0) << errors;
  EXPECT_EQ(fs::last_write_time(out / "summary.json"), written);
  EXPECT_EQ(fs::last_write_time(out / "on_the_fly.json"), json_written);

  fs::remove(out / "summary.json");
  ASSERT_EQ(run_cohflow(command + " --resume --quiet", errors), 0) << errors;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_EQ(cohflow::coupling::read_table(table).runs().size(), cells);
  const std::string json = read_file(out / "on_the_fly.json");
  EXPECT_NE(json.find("\"cells_run\": 0"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"cells_run\": 1"), std::string::npos) << json;
}

// Cells with 5 % noise cannot give 1 %: refused once the noise is known,
// naming it.
TEST(OnTheFly, ToleranceBelowTheNoiseIsRefused)
{
  const auto  dir   = cohflow::testing::scratch_directory("otf");
  const auto  table = dir / "noisy.h5";
  std::string errors;
  fs::remove(table);
  std::string loop = closed_form_loop;
  loop.replace(loop.find("0.005"), 5, "0.05");
  loop.replace(loop.find("set Tolerance = 0.02"), 20, "set Tolerance = 0.01");
  const auto file =
    write_plane("noisy",
                "  set Model = on the fly\n  set Table file = " +
                  table.string() + "\n",
                loop);
  EXPECT_EQ(run_cohflow("flow " + file.string() + " --output " +
                          (dir / "noisy").string() + " --quiet --force",
                        errors),
            1);
  EXPECT_NE(errors.find("below the DEM noise level 0.05"), std::string::npos)
    << errors;
}

// The real thing, tiny: DEM shear cells of 100 disks sheared 1.5 units,
// from an empty table, as many as the plane needs (a loose tolerance:
// these cells are noisy; a test of the pipeline, not of accuracy).
TEST(OnTheFly, TinyRealCaseWithDemCells)
{
  const auto  dir   = cohflow::testing::scratch_directory("otf");
  const auto  table = dir / "dem.h5";
  std::string errors;
  fs::remove(table);
  const auto file = write_plane(
    "dem",
    "  set Model = on the fly\n  set Table file = " + table.string() + "\n",
    "subsection On the fly\n  set Tolerance = 0.5\nend\n"
    "subsection Micro cell\n"
    "  subsection Sample\n    set Number of particles = 100\n"
    "    set Maximum diameter = 2\n  end\n"
    "  subsection Numerics\n    set Time step = 0.004\n"
    "    set Tolerance = 0.001\n  end\n"
    "  subsection Compaction\n    set Time step = 0.01\n"
    "    set Tolerance = 0.01\n    set Max time = 20\n  end\n"
    "  subsection Run\n    set Shear strain = 1.5\n"
    "    set Record interval = 0.05\n  end\n"
    "  subsection Measurements\n    set Transient strain = 0.5\n"
    "    set Wall exclusion = 1\n  end\n"
    "  subsection Campaign\n    set Inertial numbers = 0.05, 0.1, 0.2, 0.4\n"
    "    set Adhesion indices = 0\n  end\nend\n");
  const int status = run_cohflow("flow " + file.string() + " --output " +
                                   (dir / "dem").string() + " --quiet --force",
                                 errors);
  EXPECT_TRUE(status == 0 || status == 1) << errors;
  const auto t = cohflow::coupling::read_table(table);
  EXPECT_GE(t.runs().size(), 1u);
  for (const auto &run : t.runs())
    EXPECT_TRUE(run.cpu_seconds > 0) << "a real cell costs something";
  const std::string json = read_file(dir / "dem" / "on_the_fly.json");
  EXPECT_NE(json.find("DEM shear cell"), std::string::npos) << json;
  EXPECT_TRUE(fs::exists(dir / "dem" / "profile.csv"));
}
