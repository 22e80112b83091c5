#pragma once

// What a run cost, all its sessions together: `cost.json` beside a
// `cohflow shear` or `cohflow flow` result. It is the cost axis of the
// accuracy studies (`cohflow bench`), and kept out of summary.json so that
// the summaries stay comparable byte for byte between machines.

#include <filesystem>

namespace cohflow::coupling
{
  struct RunCost
  {
    /// CPU seconds of everything the run did (preparation included), on
    /// every rank and thread.
    double cpu_seconds = 0;
    /// Wall seconds, summed over sessions.
    double wall_seconds = 0;
    /// CPU seconds of the preparation alone (sample generation and
    /// compaction of a shear cell; 0 where there is none).
    double preparation_cpu_seconds = 0;
    /// CPU seconds of the DEM cells behind the run's rheology table (0
    /// for a closed-form law): what the calibration it stands on cost.
    double       calibration_cpu_seconds = 0;
    unsigned int ranks                   = 1;
  };

  /// Writes @p cost as JSON, atomically.
  void
  write_run_cost(const std::filesystem::path &file, const RunCost &cost);

  /// Reads a file write_run_cost() wrote; throws std::runtime_error naming
  /// the file when it is missing or lacks a field.
  RunCost
  read_run_cost(const std::filesystem::path &file);
} // namespace cohflow::coupling
