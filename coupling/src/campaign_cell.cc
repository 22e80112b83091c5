#include <coupling/campaign_cell.h>
#include <coupling/shear_runner.h>

#include <string>
#include <vector>

namespace cohflow::coupling
{
  namespace
  {
    std::string
    join(const std::vector<std::string> &lines)
    {
      std::string out;
      for (const auto &l : lines)
        out += (out.empty() ? "" : "; ") + l;
      return out;
    }

    CellStatus
    status_of(const ShearSummary &s)
    {
      if (s.band.shear_band)
        return CellStatus::shear_band;
      if (!s.steady.reached || !s.errors_converged ||
          s.nlgs_steps_not_converged > 0)
        return CellStatus::not_converged;
      return CellStatus::ok;
    }

    dem::ShearCellParameters
    cell_of(const ShearCellSetup &setup, const CellTask &task)
    {
      dem::ShearCellParameters p = setup.cell;
      p.inertial_number          = task.inertial_number;
      p.adhesion_index           = task.adhesion_index;
      p.seed                     = task.seed;
      return p;
    }
  } // namespace


  std::filesystem::path
  cell_checkpoint_file(const ShearCellSetup &setup, const CellKey &key)
  {
    if (setup.checkpoint_directory.empty() || !(setup.checkpoint_interval > 0))
      return {};
    return setup.checkpoint_directory / (cell_name(key) + ".checkpoint");
  }


  RunRecord
  run_shear_cell(const ShearCellSetup &setup, const CellTask &task)
  {
    ShearRunner run(
      cell_of(setup, task),
      setup.settings,
      profile_bins_for(setup.profile_bins, setup.estimated_height),
      {cell_checkpoint_file(setup, task.key), setup.checkpoint_interval});
    run.resume_or_prepare();
    ShearObserver observer;
    if (setup.on_record)
      observer.after_record = [&] {
        setup.on_record(task, run.cell().strain());
      };
    observer.stop_requested = setup.stop_requested;
    if (!run.shear(observer))
      throw CellInterrupted("stopped at strain " +
                            std::to_string(run.cell().strain()));
    const ShearSummary summary = run.summary(setup.rules);

    // The campaign adds this session's time to the earlier sessions'.
    RunRecord record;
    record.wall_seconds   = run.earlier_wall_seconds();
    record.cpu_seconds    = run.earlier_cpu_seconds();
    record.status         = status_of(summary);
    record.reason         = join(summary.warnings());
    record.steady_records = summary.steady.n;
    for (const auto &name : measured_quantities())
      {
        const auto &s       = summary[name];
        record.values[name] = {s.mean, s.std, s.standard_error};
      }
    run.remove_checkpoint();
    return record;
  }
} // namespace cohflow::coupling
