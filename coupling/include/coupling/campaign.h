#pragma once

// A calibration campaign: shear cells over a grid of target (I, eta) and
// replicas, run on a std::thread pool (one cell per thread) and, under MPI,
// as a task farm over ranks with rank 0 gathering the results. Every
// finished cell is merged into the rheology table and persisted at once
// (the caller's persist callback, an atomic rewrite), so an interrupted
// campaign resumes from its table and never recomputes a finished cell. A
// cell that throws is recorded as failed with its reason; the rest go on.
//
// A cell's result depends only on its task (targets and seed), never on
// which thread or rank ran it: a 2-rank campaign gives the table of a
// serial one.

#include <coupling/rheology_table.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// One cell to run.
  struct CellTask
  {
    CellKey       key;
    double        inertial_number = 0; ///< target
    double        adhesion_index  = 0; ///< target
    std::uint64_t seed            = 0;
  };

  /// Seed of a cell: base_seed + its index in (I, eta, replica) row-major
  /// order, so every cell has its own sample.
  std::uint64_t
  cell_seed(const RheologyTable &table, const CellKey &key);

  /// The cells of @p table's grid that are not in it yet: I descending,
  /// then eta ascending, then replica (the order they are handed out in).
  std::vector<CellTask>
  pending_cells(const RheologyTable &table);

  /// Runs one cell and returns its record. May throw: the campaign turns an
  /// exception into a failed record with the message as the reason.
  /// Called concurrently from several threads. The record's wall and CPU
  /// seconds are those of earlier sessions (a resumed cell; else 0): the
  /// campaign adds this call's.
  using CellRunner = std::function<RunRecord(const CellTask &)>;

  /// Thrown by a CellRunner whose cell stopped early because it was asked
  /// to (a signal), keeping its checkpoint: the cell is not recorded (it
  /// stays pending, to be resumed) and no more cells are handed out.
  class CellInterrupted : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// What the progress callback sees after each finished cell.
  struct CampaignProgress
  {
    std::size_t      done_total = 0; ///< cells in the table
    std::size_t      n_cells    = 0; ///< grid size
    std::size_t      done_now   = 0; ///< finished in this session
    double           elapsed    = 0; ///< seconds in this session
    double           eta        = 0; ///< seconds, estimated for the rest
    const RunRecord *last       = nullptr;
  };

  struct CampaignOptions
  {
    unsigned int threads = 1; ///< cells at once on this process
    /// Stop handing out cells after this many in this session (0: no
    /// limit); the campaign then ends cleanly and can be resumed.
    std::size_t max_cells = 0;
    /// Called on the gathering rank after each merged cell.
    std::function<void(const CampaignProgress &)> progress;
    /// Called on the gathering rank after each merged cell: persist the
    /// table (write_table, atomically).
    std::function<void(const RheologyTable &)> persist;
    /// Which of the table's pending cells to run (empty: all of them), on
    /// every rank alike: on-the-fly calibration runs only those a solve
    /// asked for.
    std::function<bool(const CellKey &)> wanted;
    /// Asked on the gathering rank before each cell is handed out: true
    /// hands out no more (the running cells end or stop on their own, see
    /// CellInterrupted). Empty: never.
    std::function<bool()> stop_requested;
  };

  struct CampaignReport
  {
    std::size_t ran         = 0; ///< cells run in this session
    std::size_t skipped     = 0; ///< already in the table when we started
    std::size_t failed      = 0; ///< of those run: status failed
    std::size_t pending     = 0; ///< wanted, still not run (max_cells, stop)
    std::size_t interrupted = 0; ///< of those handed out: CellInterrupted
    /// Of those handed out: not run for the environment's sake (WriteError,
    /// e.g. a full disk): not recorded, so that --resume retries them; the
    /// campaign hands out no more cells after the first.
    std::size_t environment_failures = 0;
    std::string environment_reason; ///< the first one's message
    double      seconds = 0;
  };

  /// Runs the pending cells of @p table. Serial or threaded when MPI is not
  /// initialized or has one rank. With several ranks every rank must call
  /// it with the same table and options; rank 0 farms the cells out,
  /// merges, persists and reports, the others only run cells (their
  /// @p table is left as it was). Returns the report on rank 0.
  CampaignReport
  run_campaign(RheologyTable         &table,
               const CellRunner      &runner,
               const CampaignOptions &options);
} // namespace cohflow::coupling
