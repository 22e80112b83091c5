#pragma once

// A calibration campaign's cell: the contact-dynamics shear cell of one
// task, run through the ShearRunner (as `cohflow shear` runs it) and
// turned into the table's run record. The task farm (campaign.h) calls it
// through a CellRunner.

#include <coupling/campaign.h>
#include <coupling/shear_run.h>
#include <dem/measurements.h>
#include <dem/shear_cell.h>

#include <filesystem>
#include <functional>

namespace cohflow::coupling
{
  /// Everything a real DEM cell needs besides its task.
  struct ShearCellSetup
  {
    dem::ShearCellParameters cell; ///< I, eta and seed are set per task
    dem::MeasurementSettings settings;
    std::size_t              profile_bins = 0; ///< 0: one per diameter
    SummaryRules             rules;
    /// Gap height estimated for the profile binning (when profile_bins = 0).
    double estimated_height = 20;
    /// Where a running cell keeps its checkpoint (empty: none). A cell
    /// that finds one continues from it, bit-identical to an uninterrupted
    /// run, so a campaign killed mid-cell loses at most one interval.
    std::filesystem::path checkpoint_directory;
    double                checkpoint_interval = 1; ///< strain; 0: none
    /// Called after every record of a running cell, from its thread, with
    /// the strain reached (progress lines); may be empty.
    std::function<void(const CellTask &, double strain)> on_record;
    /// Asked after every record of a running cell, from its thread: true
    /// stops the cell there with a checkpoint and run_shear_cell() throws
    /// CellInterrupted. Empty: never.
    std::function<bool()> stop_requested;
  };

  /// The checkpoint file of @p key's cell (empty if @p setup keeps none).
  std::filesystem::path
  cell_checkpoint_file(const ShearCellSetup &setup, const CellKey &key);

  /// Runs the contact-dynamics shear cell of @p task (from its checkpoint,
  /// if setup keeps checkpoints and one is there): prepare, shear for
  /// cell.shear_strain with a record every record_interval (stress averaged
  /// over the interval's steps), summarize. Status: shear band if the mean
  /// profile is banded; not converged if the steady state was not reached,
  /// a blocked error did not converge or NLGS steps failed (the summary's
  /// warnings are the reason); ok otherwise. Measured as `cohflow shear`
  /// measures (ShearRunner).
  RunRecord
  run_shear_cell(const ShearCellSetup &setup, const CellTask &task);
} // namespace cohflow::coupling
