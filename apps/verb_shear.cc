// `cohflow shear scene.prm`: the paper's plane-shear cell of cohesive disks.
// Generates and compacts a sample, shears it at the target inertial number,
// records the measurements of dem/measurements.h every record interval, and
// writes the time series and steady-state summary (HDF5 + JSON), ParaView
// snapshots and a force-network picture. Checkpoints at intervals;
// --resume continues from the last one with identical results.

#include <coupling/band_history.h>
#include <coupling/output_directory.h>
#include <coupling/picture.h>
#include <coupling/profile_plot.h>
#include <coupling/run_cost.h>
#include <coupling/shear_output.h>
#include <coupling/shear_runner.h>
#include <coupling/vtu.h>
#include <dem/binary_io.h>
#include <dem/shear_cell.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "interrupt.h"
#include "parameter_file.h"
#include "progress.h"
#include "shear_parameters.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr const char *checkpoint_name = "checkpoint.bin";


    /// The run log's line on bonds (history rules only; empty otherwise).
    std::string
    describe_bonds(const dem::BondStatistics &b)
    {
      if (b.bonded_contacts == 0)
        return "";
      std::ostringstream out;
      out << "bonds (this session): " << b.bonded_contacts
          << " bonded contacts over the steps, "
          << 100.0 * b.lapsed_while_pressed / b.bonded_contacts
          << "% of them past the break distance while pressed (lost to "
             "creep, not to a pull)\n";
      return out.str();
    }

    class ShearRun
    {
    public:
      ShearRun(const ShearParameters &parameters, const RunContext &context)
        : parameters(parameters)
        , context(context)
        , output(context.output)
        , run(parameters.cell,
              parameters.measurements.settings,
              coupling::profile_bins_for(parameters.measurements.profile_bins,
                                         parameters.estimated_height()),
              {output.file(checkpoint_name),
               parameters.run.checkpoint_interval,
               output.resuming()},
              {[this](std::ostream &out) {
                 dem::binary::write(out, snapshot_times);
                 dem::binary::write(out, preparation_seconds);
                 dem::binary::write(out, preparation_cpu_seconds);
               },
               [this](std::istream &in) {
                 dem::binary::read(in, snapshot_times);
                 // Checkpoints before cost.json existed end here: their
                 // preparation cost is unknown, counted as 0.
                 if (in.peek() == std::char_traits<char>::eof())
                   return;
                 dem::binary::read(in, preparation_seconds);
                 dem::binary::read(in, preparation_cpu_seconds);
               }})
      {}

      int
      execute()
      {
        start();
        if (!shear())
          return stop_interrupted();
        finish();
        return 0;
      }

    private:
      const ShearParameters           &parameters;
      const RunContext                &context;
      const coupling::OutputDirectory &output;
      coupling::ShearRunner            run;
      coupling::ForceNetworkAverage    network;
      std::vector<double>              snapshot_times;
      Clock::time_point                last_progress           = Clock::now();
      double                           preparation_seconds     = 0;
      double                           preparation_cpu_seconds = 0;

      std::ostream &
      log()
      {
        return std::cout;
      }

      const dem::ShearCell &
      cell() const
      {
        return run.cell();
      }

      void
      start()
      {
        if (!context.quiet && !output.resuming())
          log() << "shear: Np = " << parameters.cell.n_particles
                << ", I = " << parameters.cell.inertial_number
                << ", eta = " << parameters.cell.adhesion_index
                << "; generating and compacting the sample" << std::endl;
        const auto   t0     = Clock::now();
        const double cpu_t0 = coupling::thread_cpu_seconds();
        const bool   resumed =
          run.resume_or_prepare([this](const dem::ShearCell &c) {
            if (!context.quiet && seconds_since(last_progress) > 2)
              {
                last_progress = Clock::now();
                log() << "  compaction: t = " << std::setprecision(4)
                      << c.time() << ", H = " << c.height() << std::endl;
              }
          });
        if (resumed)
          {
            if (!context.quiet)
              log() << "shear: resuming from " << checkpoint_name
                    << " at strain " << cell().strain() << " ("
                    << run.series().size() << " records)" << std::endl;
            return;
          }
        preparation_seconds     = seconds_since(t0);
        preparation_cpu_seconds = coupling::thread_cpu_seconds() - cpu_t0;
        if (!context.quiet)
          report_preparation();
        take_snapshot(); // the sheared state starts here
      }

      void
      report_preparation()
      {
        log() << "shear: compacted in " << duration(preparation_seconds)
              << " (CPU " << preparation_cpu_seconds << " s, "
              << cell().compaction_time() << " t0): H = " << cell().height()
              << ", L = " << cell().width()
              << ", nu = " << cell().bulk_packing_fraction()
              << ", top wall v_x = " << cell().top_wall_velocity()
              << "\nactive effects:\n";
        for (const auto &e : cell().active_effects())
          log() << "  " << e << "\n";
        log() << std::flush;
      }

      /// False when a signal stopped the run (at a record boundary).
      bool
      shear()
      {
        const double            total    = parameters.cell.shear_strain;
        const double            interval = parameters.cell.record_interval;
        coupling::ShearObserver observer;
        observer.after_step = [&](const dem::Snapshot &snap) {
          if (cell().strain() > total - interval)
            network.add(snap); // the final picture's mean forces
          report_progress();
        };
        // Snapshots happen at record boundaries only, so that a resumed
        // run takes them at the same steps (and they are in the
        // checkpoint that may follow).
        // The band history is redrawn every unit of strain, so that a long
        // run can be watched (a failed drawing is reported at the end).
        double next_band_history = std::floor(cell().strain()) + 1;
        observer.after_record    = [&] {
          const double si = parameters.output.snapshot_interval;
          if (si > 0 && cell().strain() >= snapshot_times.size() * si)
            take_snapshot();
          if (parameters.output.picture && cell().strain() >= next_band_history)
            {
              write_band_history();
              next_band_history = std::floor(cell().strain()) + 1;
            }
        };
        observer.stop_requested = [] { return stop_requested(); };
        const bool finished     = run.shear(observer);
        if (!context.quiet)
          log() << std::endl;
        return finished;
      }

      /// A signal stopped the run: where, and how to go on.
      int
      stop_interrupted()
      {
        std::cerr << "cohflow shear: interrupted at strain " << cell().strain();
        if (parameters.run.checkpoint_interval > 0)
          std::cerr << "; continue with: "
                    << resume_command("shear",
                                      context.parameter_file,
                                      output.path());
        else
          std::cerr << "; no checkpoint (Run/Checkpoint interval = 0): "
                       "start again with --force";
        std::cerr << std::endl;
        return interrupted_exit_code();
      }

      void
      take_snapshot()
      {
        if (parameters.output.snapshot_interval <= 0)
          return;
        const std::size_t index = snapshot_times.size();
        coupling::write_snapshot_files(output.path(), cell().snapshot(), index);
        snapshot_times.push_back(cell().strain());
        write_pvd();
      }

      void
      write_pvd() const
      {
        coupling::PvdCollection particles, contacts;
        for (std::size_t k = 0; k < snapshot_times.size(); ++k)
          {
            const auto [p, c] = coupling::snapshot_file_names(k);
            particles.add(snapshot_times[k], p); // time axis: shear strain
            contacts.add(snapshot_times[k], c);
          }
        coupling::write_text_atomically(output.file("particles.pvd"),
                                        particles.text());
        coupling::write_text_atomically(output.file("contacts.pvd"),
                                        contacts.text());
      }

      void
      report_progress()
      {
        if (context.quiet || seconds_since(last_progress) < 2)
          return;
        last_progress        = Clock::now();
        const double total   = parameters.cell.shear_strain;
        const double strain  = cell().strain();
        const double done    = strain - run.session_start_strain();
        const double elapsed = run.session_wall_seconds();
        const double eta = done > 0 ? elapsed / done * (total - strain) : 0.0;
        const bool   tty = isatty(STDOUT_FILENO);
        log() << (tty ? "\r" : "") << "shear: strain " << std::fixed
              << std::setprecision(2) << strain << "/" << total << " ("
              << std::setprecision(0) << 100 * strain / total << "%), ETA "
              << duration(eta);
        const auto &series = run.series();
        if (series.size() > 0)
          log() << ", q/p " << std::setprecision(3)
                << series.column("q_over_p").back() << ", sweeps/step "
                << std::setprecision(0)
                << series.column("nlgs_mean_sweeps").back();
        log() << std::defaultfloat << (tty ? "   " : "\n") << std::flush;
      }

      coupling::RunProvenance
      provenance() const
      {
        const auto             &s = cell().summary();
        coupling::RunProvenance p;
        p.parameters = context.parameters_text;
        p.nominal    = {{"n_particles", double(parameters.cell.n_particles)},
                        {"inertial_number", parameters.cell.inertial_number},
                        {"adhesion_index", parameters.cell.adhesion_index},
                        {"size_ratio", parameters.cell.size_ratio},
                        {"friction", parameters.cell.friction},
                        {"chi", cell().chi()},
                        {"cell_width", cell().width()},
                        {"top_wall_velocity", cell().top_wall_velocity()},
                        {"top_wall_mass", cell().top_wall_mass()},
                        {"shear_strain", cell().strain()},
                        {"time_step", parameters.cell.time_step}};
        p.solver     = {{"steps", double(s.steps)},
                        {"steps_not_converged", double(s.steps_not_converged)},
                        {"mean_sweeps_per_step", s.mean_sweeps_per_step()},
                        {"max_sweeps_in_a_step", double(s.max_sweeps_in_a_step)},
                        {"worst_max_residual", s.worst_max_residual},
                        {"neighbour_rebuilds", double(s.neighbour_rebuilds)}};
        // The sweeps-per-step distribution, non-empty bins only.
        for (std::size_t k = 0; k < s.sweeps_histogram.size(); ++k)
          if (s.sweeps_histogram[k] > 0)
            p.solver.emplace_back("steps_with_sweeps_from_" +
                                    std::to_string(1u << k),
                                  double(s.sweeps_histogram[k]));
        p.effects  = cell().active_effects();
        p.material = coupling::material_of(parameters.cell);
        return p;
      }

      /// Every session's, the preparation included.
      coupling::RunCost
      cost() const
      {
        coupling::RunCost c;
        c.preparation_cpu_seconds = preparation_cpu_seconds;
        c.cpu_seconds  = preparation_cpu_seconds + run.shear_cpu_seconds();
        c.wall_seconds = preparation_seconds + run.shear_wall_seconds();
        return c;
      }

      void
      finish()
      {
        const double shear_seconds = run.session_wall_seconds();
        const auto   summary       = run.summary(parameters.measurements.rules);
        const auto   prov          = provenance();
        coupling::write_shear_hdf5(output.file("shear.h5"),
                                   run.series(),
                                   summary,
                                   prov);
        coupling::write_text_atomically(output.file("summary.json"),
                                        coupling::shear_summary_json(summary,
                                                                     prov));
        const std::string picture_problem = write_pictures(summary);
        write_run_log(summary, shear_seconds);
        coupling::write_run_cost(output.file("cost.json"), cost());
        run.remove_checkpoint();
        if (!context.quiet)
          print_summary(summary, shear_seconds);
        for (const auto &w : summary.warnings())
          std::cerr << "cohflow shear: warning: " << w << std::endl;
        if (!picture_problem.empty())
          std::cerr << "cohflow shear: warning: no picture: " << picture_problem
                    << std::endl;
      }

      /// The force network and the velocity profile; what went wrong, or
      /// empty.
      /// Where the cell shears so far: windows of 10 records, so that a
      /// band's birth, drift or end shows; empty, or what went wrong.
      std::string
      write_band_history()
      {
        std::ostringstream title;
        title << "where it shears, I = " << parameters.cell.inertial_number
              << ", eta = " << parameters.cell.adhesion_index << ", strain "
              << std::setprecision(3) << cell().strain();
        return coupling::write_band_history_plot(
          output.file("band_history.png"),
          coupling::band_history(run.series(),
                                 10 * parameters.cell.record_interval),
          title.str(),
          parameters.output.picture_options.gnuplot);
      }

      std::string
      write_pictures(const coupling::ShearSummary &summary)
      {
        if (!parameters.output.picture)
          return "";
        auto               options = parameters.output.picture_options;
        std::ostringstream title;
        title << "I = " << parameters.cell.inertial_number
              << ", eta = " << parameters.cell.adhesion_index << ", strain "
              << std::setprecision(3) << cell().strain();
        options.title = title.str();
        const std::string picture_problem =
          coupling::write_force_picture(output.file("force_network.png"),
                                        network.applied_to(cell().snapshot()),
                                        options);
        const std::string profile_problem =
          coupling::write_profile_plot(output.file("velocity_profile.png"),
                                       summary,
                                       "steady velocity profile, " +
                                         title.str(),
                                       options.gnuplot);
        const std::string band_problem = write_band_history();
        for (const auto *problem :
             {&picture_problem, &profile_problem, &band_problem})
          if (!problem->empty())
            return *problem;
        return "";
      }

      std::string
      summary_table(const coupling::ShearSummary &s) const
      {
        std::ostringstream out;
        out << "steady window: strain " << s.steady_strain_start << " to "
            << cell().strain() << ", " << s.steady.n << " records\n";
        for (const char *name : {"q_over_p",
                                 "p",
                                 "packing_fraction",
                                 "coordination",
                                 "floating_fraction",
                                 "anisotropy",
                                 "inertial_number",
                                 "nominal_inertial_number",
                                 "adhesion_index",
                                 "nlgs_mean_sweeps"})
          if (s.steady.n > 0)
            {
              const auto &q = s[name];
              out << "  " << std::left << std::setw(24) << name << std::right
                  << std::setw(12) << q.mean << "  +- " << std::setw(10)
                  << q.standard_error << " (std " << q.std << ")"
                  << (q.error_converged ? "" : " [error not converged]")
                  << "\n";
            }
        out << "  q/p as mean of ratios  " << s.q_over_p_mean_of_ratios
            << ", of the mean stress " << s.q_over_p_of_mean_stress << "\n"
            << "  mean profile: R^2 = " << s.band.r_squared
            << ", local slope ratio " << s.band.slope_ratio
            << (s.band.shear_band ? "  SHEAR BAND" : "  (linear)") << "\n";
        return out.str();
      }

      void
      print_summary(const coupling::ShearSummary &s, double shear_seconds)
      {
        const double strain =
          std::max(1e-12, cell().strain() - run.session_start_strain());
        std::ostringstream per_strain;
        per_strain << std::setprecision(3) << shear_seconds / strain
                   << " s wall, " << run.session_cpu_seconds() / strain;
        log() << "shear: done in " << duration(shear_seconds) << " ("
              << per_strain.str() << " s CPU per unit strain); results in "
              << output.path().string() << "\n"
              << summary_table(s) << std::flush;
      }

      void
      write_run_log(const coupling::ShearSummary &s, double shear_seconds)
      {
        std::ostringstream out;
        const auto        &t = cell().summary();
        out << "cohflow shear run log\n"
            << "parameter file: " << context.parameter_file.string() << "\n"
            << "active effects:\n";
        for (const auto &e : cell().active_effects())
          out << "  " << e << "\n";
        out << "preparation wall time: " << preparation_seconds << " s, CPU "
            << preparation_cpu_seconds << " s (0 when resumed)\n"
            << "shear wall time (this session): " << shear_seconds << " s, CPU "
            << run.session_cpu_seconds() << " s for "
            << cell().strain() - run.session_start_strain() << " strain\n"
            << "compaction NLGS: " << cell().compaction_summary().steps
            << " steps, " << cell().compaction_summary().mean_sweeps_per_step()
            << " sweeps/step\n"
            << "NLGS: " << t.steps << " steps, " << t.mean_sweeps_per_step()
            << " sweeps/step, max " << t.max_sweeps_in_a_step << ", "
            << t.steps_not_converged << " steps not converged\n"
            << "NLGS sweeps per step: " << dem::describe_sweep_distribution(t)
            << "\n"
            << describe_bonds(cell().engine().bond_statistics())
            << summary_table(s);
        for (const auto &w : s.warnings())
          out << "warning: " << w << "\n";
        coupling::write_text_atomically(output.file("run.log"), out.str());
      }
    };

    class ShearVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "shear";
      }

      std::vector<std::string>
      owned_files() const override
      {
        return {"summary.json",
                "cost.json",
                "shear.h5",
                "run.log",
                "checkpoint.bin",
                "particles.pvd",
                "contacts.pvd",
                "particles_*.vtu",
                "contacts_*.vtp",
                "force_network.*",
                "velocity_profile.*",
                "band_history.*"};
      }

      std::string
      summary() const override
      {
        return "plane-shear cell of cohesive disks (contact dynamics): q/p, "
               "nu, Z, a_c at given (I, eta)";
      }

      bool
      can_resume() const override
      {
        return true;
      }

      /// The results are written and the checkpoint is gone (finish()).
      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        return std::filesystem::exists(output.file("summary.json")) &&
               !std::filesystem::exists(output.file(checkpoint_name));
      }

      bool
      stops_on_signal() const override
      {
        return true;
      }

      bool
      serial() const override
      {
        return true;
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        ShearParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
      }

      int
      run(const RunContext &context) override
      {
        try
          {
            ShearRun run(parameters, context);
            return run.execute();
          }
        catch (const coupling::OutputError &e)
          {
            std::cerr << "cohflow: " << e.what() << std::endl;
            return 2;
          }
      }

    private:
      ShearParameters parameters;
    };
  } // namespace

  std::unique_ptr<Verb>
  make_shear_verb()
  {
    return std::make_unique<ShearVerb>();
  }
} // namespace cohflow::apps
