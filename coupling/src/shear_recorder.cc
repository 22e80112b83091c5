#include <coupling/shear_recorder.h>

#include <algorithm>

namespace cohflow::coupling
{
  dem::MeasurementSettings
  ShearRecorder::settings_for(const dem::ShearCell    &cell,
                              dem::MeasurementSettings base,
                              std::size_t              n_profile_bins)
  {
    base.chi            = cell.chi();
    base.mean_diameter  = 1; // the cell's units: d, sigma_n, rho
    base.density        = 1;
    base.normal_stress  = 1;
    base.n_profile_bins = n_profile_bins;
    return base;
  }

  ShearRecorder::ShearRecorder(const dem::MeasurementSettings &settings,
                               double                          record_interval)
    : settings(settings)
    , interval(record_interval)
    , stress(settings.wall_exclusion)
  {}

  void
  ShearRecorder::start(const dem::ShearCell &cell)
  {
    const auto &total = cell.summary();
    steps0            = total.steps;
    sweeps0           = total.total_sweeps;
    failures0         = total.steps_not_converged;
    max_sweeps        = 0;
    worst_error       = 0;
    stress.reset();
  }

  bool
  ShearRecorder::after_step(const dem::ShearCell &cell,
                            const dem::Snapshot  &snapshot)
  {
    const auto &step = cell.last_step();
    max_sweeps       = std::max(max_sweeps, step.sweeps);
    worst_error      = std::max(worst_error, step.max_residual);
    stress.add(snapshot);
    if (cell.strain() < (records.size() + 1) * interval)
      return false;
    take_record(cell, snapshot);
    start(cell);
    return true;
  }

  void
  ShearRecorder::take_record(const dem::ShearCell &cell,
                             const dem::Snapshot  &snapshot)
  {
    const dem::CellMeasurement m =
      dem::measure(snapshot, settings, stress.mean());
    NamedValues  values = record_columns(cell.strain(), m);
    const auto  &total  = cell.summary();
    const double steps  = double(total.steps - steps0);
    values.insert(values.end(),
                  {{"p_instant", dem::invariants(m.instant_stress).p},
                   {"nominal_inertial_number", cell.nominal_inertial_number()},
                   {"bulk_packing_fraction", cell.bulk_packing_fraction()},
                   {"max_overlap", cell.max_overlap()},
                   {"nlgs_steps", steps},
                   {"nlgs_mean_sweeps",
                    steps > 0 ? (total.total_sweeps - sweeps0) / steps : 0.0},
                   {"nlgs_max_sweeps", double(max_sweeps)},
                   {"nlgs_worst_max_residual", worst_error},
                   {"nlgs_steps_not_converged",
                    double(total.steps_not_converged - failures0)}});
    records.append(values, m);
  }

  void
  ShearRecorder::save(std::ostream &out) const
  {
    records.save(out);
  }

  void
  ShearRecorder::load(std::istream &in)
  {
    records.load(in);
  }
} // namespace cohflow::coupling
