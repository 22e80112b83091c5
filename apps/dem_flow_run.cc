#include "dem_flow_run.h"

#include <coupling/curve_plot.h>
#include <coupling/output_directory.h>
#include <coupling/picture.h>
#include <coupling/vtu.h>

#include <unistd.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "interrupt.h"
#include "progress.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr const char *checkpoint_name = "checkpoint.bin";
    /// Boundary layers left out of the bulk averages, in d.
    constexpr double exclusion = 3;
  } // namespace

  DemFlowRun::DemFlowRun(const DemFlowParameters     &parameters,
                         const std::filesystem::path &directory,
                         bool                         resume,
                         bool                         quiet)
    : parameters(parameters)
    , directory(directory)
    , quiet(quiet)
    , resume(resume)
    , run(parameters.cell,
          parameters.run,
          {directory / checkpoint_name,
           parameters.run.checkpoint_interval,
           resume})
  {}

  bool
  DemFlowRun::execute(const std::string &parameters_text)
  {
    start();
    coupling::GravityFlowObserver observer;
    observer.after_step   = [this] { report_progress(); };
    observer.after_record = [this] {
      const double si = parameters.output.snapshot_interval;
      if (si > 0 && run.cell().flow_time() >= snapshot_times.size() * si)
        take_snapshot();
    };
    observer.stop_requested = [] { return stop_requested(); };
    const bool finished     = run.run(observer);
    if (!quiet)
      std::cout << std::endl;
    if (finished)
      finish(parameters_text);
    return finished;
  }

  void
  DemFlowRun::start()
  {
    const auto &p = parameters.cell;
    const bool  has_checkpoint =
      resume && std::filesystem::exists(directory / checkpoint_name);
    if (!quiet && !has_checkpoint)
      std::cout << "dem-flow: " << dem::name_of(p.geometry)
                << ", Np = " << p.n_particles << ", width " << p.width
                << ", Bo = " << p.bond_number
                << "; generating and settling the sample" << std::endl;
    const bool resumed =
      run.resume_or_prepare([this](const dem::GravityFlowCell &c) {
        if (!quiet && seconds_since(last_progress) > 2)
          {
            last_progress = Clock::now();
            std::cout << "  settling: t = " << std::setprecision(4)
                      << c.engine().time() << " t0" << std::endl;
          }
      });
    if (resumed)
      {
        const double si = parameters.output.snapshot_interval;
        if (si > 0)
          snapshot_times.resize(
            std::size_t(std::floor(run.cell().flow_time() / si + 1e-9)) + 1);
        for (std::size_t k = 0; k < snapshot_times.size(); ++k)
          snapshot_times[k] = k * si;
        if (!quiet)
          std::cout << "dem-flow: resuming from " << checkpoint_name
                    << " at t = " << run.cell().flow_time() << " t0 ("
                    << status_name(run.status()) << ")" << std::endl;
        return;
      }
    if (!quiet)
      {
        std::cout << "dem-flow: settled in " << run.cell().settling_time()
                  << " t0; solid depth " << run.cell().solid_depth()
                  << " d\nactive effects:\n";
        for (const auto &e : run.cell().active_effects())
          std::cout << "  " << e << "\n";
        std::cout << std::flush;
      }
    take_snapshot();
  }

  void
  DemFlowRun::report_progress()
  {
    if (quiet || seconds_since(last_progress) < 2)
      return;
    last_progress     = Clock::now();
    const double t    = run.cell().flow_time();
    const double end  = run.expected_end_time();
    const double done = t - run.session_start_time();
    const double eta =
      done > 0 ? run.session_wall_seconds() / done * (end - t) : 0;
    const bool tty = isatty(STDOUT_FILENO);
    std::cout << (tty ? "\r" : "") << "dem-flow: t " << std::fixed
              << std::setprecision(1) << t << "/" << end << " t0 ("
              << status_name(run.status()) << "), ETA "
              << (run.status() == coupling::GravityFlowStatus::flowing ?
                    "at most " :
                    "")
              << duration(eta);
    if (!run.series().empty())
      std::cout << ", mean u " << std::setprecision(3)
                << run.series().back().mean_velocity << ", sweeps/step "
                << std::setprecision(0) << run.series().back().mean_sweeps;
    std::cout << std::defaultfloat << std::setprecision(6)
              << (tty ? "   " : "\n") << std::flush;
  }

  void
  DemFlowRun::take_snapshot()
  {
    const double si = parameters.output.snapshot_interval;
    if (si <= 0)
      return;
    const std::size_t index = snapshot_times.size();
    coupling::write_snapshot_files(directory, run.cell().snapshot(), index);
    snapshot_times.push_back(index * si);
    coupling::PvdCollection particles, contacts;
    for (std::size_t k = 0; k < snapshot_times.size(); ++k)
      {
        const auto [pf, cf] = coupling::snapshot_file_names(k);
        particles.add(snapshot_times[k], pf); // time axis: flow time
        contacts.add(snapshot_times[k], cf);
      }
    coupling::write_text_atomically(directory / "particles.pvd",
                                    particles.text());
    coupling::write_text_atomically(directory / "contacts.pvd",
                                    contacts.text());
  }

  std::string
  DemFlowRun::write_pictures() const
  {
    if (!parameters.output.picture)
      return "";
    auto               options = parameters.output.picture_options;
    std::ostringstream title;
    title << summary_.scene << ", Bo = " << summary_.bond_number
          << ", t = " << std::setprecision(4) << run.cell().flow_time()
          << " t0";
    options.title = title.str();
    std::string problem =
      coupling::write_force_picture(directory / "force_network.png",
                                    run.cell().snapshot(),
                                    options);
    if (profile_.y.empty())
      return problem;
    coupling::CurvePlot plot;
    plot.title   = "time-averaged velocity profile, " + title.str();
    plot.x_label = "u  [sqrt(g d)]";
    plot.y_label = "z  [d]";
    coupling::PlotCurve dem;
    dem.title   = "DEM (coarse-grained, +- standard error)";
    dem.x       = profile_.column("u_x").value;
    dem.y       = profile_.y;
    dem.x_error = profile_.column("u_x").standard_error;
    plot.curves.push_back(dem);
    plot.y_marks = {0.0, summary_.equivalent_depth};
    const std::string profile_problem =
      coupling::write_curve_plot(directory / "velocity_profile.png", plot);
    return problem.empty() ? profile_problem : problem;
  }

  void
  DemFlowRun::finish(const std::string &parameters_text)
  {
    coupling::CoarseGrainedProfile raw;
    if (run.n_averaged() > 0)
      raw = run.profile();
    summary_ = coupling::summarize(run, raw, exclusion);
    if (!raw.y.empty())
      profile_ = coupling::profile_above_base(raw, run.cell().base_surface());
    if (!profile_.y.empty())
      {
        std::ostringstream csv;
        profile_.write_csv(csv);
        coupling::write_text_atomically(directory / "profile.csv", csv.str());
      }
    coupling::write_text_atomically(directory / "series.csv",
                                    coupling::gravity_flow_series_csv(
                                      run.series()));
    const std::string  picture_problem = write_pictures();
    std::ostringstream log;
    log << "cohflow dem-flow run log\nactive effects:\n";
    for (const auto &e : summary_.effects)
      log << "  " << e << "\n";
    log << "status: " << summary_.status
        << "\nsteady at t = " << summary_.steady_time << " t0, averaged over "
        << summary_.averaged_time << " t0 (" << summary_.snapshots
        << " snapshots, " << summary_.blocks << " blocks)\n"
        << "NLGS: " << summary_.steps << " steps, " << summary_.mean_sweeps
        << " sweeps/step, " << summary_.steps_not_converged
        << " not converged\ncost: " << summary_.wall_seconds << " s wall, "
        << summary_.cpu_seconds << " s CPU\n";
    for (const auto &w : summary_.warnings)
      log << "warning: " << w << "\n";
    coupling::write_text_atomically(directory / "run.log", log.str());
    // summary.json last: its presence (with no checkpoint) marks the run
    // finished.
    coupling::write_text_atomically(
      directory / "summary.json",
      coupling::gravity_flow_summary_json(summary_, parameters_text));
    run.remove_checkpoint();
    if (!quiet)
      std::cout << std::setprecision(4) << "dem-flow: " << summary_.status
                << " at t = " << summary_.steady_time << " t0; bulk packing "
                << summary_.bulk_packing_fraction << ", depth "
                << summary_.equivalent_depth << " d, surface velocity "
                << summary_.surface_velocity << ", flux " << summary_.flux
                << "; " << duration(summary_.cpu_seconds) << " CPU; results in "
                << directory.string() << std::endl;
    for (const auto &w : summary_.warnings)
      std::cerr << "cohflow dem-flow: warning: " << w << std::endl;
    if (!picture_problem.empty())
      std::cerr << "cohflow dem-flow: warning: no picture: " << picture_problem
                << std::endl;
  }
} // namespace cohflow::apps
