#pragma once

// What a shear run records, step by step: call after_step() after every
// ShearCell::advance(). It accumulates the stress of every step (a record's
// stress is the mean over its interval) and the NLGS statistics, and
// appends a record to the time series each time the strain passes a
// multiple of the record interval. Shared by `cohflow shear` and the tests,
// so that both measure the same way.

#include <coupling/shear_run.h>
#include <dem/measurements.h>
#include <dem/shear_cell.h>

#include <iosfwd>

namespace cohflow::coupling
{
  class ShearRecorder
  {
  public:
    /// Measurement settings for @p cell: its chi, unit diameter, density
    /// and sigma_n (the cell's units), @p n_profile_bins bins.
    static dem::MeasurementSettings
    settings_for(const dem::ShearCell    &cell,
                 dem::MeasurementSettings base,
                 std::size_t              n_profile_bins);

    ShearRecorder(const dem::MeasurementSettings &settings,
                  double                          record_interval);

    /// Call once before the first step of a session (after prepare() or
    /// after loading a checkpoint) to start the NLGS interval.
    void
    start(const dem::ShearCell &cell);

    /// Accumulates the step just taken; returns true when it completed a
    /// record (then series().size() has grown by one).
    bool
    after_step(const dem::ShearCell &cell, const dem::Snapshot &snapshot);

    const ShearTimeSeries &
    series() const
    {
      return records;
    }

    /// Records and state at a record boundary (the stress and NLGS
    /// accumulators are empty there, so they need not be saved).
    void
    save(std::ostream &out) const;

    void
    load(std::istream &in);

  private:
    void
    take_record(const dem::ShearCell &cell, const dem::Snapshot &snapshot);

    dem::MeasurementSettings settings;
    double                   interval;
    ShearTimeSeries          records;
    dem::StressAverage       stress;
    dem::IntervalNetwork     network; ///< the interval's Z and floating
    // NLGS totals at the start of the interval, and its extremes.
    std::uint64_t steps0 = 0, sweeps0 = 0, failures0 = 0;
    unsigned int  max_sweeps  = 0;
    double        worst_error = 0;
  };
} // namespace cohflow::coupling
