#pragma once

// The record-by-record history of a plane-shear run and its steady-state
// summary. Rules (also in docs/shear.md):
// - the steady window starts after a stated transient strain and after the
//   MSER-5 truncation of the q/p and packing-fraction series;
// - q/p is the ratio of the time-averaged q and p (a ratio of means, with a
//   delta-method blocked error); the mean of per-record ratios and q/p of
//   the time-averaged stress tensor are reported beside it;
// - the shear band test runs on the time-averaged velocity profile.

#include <dem/measurements.h>
#include <dem/statistics.h>

#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace cohflow::coupling
{
  using NamedValues = std::vector<std::pair<std::string, double>>;

  /// The standard columns of one record: time, strain, the stress tensor,
  /// p, q, q/p, packing fraction, Z and floating fraction (of the snapshot
  /// and, "_interval", of the record interval's network), a_c, theta_c, the
  /// measured shear rate, I and eta, the profile fit's R^2, the gap height
  /// and the control volume.
  NamedValues
  record_columns(double strain, const dem::CellMeasurement &m);

  class ShearTimeSeries
  {
  public:
    /// Appends one record: @p values (the columns; their names and order
    /// are fixed by the first record) and the velocity profile of @p m.
    void
    append(const NamedValues &values, const dem::CellMeasurement &m);

    std::size_t
    size() const
    {
      return n_records;
    }

    const std::vector<std::string> &
    names() const
    {
      return column_names;
    }

    bool
    has(const std::string &name) const;

    /// Throws std::out_of_range for an unknown column.
    const std::vector<double> &
    column(const std::string &name) const;

    std::size_t
    n_bins() const
    {
      return bins;
    }

    /// Row-major n_records x n_bins arrays of the profile: bin centres,
    /// area-weighted v_x and the solid area per bin.
    const std::vector<double> &
    profile_y() const
    {
      return y;
    }

    const std::vector<double> &
    profile_vx() const
    {
      return vx;
    }

    const std::vector<double> &
    profile_weight() const
    {
      return weight;
    }

    /// Restores a series exactly (doubles as bytes) for --resume.
    void
    save(std::ostream &out) const;

    void
    load(std::istream &in);

    /// Builds a series from stored arrays (the HDF5 reader).
    static ShearTimeSeries
    from_arrays(std::vector<std::string>         names,
                std::vector<std::vector<double>> columns,
                std::size_t                      n_bins,
                std::vector<double>              profile_y,
                std::vector<double>              profile_vx,
                std::vector<double>              profile_weight);

    bool
    operator==(const ShearTimeSeries &other) const;

  private:
    std::size_t                      n_records = 0;
    std::size_t                      bins      = 0;
    std::vector<std::string>         column_names;
    std::vector<std::vector<double>> columns;
    std::vector<double>              y, vx, weight;
  };

  struct SummaryRules
  {
    double        transient_strain = 1.0;
    std::size_t   min_records      = 32;
    dem::BandRule band;
  };

  struct QuantitySummary
  {
    std::string           name;
    dem::SeriesStatistics stats;
  };

  struct ShearSummary
  {
    dem::SteadyWindow steady;
    double            steady_strain_start = 0;
    /// Every column but time and strain, in column order; q_over_p is the
    /// ratio of means.
    std::vector<QuantitySummary> quantities;
    double                       q_over_p_mean_of_ratios = 0;
    double                       q_over_p_of_mean_stress = 0;

    dem::VelocityProfile profile; ///< time-averaged over the steady window
    dem::Band            control_volume; ///< its time average
    dem::LinearFit       profile_fit;
    dem::BandCheck       band;
    /// The blocked errors of q/p, p, nu, Z, a_c and the shear rate all
    /// passed their test.
    bool errors_converged = false;
    /// Sum of the nlgs_steps_not_converged column over the steady window
    /// (0 if the column is absent).
    std::uint64_t nlgs_steps_not_converged = 0;

    /// Throws std::out_of_range for an unknown quantity.
    const dem::SeriesStatistics &
    operator[](const std::string &name) const;

    /// Human-readable warnings: steady state not reached, shear band,
    /// errors not converged, NLGS non-convergence. Empty when all is well.
    std::vector<std::string>
    warnings() const;
  };

  /// Steady-state statistics of @p series. Throws std::invalid_argument
  /// for a series without the standard columns or without records.
  ShearSummary
  summarize(const ShearTimeSeries &series, const SummaryRules &rules);
} // namespace cohflow::coupling
