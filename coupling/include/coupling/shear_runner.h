#pragma once

// One plane-shear run, the way every verb runs it: prepare the sample (or
// resume from a checkpoint), shear it to the target strain recording the
// measurements of dem/measurements.h every record interval, checkpoint at
// record boundaries, summarize. `cohflow shear`, a calibration campaign's
// cells and whatever runs shear cells next all go through this class, so
// a quantity is measured and summarized in one place.
//
// A checkpoint is written only at a record boundary (the recorder's
// accumulators are empty there), so a resumed run takes the uninterrupted
// run's steps and records bit for bit.

#include <coupling/shear_recorder.h>
#include <coupling/shear_run.h>
#include <dem/measurements.h>
#include <dem/shear_cell.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace cohflow::coupling
{
  /// Where and how often a run keeps its checkpoint. An empty file or an
  /// interval <= 0 keeps none.
  struct CheckpointPolicy
  {
    std::filesystem::path file;
    double                interval = 0; ///< in shear strain
    /// Continue from a checkpoint found in @p file; false: start afresh
    /// (and overwrite it at the first checkpoint).
    bool resume = true;
  };

  /// The caller's own state saved with a checkpoint (e.g. the snapshot
  /// times of `cohflow shear`): written after the run's state, read back
  /// on resume. Both empty: nothing of the caller's.
  struct CheckpointExtra
  {
    std::function<void(std::ostream &)> save;
    std::function<void(std::istream &)> load;
  };

  /// What the caller sees while the run shears; either may be empty.
  struct ShearObserver
  {
    /// After every step, with that step's snapshot.
    std::function<void(const dem::Snapshot &)> after_step;
    /// After every record, before the checkpoint it may trigger (so that
    /// what it changes is in that checkpoint).
    std::function<void()> after_record;
    /// After every record and its checkpoint: true stops the run at this
    /// record boundary, with a checkpoint (if the policy keeps any) from
    /// which a resumed run continues bit for bit. Asked only there, so a
    /// run that is never stopped takes exactly the same steps.
    std::function<bool()> stop_requested;
  };

  /// One bin per mean diameter of the expected gap unless @p bins > 0.
  std::size_t
  profile_bins_for(std::size_t bins, double estimated_height);

  /// The measured adhesion index of a steady window: eta = fc / (<p> d)
  /// with the time-averaged p (as q/p is a ratio of time averages); the
  /// mean of the per-record fc / (p_t d) would be biased high by the
  /// record-to-record swings of p (Jensen; +100 % in an 80-disk cell).
  /// Its errors by the delta method. Replaces the "adhesion_index"
  /// quantity of @p summary; @p chi is the cell's adhesion line energy.
  void
  use_measured_adhesion_index(ShearSummary &summary, double chi);

  class ShearRunner
  {
  public:
    ShearRunner(const dem::ShearCellParameters &parameters,
                const dem::MeasurementSettings &base_settings,
                std::size_t                     profile_bins,
                CheckpointPolicy                checkpoint,
                CheckpointExtra                 extra = {});

    /// Continues from the checkpoint if there is one (and the policy says
    /// resume) and returns true;
    /// else generates and compacts the sample (calling @p progress during
    /// the compaction) and returns false. Throws OutputError for a
    /// checkpoint of another run (seed, I or eta differ) or a corrupt one.
    bool
    resume_or_prepare(const dem::ShearCell::Observer &progress = {});

    /// Shears to the parameters' shear strain; true when it got there,
    /// false when the observer's stop_requested() stopped it first.
    bool
    shear(const ShearObserver &observer = {});

    /// The steady-state summary, with the measured adhesion index of
    /// use_measured_adhesion_index().
    ShearSummary
    summary(const SummaryRules &rules) const;

    /// The run is finished: removes its checkpoint (a stale one must not
    /// be picked up by a later run).
    void
    remove_checkpoint() const;

    const dem::ShearCell &
    cell() const
    {
      return cell_;
    }

    const ShearTimeSeries &
    series() const
    {
      return recorder.series();
    }

    const dem::MeasurementSettings &
    settings() const
    {
      return settings_;
    }

    /// Strain at the start of this session (0, or where it resumed).
    double
    session_start_strain() const
    {
      return start_strain;
    }

    /// Wall and CPU (this thread's) seconds of earlier sessions, up to
    /// their last checkpoint; 0 for a fresh run.
    double
    earlier_wall_seconds() const
    {
      return earlier_wall;
    }

    double
    earlier_cpu_seconds() const
    {
      return earlier_cpu;
    }

    /// Wall and CPU seconds of this session so far.
    double
    session_wall_seconds() const;

    double
    session_cpu_seconds() const;

    /// Wall and CPU seconds of the shearing so far, every session's (the
    /// earlier ones up to their last checkpoint; not the preparation).
    double
    shear_wall_seconds() const
    {
      return earlier_wall + session_wall_seconds();
    }

    double
    shear_cpu_seconds() const
    {
      return earlier_cpu + session_cpu_seconds();
    }

  private:
    dem::ShearCellParameters parameters;
    dem::ShearCell           cell_;
    dem::MeasurementSettings settings_;
    ShearRecorder            recorder;
    CheckpointPolicy         checkpoint;
    CheckpointExtra          extra;
    double                   next_checkpoint = 0;
    double                   start_strain    = 0;
    double                   earlier_wall    = 0;
    double                   earlier_cpu     = 0;

    std::chrono::steady_clock::time_point session_start;
    double                                session_cpu_start = 0;

    bool
    keeps_checkpoints() const;

    bool
    load_checkpoint();

    void
    save_checkpoint() const;

    void
    start_session();
  };
} // namespace cohflow::coupling
