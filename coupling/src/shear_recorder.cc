#include <coupling/shear_recorder.h>

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  namespace
  {
    /// What a record adds to record_columns(), in this order.
    constexpr const char *solver_columns[] = {"p_instant",
                                              "nominal_inertial_number",
                                              "bulk_packing_fraction",
                                              "max_overlap",
                                              "nlgs_steps",
                                              "nlgs_mean_sweeps",
                                              "nlgs_max_sweeps",
                                              "nlgs_worst_max_residual",
                                              "nlgs_steps_not_converged"};

    std::vector<std::string>
    recorder_columns()
    {
      std::vector<std::string> names;
      for (const auto &[name, value] :
           record_columns(0, dem::CellMeasurement()))
        names.push_back(name);
      names.insert(names.end(),
                   std::begin(solver_columns),
                   std::end(solver_columns));
      return names;
    }
  } // namespace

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
    network.reset();
  }

  bool
  ShearRecorder::after_step(const dem::ShearCell &cell,
                            const dem::Snapshot  &snapshot)
  {
    const auto &step = cell.last_step();
    max_sweeps       = std::max(max_sweeps, step.sweeps);
    worst_error      = std::max(worst_error, step.max_residual);
    stress.add(snapshot);
    network.add(snapshot);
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
    dem::CellMeasurement m  = dem::measure(snapshot, settings, stress.mean());
    m.interval_connectivity = network.connectivity(snapshot,
                                                   m.control_volume,
                                                   settings.force_threshold);
    NamedValues  values     = record_columns(cell.strain(), m);
    const auto  &total      = cell.summary();
    const double steps      = double(total.steps - steps0);
    const double solver_values[] = {
      dem::invariants(m.instant_stress).p,
      cell.nominal_inertial_number(),
      cell.bulk_packing_fraction(),
      cell.max_overlap(),
      steps,
      steps > 0 ? (total.total_sweeps - sweeps0) / steps : 0.0,
      double(max_sweeps),
      worst_error,
      double(total.steps_not_converged - failures0)};
    static_assert(std::size(solver_values) == std::size(solver_columns));
    for (std::size_t k = 0; k < std::size(solver_columns); ++k)
      values.emplace_back(solver_columns[k], solver_values[k]);
    records.append(values, m);
  }

  void
  ShearRecorder::save(std::ostream &out) const
  {
    records.save(out);
  }

  // Records of another build would fail at the first new record, after the
  // work of a record interval: refuse them at once, naming the difference.
  void
  ShearRecorder::load(std::istream &in)
  {
    records.load(in);
    const auto expected = recorder_columns();
    if (records.size() == 0 || records.names() == expected)
      return;
    std::string missing, extra;
    for (const auto &name : expected)
      if (!records.has(name))
        missing += (missing.empty() ? "" : ", ") + name;
    for (const auto &name : records.names())
      if (std::find(expected.begin(), expected.end(), name) == expected.end())
        extra += (extra.empty() ? "" : ", ") + name;
    throw std::runtime_error(
      "checkpoint: its records were written by a build with other columns" +
      (missing.empty() ? std::string() : " (missing: " + missing + ")") +
      (extra.empty() ? std::string() : " (not known here: " + extra + ")") +
      "; finish the run with that build or start it again");
  }
} // namespace cohflow::coupling
