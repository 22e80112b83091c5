#include <coupling/gravity_flow_output.h>
#include <coupling/gravity_flow_runner.h>
#include <coupling/json.h>
#include <coupling/output_directory.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "../scratch.h"

using namespace cohflow;
using coupling::GravityFlowRunner;
using coupling::GravityFlowStatus;

namespace
{
  /// A short real plane flow: 150 disks of size ratio 2 over 10 d at 30
  /// degrees, steady windows of 2 t0 (a loose rule, for tests of the
  /// machinery, not of physics).
  dem::GravityFlowParameters
  small_plane()
  {
    dem::GravityFlowParameters p;
    p.n_particles       = 150;
    p.size_ratio        = 2;
    p.width             = 10;
    p.angle             = 30;
    p.time_step         = 2e-3;
    p.tolerance         = 1e-3;
    p.settling_max_time = 30;
    p.settling_speed    = 0.05;
    return p;
  }

  coupling::GravityFlowRunSettings
  short_run()
  {
    coupling::GravityFlowRunSettings s;
    s.record_interval                     = 0.25;
    s.steady_window                       = 2;
    s.steady_tolerance                    = 0.5;
    s.averaging_time                      = 2;
    s.max_flow_time                       = 40;
    s.checkpoint_interval                 = 1;
    s.coarse_graining.snapshots_per_block = 2;
    return s;
  }
} // namespace

// The whole run: steady by the stated rule, averaged over the averaging
// time, a profile with standard errors, a summary whose numbers follow
// their definitions.
TEST(GravityFlowRunner, RunsToASteadyAveragedProfile)
{
  GravityFlowRunner run(small_plane(), short_run(), {});
  EXPECT_FALSE(run.resume_or_prepare());
  EXPECT_TRUE(run.run());
  EXPECT_EQ(run.status(), GravityFlowStatus::done);
  EXPECT_GE(run.steady_time(), 2 * short_run().steady_window);
  EXPECT_EQ(run.n_averaged(), 8u); // 2 t0 / 0.25
  const auto summary = coupling::summarize(run, run.profile(), 1.0);
  EXPECT_GT(summary.bulk_packing_fraction, 0.6);
  EXPECT_LT(summary.bulk_packing_fraction, 0.9);
  // The equivalent depth carries the layer's solid at that packing.
  EXPECT_NEAR(summary.equivalent_depth * summary.bulk_packing_fraction,
              run.cell().solid_depth(),
              1e-9);
  EXPECT_GT(summary.surface_velocity, 0);
  EXPECT_GT(summary.flux, 0);
  EXPECT_LT(summary.flux, summary.surface_velocity * summary.equivalent_depth);
  EXPECT_EQ(summary.blocks, 4u);
  const std::string json = coupling::gravity_flow_summary_json(summary, "");
  EXPECT_DOUBLE_EQ(coupling::json::find_number(json, "snapshots"), 8);
  EXPECT_EQ(coupling::json::find_string(json, "status"), "steady, averaged");
  EXPECT_FALSE(summary.at_rest);
}

// Below the yield angle (10 degrees, tan 10 = 0.18 against mu_1 ~ 0.27) the
// settled layer stays at rest: the summary says so, by the rule of
// coupling::at_rest (a grain moves less than 0.01 d over the averaging
// time), and the drift of its vanishing mean velocity is no warning.
TEST(GravityFlowRunner, ALayerAtRestIsReportedAsSuch)
{
  auto plane  = small_plane();
  plane.angle = 10;
  GravityFlowRunner run(plane, short_run(), {});
  run.resume_or_prepare();
  EXPECT_TRUE(run.run());
  const auto summary = coupling::summarize(run, run.profile(), 1.0);
  EXPECT_TRUE(summary.at_rest);
  EXPECT_EQ(summary.status, "at rest, averaged");
  ASSERT_FALSE(summary.warnings.empty());
  EXPECT_EQ(summary.warnings.front().rfind("the layer is at rest", 0), 0u);
  for (const auto &w : summary.warnings)
    EXPECT_EQ(w.find("drifted"), std::string::npos) << w;
  const std::string json = coupling::gravity_flow_summary_json(summary, "");
  EXPECT_NE(json.find("\"at_rest\": true"), std::string::npos);
}

// Stopped at a record boundary and resumed from the checkpoint, the run
// gives the uninterrupted run's profile bit for bit.
TEST(GravityFlowRunner, ResumesBitForBit)
{
  const auto checkpoint =
    cohflow::testing::scratch_file("gravity_flow", "resume.bin");

  GravityFlowRunner whole(small_plane(), short_run(), {});
  whole.resume_or_prepare();
  whole.run();

  {
    GravityFlowRunner first(small_plane(), short_run(), {checkpoint, 1, true});
    coupling::GravityFlowObserver stop;
    int                           records = 0;
    // Stop during the averaging (after the steady time plus a bit).
    stop.stop_requested = [&] {
      return ++records > 4 && first.status() == GravityFlowStatus::averaging;
    };
    first.resume_or_prepare();
    EXPECT_FALSE(first.run(stop));
  }
  GravityFlowRunner second(small_plane(), short_run(), {checkpoint, 1, true});
  EXPECT_TRUE(second.resume_or_prepare());
  EXPECT_TRUE(second.run());
  const auto a = whole.profile(), b = second.profile();
  ASSERT_EQ(a.y.size(), b.y.size());
  for (const auto &column : a.columns)
    for (std::size_t k = 0; k < a.y.size(); ++k)
      {
        const double x = column.value[k], y = b.column(column.name).value[k];
        EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y)))
          << column.name << " at " << a.y[k];
      }
  EXPECT_EQ(whole.series().size(), second.series().size());
}

TEST(GravityFlowRunner, CheckpointOfAnotherRecordIntervalIsRefused)
{
  const auto checkpoint =
    cohflow::testing::scratch_file("gravity_flow", "other.bin");
  {
    GravityFlowRunner first(small_plane(), short_run(), {checkpoint, 1, true});
    coupling::GravityFlowObserver stop;
    stop.stop_requested = [] { return true; };
    first.resume_or_prepare();
    first.run(stop);
  }
  auto other            = short_run();
  other.record_interval = 0.5;
  GravityFlowRunner second(small_plane(), other, {checkpoint, 1, true});
  EXPECT_THROW(second.resume_or_prepare(), coupling::OutputError);
}

TEST(GravityFlowRunner, SettingsValidationNamesTheField)
{
  auto s          = short_run();
  s.steady_window = 0.1;
  try
    {
      s.validate();
      FAIL() << "a steady window shorter than two records was accepted";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("steady_window"), std::string::npos);
    }
}
