#pragma once

// One gravity-driven DEM flow (dem/gravity_flow.h) run to a steady state
// and time-averaged into coarse-grained profiles, the way `cohflow
// dem-flow` and `cohflow verify` run it:
//
// 1. prepare (or resume from a checkpoint);
// 2. flow from rest, recording the grains' mean velocity and kinetic
//    energy every record interval, until the steady-state rule holds: the
//    means of both over the last two windows of `steady_window` differ by
//    less than `steady_tolerance` of the later one (a layer at rest,
//    kinetic energy per grain below 1e-10 m g d, is steady: arrested);
// 3. average the coarse-grained profiles (coupling/coarse_graining.h) over
//    `averaging_time`, one snapshot per record;
// 4. stop, or stop unsteady after `max_flow_time`.
//
// Checkpoints are written at record boundaries only, so a resumed run takes
// the uninterrupted run's steps, records and averages bit for bit.

#include <coupling/coarse_graining.h>
#include <coupling/shear_runner.h>
#include <dem/gravity_flow.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// How a gravity flow is run and averaged (times in t0 = sqrt(d/g)).
  struct GravityFlowRunSettings
  {
    double record_interval     = 0.5;
    double steady_window       = 20;
    double steady_tolerance    = 0.02;
    double averaging_time      = 100;
    double max_flow_time       = 2000; ///< before steady, then unsteady
    double checkpoint_interval = 20;   ///< 0: none
    /// The profiles' kernel, width and blocking; their y range is set from
    /// the cell (base - 1 to the top + 2) when averaging starts, their
    /// points `point_spacing` apart.
    CoarseGrainingSettings coarse_graining;
    double                 point_spacing = 0.25;

    /// Throws std::invalid_argument naming the first inconsistent field.
    void
    validate() const;
  };

  /// One record of the flow's time series.
  struct GravityFlowRecord
  {
    double time           = 0; ///< flow time
    double mean_velocity  = 0; ///< mass-weighted, grains
    double kinetic_energy = 0; ///< per grain, in m g d
    double top_surface    = 0; ///< plane: highest grain top; chute: wall
    double mean_sweeps    = 0; ///< NLGS sweeps per step since last record
  };

  enum class GravityFlowStatus : unsigned int
  {
    flowing   = 0, ///< not steady yet
    averaging = 1, ///< steady, averaging
    done      = 2, ///< averaged over averaging_time
    unsteady  = 3  ///< not steady by max_flow_time
  };

  /// "flowing", "averaging", "steady, averaged", "not steady".
  std::string
  status_name(GravityFlowStatus status);

  struct GravityFlowObserver
  {
    std::function<void()> after_step;
    /// After every record, before the checkpoint it may trigger.
    std::function<void()> after_record;
    /// Asked after every record and its checkpoint: true stops there.
    std::function<bool()> stop_requested;
  };

  class GravityFlowRunner
  {
  public:
    GravityFlowRunner(const dem::GravityFlowParameters &parameters,
                      const GravityFlowRunSettings     &settings,
                      CheckpointPolicy                  checkpoint);

    /// Continues from the checkpoint if there is one (and the policy says
    /// resume) and returns true; else prepares the cell. Throws
    /// OutputError for a checkpoint of another run or a corrupt one.
    bool
    resume_or_prepare(
      const std::function<void(const dem::GravityFlowCell &)> &progress = {});

    /// Runs until done or unsteady (true), or until stop_requested() (false).
    bool
    run(const GravityFlowObserver &observer = {});

    GravityFlowStatus
    status() const
    {
      return status_;
    }
    /// Flow time at which the steady-state rule held (NaN before).
    double
    steady_time() const
    {
      return steady_time_;
    }
    /// The time-averaged profiles (valid once averaging started).
    CoarseGrainedProfile
    profile() const;
    /// Snapshots averaged so far.
    std::size_t
    n_averaged() const
    {
      return averager_ ? averager_->n_snapshots() : 0;
    }
    const std::vector<GravityFlowRecord> &
    series() const
    {
      return series_;
    }
    const dem::GravityFlowCell &
    cell() const
    {
      return cell_;
    }
    const GravityFlowRunSettings &
    settings() const
    {
      return settings_;
    }
    /// Flow time this run is expected to reach (for an ETA): steady time
    /// plus the averaging time once steady; the cap before.
    double
    expected_end_time() const;

    /// Wall and CPU seconds, earlier sessions (to their last checkpoint)
    /// included.
    double
    wall_seconds() const;
    double
    cpu_seconds() const;
    /// Wall seconds of this session only (for an ETA).
    double
    session_wall_seconds() const;
    /// Flow time at the start of this session.
    double
    session_start_time() const
    {
      return start_time_;
    }

    void
    remove_checkpoint() const;

  private:
    dem::GravityFlowParameters     parameters_;
    GravityFlowRunSettings         settings_;
    dem::GravityFlowCell           cell_;
    CheckpointPolicy               checkpoint_;
    std::optional<ProfileAverager> averager_;
    std::vector<GravityFlowRecord> series_;
    GravityFlowStatus              status_ = GravityFlowStatus::flowing;
    double        steady_time_ = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t n_records_   = 0;
    std::uint64_t sweeps_since_record_ = 0, steps_since_record_ = 0;
    double        next_checkpoint_ = 0;
    double        start_time_      = 0;
    double        earlier_wall_ = 0, earlier_cpu_ = 0;
    std::chrono::steady_clock::time_point session_start_;
    double                                session_cpu_start_ = 0;

    void
    record();
    bool
    steady_rule_holds() const;
    void
    start_averaging();
    bool
    load_checkpoint();
    void
    save_checkpoint() const;
  };
} // namespace cohflow::coupling
