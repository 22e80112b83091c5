#include <coupling/output_directory.h>
#include <coupling/shear_recorder.h>
#include <coupling/shear_runner.h>
#include <dem/binary_io.h>

#include <gtest/gtest.h>
#include <scratch.h>

#include <fstream>
#include <sstream>

using namespace cohflow;
using namespace cohflow::coupling;

namespace
{
  /// 80 cohesive disks at I = 0.2: seconds, and every part of a run.
  dem::ShearCellParameters
  tiny_cell(double shear_strain)
  {
    dem::ShearCellParameters p;
    p.n_particles           = 80;
    p.inertial_number       = 0.2;
    p.adhesion_index        = 5;
    p.seed                  = 3;
    p.time_step             = 2e-3;
    p.tolerance             = 1e-3;
    p.compaction_time_step  = 5e-3;
    p.compaction_max_sweeps = 200;
    p.compaction_max_time   = 8;
    p.shear_strain          = shear_strain;
    p.record_interval       = 0.05;
    return p;
  }

  constexpr std::size_t bins = 9;

  std::filesystem::path
  scratch(const std::string &name)
  {
    const auto f = cohflow::testing::scratch_directory("shear_runner") / name;
    std::filesystem::remove(f);
    return f;
  }

  /// The uninterrupted run to strain 1.
  const ShearTimeSeries &
  whole_run()
  {
    static const ShearTimeSeries series = [] {
      ShearRunner run(tiny_cell(1.0), {}, bins, {});
      EXPECT_FALSE(run.resume_or_prepare());
      run.shear();
      return run.series();
    }();
    return series;
  }
} // namespace

TEST(ShearRunner, ResumedRunEqualsTheUninterruptedOneBitForBit)
{
  const auto file = scratch("resume.checkpoint");
  {
    // Stops at strain 0.5, where its last checkpoint was written.
    ShearRunner first(tiny_cell(0.5), {}, bins, {file, 0.25});
    EXPECT_FALSE(first.resume_or_prepare());
    first.shear();
  }
  ASSERT_TRUE(std::filesystem::exists(file));
  ShearRunner second(tiny_cell(1.0), {}, bins, {file, 0.25});
  ASSERT_TRUE(second.resume_or_prepare());
  EXPECT_NEAR(second.session_start_strain(), 0.5, 0.01);
  EXPECT_GT(second.earlier_cpu_seconds(), 0);
  second.shear();
  EXPECT_TRUE(second.series() == whole_run());
  second.remove_checkpoint();
  EXPECT_FALSE(std::filesystem::exists(file));
}

// A stop request (a signal, in the verbs) stops the run at the next record
// boundary with a checkpoint off the checkpoint interval; the resumed run
// is the uninterrupted one, bit for bit.
TEST(ShearRunner, StoppedAtARecordBoundaryAndResumedEqualsTheUninterrupted)
{
  const auto file       = scratch("stop.checkpoint");
  double     stopped_at = 0;
  {
    ShearRunner   first(tiny_cell(1.0), {}, bins, {file, 0.25});
    ShearObserver observer;
    int           records   = 0;
    observer.after_record   = [&] { ++records; };
    observer.stop_requested = [&] { return records == 7; };
    EXPECT_FALSE(first.resume_or_prepare());
    EXPECT_FALSE(first.shear(observer));
    EXPECT_EQ(first.series().size(), 7u);
    stopped_at = first.cell().strain();
  }
  EXPECT_NEAR(stopped_at, 0.35, 0.01); // not a checkpoint-interval strain
  ShearRunner second(tiny_cell(1.0), {}, bins, {file, 0.25});
  ASSERT_TRUE(second.resume_or_prepare());
  EXPECT_EQ(second.session_start_strain(), stopped_at);
  EXPECT_TRUE(second.shear());
  EXPECT_TRUE(second.series() == whole_run());
  second.remove_checkpoint();
}

// Asked at every record, false every time: the run is the plain one.
TEST(ShearRunner, AStopNeverRequestedChangesNothing)
{
  ShearRunner   run(tiny_cell(1.0), {}, bins, {});
  ShearObserver observer;
  int           asked     = 0;
  observer.stop_requested = [&] {
    ++asked;
    return false;
  };
  run.resume_or_prepare();
  EXPECT_TRUE(run.shear(observer));
  EXPECT_EQ(std::size_t(asked) + 1, run.series().size()); // not after the last
  EXPECT_TRUE(run.series() == whole_run());
}

TEST(ShearRunner, CallerStateTravelsWithTheCheckpoint)
{
  const auto          file = scratch("extra.checkpoint");
  std::vector<double> saved{0.0, 0.25}, restored;
  {
    ShearRunner run(tiny_cell(0.3),
                    {},
                    bins,
                    {file, 0.25},
                    {[&](std::ostream &out) { dem::binary::write(out, saved); },
                     {}});
    run.resume_or_prepare();
    run.shear();
  }
  ShearRunner again(
    tiny_cell(1.0), {}, bins, {file, 0.25}, {{}, [&](std::istream &in) {
                                               dem::binary::read(in, restored);
                                             }});
  ASSERT_TRUE(again.resume_or_prepare());
  EXPECT_EQ(restored, saved);
}

TEST(ShearRunner, ACheckpointIsIgnoredWhenNotResumingAndRefusedForAnotherCell)
{
  const auto file = scratch("other.checkpoint");
  {
    ShearRunner run(tiny_cell(0.3), {}, bins, {file, 0.25});
    run.resume_or_prepare();
    run.shear();
  }
  ShearRunner fresh(tiny_cell(0.3), {}, bins, {file, 0.25, false});
  EXPECT_FALSE(fresh.resume_or_prepare());

  auto other = tiny_cell(0.3);
  other.seed = 4;
  ShearRunner wrong(other, {}, bins, {file, 0.25});
  try
    {
      wrong.resume_or_prepare();
      FAIL() << "a checkpoint of another cell was accepted";
    }
  catch (const OutputError &e)
    {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos)
        << e.what();
      EXPECT_NE(std::string(e.what()).find("another cell"), std::string::npos)
        << e.what();
    }
}

TEST(ShearRunner, ReadsTheShearVerbsFormerCheckpointLayout)
{
  // `cohflow shear` wrote "cohflow shear checkpoint v1": the cell, the
  // records, then its snapshot times, at a record boundary.
  const auto          file = scratch("legacy.checkpoint");
  std::vector<double> times{0.0}, restored;
  {
    const auto     p = tiny_cell(1.0);
    dem::ShearCell cell(p);
    ShearRecorder  recorder(ShearRecorder::settings_for(cell, {}, bins),
                           p.record_interval);
    cell.prepare();
    recorder.start(cell);
    while (recorder.series().size() < 10)
      {
        cell.advance();
        recorder.after_step(cell, cell.snapshot());
      }
    std::ofstream out(file, std::ios::binary);
    dem::binary::write_tag(out, "cohflow shear checkpoint v1");
    cell.save_state(out);
    recorder.save(out);
    dem::binary::write(out, times);
  }
  ShearRunner run(
    tiny_cell(1.0), {}, bins, {file, 0.25}, {{}, [&](std::istream &in) {
                                               dem::binary::read(in, restored);
                                             }});
  ASSERT_TRUE(run.resume_or_prepare());
  EXPECT_EQ(restored, times);
  run.shear();
  EXPECT_TRUE(run.series() == whole_run());
}

TEST(ShearRunner, MeasuredAdhesionIndexIsTheRatioOfTimeAverages)
{
  ShearRunner run(tiny_cell(1.0), {}, bins, {});
  run.resume_or_prepare();
  run.shear();
  SummaryRules rules;
  rules.transient_strain = 0.3;
  rules.min_records      = 8;
  const ShearSummary s   = run.summary(rules);
  const double       p   = s["p"].mean;
  // eta = fc / (<p> d) = pi chi / <p> (dem::adhesion_index), which with
  // chi = eta_nominal sigma_n / pi is eta_nominal sigma_n / <p>.
  EXPECT_NEAR(s["adhesion_index"].mean * p, 5.0, 1e-12);
  EXPECT_NEAR(s["adhesion_index"].standard_error / s["adhesion_index"].mean,
              s["p"].standard_error / p,
              1e-12);
  // The mean of the per-record ratios is larger (Jensen: 1/p is convex),
  // which is why it is not the measured value.
  const ShearSummary plain = summarize(run.series(), rules);
  EXPECT_GT(plain["adhesion_index"].mean, s["adhesion_index"].mean);
}
