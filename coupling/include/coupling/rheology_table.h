#pragma once

// The rheology table a calibration campaign produces (format in
// docs/rheology_table.md). Its source of truth is the append-only list of
// individual runs (one per finished shear cell); the per-point fields on the
// (I, eta) grid are aggregated from them, and c/p is derived from the fitted
// mu(I) (see fits.h). Files are HDF5, tagged with a format name and version
// so that foreign or damaged files are refused, and always written
// atomically.

#include <coupling/hdf5.h>
#include <coupling/material.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// A table could not be read (missing, foreign, corrupt, truncated file)
  /// or is inconsistent; what() names the file.
  class TableError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Outcome of one cell, and of a grid point (the worst of its replicas,
  /// in this order of increasing severity).
  enum class CellStatus : int
  {
    ok            = 0,
    not_converged = 1, ///< steady state / blocked errors / NLGS not converged
    shear_band    = 2, ///< the mean velocity profile is not linear
    failed        = 3, ///< the run threw (reason recorded)
    not_run       = 4
  };

  std::string
  to_string(CellStatus status);

  /// Throws TableError for an integer that is no CellStatus.
  CellStatus
  status_from_int(int value);

  /// Mean, standard deviation over the steady records and standard error
  /// of the mean. NaN when unknown.
  struct Estimate
  {
    double mean           = std::numeric_limits<double>::quiet_NaN();
    double std            = std::numeric_limits<double>::quiet_NaN();
    double standard_error = std::numeric_limits<double>::quiet_NaN();

    bool
    operator==(const Estimate &o) const;
  };

  /// The quantities a run measures, by their shear-summary names: q/p (the
  /// ratio of the time-averaged q and p), p, nu, Z, a_c, floating fraction,
  /// and the measured I (velocity-profile slope) and eta (with measured p).
  const std::vector<std::string> &
  measured_quantities();

  /// The per-point fields of the table: measured_quantities() plus c_over_p.
  const std::vector<std::string> &
  table_fields();

  /// Where a cell sits in the campaign grid.
  struct CellKey
  {
    std::size_t i_index   = 0; ///< into the I axis
    std::size_t eta_index = 0; ///< into the eta axis
    std::size_t replica   = 0;

    bool
    operator<(const CellKey &o) const;
    bool
    operator==(const CellKey &o) const;
  };

  /// "cell_i003_eta001_r000": the cell's name in the table and on disk.
  std::string
  cell_name(const CellKey &key);

  /// One finished shear cell.
  struct RunRecord
  {
    CellKey       key;
    double        target_inertial_number = 0;
    double        target_adhesion_index  = 0;
    std::uint64_t seed                   = 0;
    CellStatus    status                 = CellStatus::failed;
    std::string   reason; ///< why not ok (empty when ok)
    double        wall_seconds   = 0;
    double        cpu_seconds    = 0; ///< of the thread that ran it
    std::size_t   steady_records = 0;
    /// measured_quantities() that were obtained (none for a failed run).
    std::map<std::string, Estimate> values;

    bool
    has_values() const
    {
      return !values.empty();
    }

    /// Equal results (wall and CPU times, which no two runs share, are
    /// ignored).
    bool
    same_result(const RunRecord &o) const;
  };

  /// Fitted closed-form parameters (see fits.h), stored by name.
  struct FittedParameter
  {
    std::string name;
    double      value = 0;
    double      error = 0; ///< 1 sigma
  };

  struct FitSummary
  {
    std::string                  name; ///< e.g. "mu_of_I"
    bool                         ok = false;
    std::string                  message;
    std::vector<FittedParameter> parameters;
    double                       reduced_chi_squared = 0;
    std::size_t                  n_points            = 0;
  };

  /// What produced the table.
  struct Provenance
  {
    std::string   campaign_parameters; ///< the full parameter text
    std::string   code_version;
    std::string   git_revision;
    std::string   created; ///< ISO 8601 UTC
    std::string   modified;
    std::uint64_t base_seed = 0;
    /// The grains and adhesion law of every cell (group /material); absent
    /// in tables written before it was recorded (their campaign parameters
    /// still say it) and in tables not measured by DEM.
    std::optional<GrainMaterial> material;
  };

  /// Aggregate of a grid point over its replicas that have values.
  struct PointValues
  {
    CellStatus                      status          = CellStatus::not_run;
    std::size_t                     n_replicas_used = 0;
    std::size_t                     n_samples       = 0; ///< steady records
    std::map<std::string, Estimate> fields;
  };

  class RheologyTable
  {
  public:
    RheologyTable() = default;

    /// Throws std::invalid_argument for an empty or non-increasing axis or
    /// zero replicas.
    RheologyTable(std::vector<double> inertial_numbers,
                  std::vector<double> adhesion_indices,
                  std::size_t         replicas);

    const std::vector<double> &
    inertial_numbers() const
    {
      return i_axis;
    }
    const std::vector<double> &
    adhesion_indices() const
    {
      return eta_axis;
    }
    std::size_t
    n_replicas() const
    {
      return replicas;
    }
    std::size_t
    n_cells() const
    {
      return i_axis.size() * eta_axis.size() * replicas;
    }

    Provenance provenance;

    /// Appends a finished cell. Throws std::invalid_argument for a key
    /// outside the grid or a cell already recorded (nothing is replaced).
    void
    add_run(const RunRecord &run);

    bool
    has_run(const CellKey &key) const;

    /// In the order they were added.
    const std::vector<RunRecord> &
    runs() const
    {
      return run_list;
    }

    /// Aggregate over replicas: mean of the replica means, the standard
    /// error sqrt(sum se^2)/n (independent samples), the mean std. c/p is
    /// taken from the derived values (set_cohesion), NaN before.
    PointValues
    point(std::size_t i_index, std::size_t eta_index) const;

    /// c/p per point (row-major over I then eta), from the fits.
    void
    set_cohesion(std::vector<Estimate> values);

    const std::vector<Estimate> &
    cohesion() const
    {
      return cohesion_values;
    }

    void
    set_fits(std::vector<FitSummary> fits)
    {
      fit_list = std::move(fits);
    }

    const std::vector<FitSummary> &
    fits() const
    {
      return fit_list;
    }

    /// The fit of this name, if present.
    std::optional<FitSummary>
    fit(const std::string &name) const;

    /// Same grid, runs (by key, results only) and c/p.
    bool
    same_results(const RheologyTable &o) const;

  private:
    std::vector<double>     i_axis, eta_axis;
    std::size_t             replicas = 1;
    std::vector<RunRecord>  run_list;
    std::vector<Estimate>   cohesion_values;
    std::vector<FitSummary> fit_list;
  };

  /// The cells of @p table at its I nodes @p i_keep and eta nodes
  /// @p eta_keep (increasing indices into its axes), on the smaller grid,
  /// with its provenance but without fits or c/p (calibrate() it again):
  /// what a calibration with fewer cells would have measured. Throws
  /// std::invalid_argument for an index outside an axis or out of order.
  RheologyTable
  sub_table(const RheologyTable            &table,
            const std::vector<std::size_t> &i_keep,
            const std::vector<std::size_t> &eta_keep);

  /// Every @p k-th of @p n nodes from the first, the last always kept (so
  /// that the sub-table covers the same range).
  std::vector<std::size_t>
  every_kth_node(std::size_t n, std::size_t k);

  /// CPU seconds of every cell of @p table (of the threads that ran them).
  double
  total_cpu_seconds(const RheologyTable &table);

  /// Format tag of the file ("format" root attribute) and its version.
  inline constexpr const char *table_format         = "cohflow rheology table";
  inline constexpr long long   table_format_version = 3;

  /// Writes @p table to @p path atomically (temporary file, then rename);
  /// sets provenance.modified to now.
  void
  write_table(const std::filesystem::path &path, const RheologyTable &table);

  /// Tables written before cohflow wrote HDF5's checksummed format: HDF5
  /// decodes their metadata unchecked, and a damaged one can crash it.
  enum class FormatWithoutChecksums
  {
    refuse, ///< with a message saying how to upgrade it
    read    ///< `cohflow table upgrade` only: the user vouches for the file
  };

  /// Reads a table. Throws TableError naming the file for a missing,
  /// non-HDF5, truncated or foreign file, or one with missing pieces.
  RheologyTable
  read_table(
    const std::filesystem::path &path,
    FormatWithoutChecksums       old_format = FormatWithoutChecksums::refuse);

  /// One line per grid point: targets, status, counts, then mean, std and
  /// standard error of every table field.
  std::string
  table_csv(const RheologyTable &table);

  /// A human-readable summary (`cohflow table info`).
  std::string
  table_info(const RheologyTable &table);

  /// Current UTC time, ISO 8601.
  std::string
  utc_now();
} // namespace cohflow::coupling
