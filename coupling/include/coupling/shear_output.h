#pragma once

// Result files of a plane-shear run: the HDF5 file (time series, steady
// summary, provenance) and the JSON summary. Both are written atomically.
//
// HDF5 layout (format "cohflow shear run", version 1):
//   /                 attributes format, format_version, code_version,
//                     git_revision, build_type, parameters (the full
//                     parameter text), effects, created (UTC)
//   /nominal          one attribute per nominal value (I, eta, Np, ...)
//   /solver           one attribute per NLGS summary value
//   /time_series/<c>  one dataset per column (see record_columns())
//   /time_series/profile_{y,vx,weight}   n_records x n_bins
//   /summary          attributes steady_first_record, steady_records,
//                     steady_strain_start, steady_state_reached,
//                     shear_band, errors_converged,
//                     nlgs_steps_not_converged, q_over_p_mean_of_ratios,
//                     q_over_p_of_mean_stress, profile_r_squared,
//                     profile_slope_ratio, shear_rate_of_mean_profile
//   /summary/<q>      attributes mean, std, standard_error,
//                     error_converged, n
//   /summary/profile  datasets y, vx, weight (time-averaged profile)

#include <coupling/material.h>
#include <coupling/shear_run.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// What the run was asked to do and how the solver did.
  struct RunProvenance
  {
    std::string              parameters; ///< full parameter text
    NamedValues              nominal;    ///< e.g. I, eta, Np, wall speed
    NamedValues              solver;     ///< NLGS summary values
    std::vector<std::string> effects;    ///< the engine's active effects
    GrainMaterial            material;   ///< grains and adhesion law
  };

  inline constexpr const char *shear_run_format         = "cohflow shear run";
  inline constexpr long long   shear_run_format_version = 1;

  void
  write_shear_hdf5(const std::filesystem::path &path,
                   const ShearTimeSeries       &series,
                   const ShearSummary          &summary,
                   const RunProvenance         &provenance);

  /// The time series of a shear-run file; refuses files of another format.
  ShearTimeSeries
  read_shear_series(const std::filesystem::path &path);

  /// The JSON summary: nominal values, solver statistics, steady window,
  /// flags and warnings, every quantity's mean/std/standard error, and the
  /// mean profile's fit. Nothing machine- or time-dependent (no version,
  /// date or wall time), so that regression tests can compare it.
  std::string
  shear_summary_json(const ShearSummary  &summary,
                     const RunProvenance &provenance);
} // namespace cohflow::coupling
