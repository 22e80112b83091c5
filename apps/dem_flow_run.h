#pragma once

// One gravity-driven DEM flow run with its files, as `cohflow dem-flow`
// and the DEM half of `cohflow verify` run it: prepare or resume, flow to
// the steady state, average, write summary.json, profile.csv, series.csv,
// run.log, ParaView snapshots and the pictures into one directory.

#include <coupling/gravity_flow_output.h>
#include <coupling/gravity_flow_runner.h>
#include <coupling/timing.h>

#include <filesystem>
#include <string>

#include "dem_flow_parameters.h"

namespace cohflow::apps
{
  class DemFlowRun
  {
  public:
    /// @p directory exists and is this run's (locked by the caller);
    /// @p resume: continue from its checkpoint if there is one.
    DemFlowRun(const DemFlowParameters     &parameters,
               const std::filesystem::path &directory,
               bool                         resume,
               bool                         quiet);

    /// Runs to the end and writes the results (true), or stops at a record
    /// boundary on a signal with a checkpoint (false).
    bool
    execute(const std::string &parameters_text);

    const coupling::GravityFlowSummary &
    summary() const
    {
      return summary_;
    }
    /// The averaged profile, z above the base.
    const coupling::CoarseGrainedProfile &
    profile() const
    {
      return profile_;
    }
    const coupling::GravityFlowRunner &
    runner() const
    {
      return run;
    }

  private:
    const DemFlowParameters       &parameters;
    std::filesystem::path          directory;
    bool                           quiet;
    bool                           resume;
    coupling::GravityFlowRunner    run;
    coupling::GravityFlowSummary   summary_;
    coupling::CoarseGrainedProfile profile_;
    std::vector<double>            snapshot_times;
    coupling::Clock::time_point    last_progress = coupling::Clock::now();

    void
    start();
    void
    report_progress();
    void
    take_snapshot();
    void
    finish(const std::string &parameters_text);
    std::string
    write_pictures() const;
  };
} // namespace cohflow::apps
