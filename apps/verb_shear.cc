// `cohflow shear scene.prm`: the paper's plane-shear cell of cohesive disks.
// Generates and compacts a sample, shears it at the target inertial number,
// records the measurements of dem/measurements.h every record interval, and
// writes the time series and steady-state summary (HDF5 + JSON), ParaView
// snapshots and a force-network picture. Checkpoints at intervals;
// --resume continues from the last one with identical results.

#include <coupling/output_directory.h>
#include <coupling/picture.h>
#include <coupling/profile_plot.h>
#include <coupling/shear_output.h>
#include <coupling/shear_recorder.h>
#include <coupling/vtu.h>
#include <dem/binary_io.h>
#include <dem/shear_cell.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "parameter_file.h"
#include "progress.h"
#include "shear_parameters.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr const char *checkpoint_tag  = "cohflow shear checkpoint v1";
    constexpr const char *checkpoint_name = "checkpoint.bin";


    /// CPU seconds of this (single-threaded) process: the one-core cost,
    /// whatever else the machine runs.
    double
    cpu_seconds()
    {
      return double(std::clock()) / CLOCKS_PER_SEC;
    }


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

    // One bin per mean diameter of the expected gap unless set.
    std::size_t
    profile_bins(const ShearParameters &parameters)
    {
      if (parameters.measurements.profile_bins > 0)
        return parameters.measurements.profile_bins;
      return std::max<std::size_t>(4,
                                   std::lround(parameters.estimated_height()));
    }

    class ShearRun
    {
    public:
      ShearRun(const ShearParameters &parameters, const RunContext &context)
        : parameters(parameters)
        , context(context)
        , output(context.output)
        , cell(parameters.cell)
        , recorder(coupling::ShearRecorder::settings_for(
                     cell,
                     parameters.measurements.settings,
                     profile_bins(parameters)),
                   parameters.cell.record_interval)
      {}

      int
      execute()
      {
        start();
        shear();
        finish();
        return 0;
      }

    private:
      const ShearParameters           &parameters;
      const RunContext                &context;
      const coupling::OutputDirectory &output;
      dem::ShearCell                   cell;
      coupling::ShearRecorder          recorder;
      coupling::ForceNetworkAverage    network;
      std::vector<double>              snapshot_times;
      double                           next_checkpoint         = 0;
      Clock::time_point                started                 = Clock::now();
      Clock::time_point                last_progress           = Clock::now();
      double                           session_start_strain    = 0;
      double                           preparation_seconds     = 0;
      double                           preparation_cpu_seconds = 0;
      double                           shear_cpu_start         = 0;

      std::ostream &
      log()
      {
        return std::cout;
      }

      void
      start()
      {
        if (output.resuming() && load_checkpoint())
          {
            if (!context.quiet)
              log() << "shear: resuming from " << checkpoint_name
                    << " at strain " << cell.strain() << " ("
                    << recorder.series().size() << " records)" << std::endl;
          }
        else
          prepare();
        const double ci = parameters.run.checkpoint_interval;
        next_checkpoint =
          ci > 0 ? (std::floor(cell.strain() / ci + 1e-9) + 1) * ci : 1e300;
        session_start_strain = cell.strain();
        recorder.start(cell);
        started         = Clock::now();
        shear_cpu_start = cpu_seconds();
      }

      void
      prepare()
      {
        if (!context.quiet)
          log() << "shear: Np = " << parameters.cell.n_particles
                << ", I = " << parameters.cell.inertial_number
                << ", eta = " << parameters.cell.adhesion_index
                << "; generating and compacting the sample" << std::endl;
        const auto   t0     = Clock::now();
        const double cpu_t0 = cpu_seconds();
        cell.prepare([this](const dem::ShearCell &c) {
          if (!context.quiet && seconds_since(last_progress) > 2)
            {
              last_progress = Clock::now();
              log() << "  compaction: t = " << std::setprecision(4) << c.time()
                    << ", H = " << c.height() << std::endl;
            }
        });
        preparation_seconds     = seconds_since(t0);
        preparation_cpu_seconds = cpu_seconds() - cpu_t0;
        if (!context.quiet)
          {
            log() << "shear: compacted in " << duration(preparation_seconds)
                  << " (CPU " << preparation_cpu_seconds << " s, "
                  << cell.compaction_time() << " t0): H = " << cell.height()
                  << ", L = " << cell.width()
                  << ", nu = " << cell.bulk_packing_fraction()
                  << ", top wall v_x = " << cell.top_wall_velocity()
                  << "\nactive effects:\n";
            for (const auto &e : cell.active_effects())
              log() << "  " << e << "\n";
            log() << std::flush;
          }
        take_snapshot(); // the sheared state starts here
      }

      void
      shear()
      {
        const double total    = parameters.cell.shear_strain;
        const double interval = parameters.cell.record_interval;
        while (cell.strain() < total)
          {
            cell.advance();
            const dem::Snapshot snap = cell.snapshot();
            if (cell.strain() > total - interval)
              network.add(snap); // the final picture's mean forces
            if (recorder.after_step(cell, snap))
              after_record();
            report_progress();
          }
        if (!context.quiet)
          log() << std::endl;
      }

      /// Snapshots and checkpoints happen at record boundaries only, so
      /// that a resumed run takes them at the same steps.
      void
      after_record()
      {
        const double si = parameters.output.snapshot_interval;
        if (si > 0 && cell.strain() >= snapshot_times.size() * si)
          take_snapshot();
        if (cell.strain() >= next_checkpoint)
          {
            save_checkpoint();
            next_checkpoint += parameters.run.checkpoint_interval;
          }
      }

      void
      take_snapshot()
      {
        if (parameters.output.snapshot_interval <= 0)
          return;
        const std::size_t index = snapshot_times.size();
        coupling::write_snapshot_files(output.path(), cell.snapshot(), index);
        snapshot_times.push_back(cell.strain());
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
      save_checkpoint() const
      {
        coupling::write_atomically(
          output.file(checkpoint_name), [&](const std::filesystem::path &tmp) {
            std::ofstream out(tmp, std::ios::binary);
            dem::binary::write_tag(out, checkpoint_tag);
            cell.save_state(out);
            recorder.save(out);
            dem::binary::write(out, snapshot_times);
            out.flush();
            if (!out)
              throw coupling::OutputError("cannot write the checkpoint " +
                                          tmp.string());
          });
      }

      bool
      load_checkpoint()
      {
        const auto file = output.file(checkpoint_name);
        if (!std::filesystem::exists(file))
          return false;
        std::ifstream in(file, std::ios::binary);
        try
          {
            dem::binary::expect_tag(in, checkpoint_tag);
            cell.load_state(in);
            recorder.load(in);
            dem::binary::read(in, snapshot_times);
          }
        catch (const std::exception &e)
          {
            throw coupling::OutputError("cannot resume from '" + file.string() +
                                        "': " + e.what());
          }
        return true;
      }

      void
      report_progress()
      {
        if (context.quiet || seconds_since(last_progress) < 2)
          return;
        last_progress        = Clock::now();
        const double total   = parameters.cell.shear_strain;
        const double done    = cell.strain() - session_start_strain;
        const double elapsed = seconds_since(started);
        const double eta =
          done > 0 ? elapsed / done * (total - cell.strain()) : 0.0;
        const bool tty = isatty(STDOUT_FILENO);
        log() << (tty ? "\r" : "") << "shear: strain " << std::fixed
              << std::setprecision(2) << cell.strain() << "/" << total << " ("
              << std::setprecision(0) << 100 * cell.strain() / total
              << "%), ETA " << duration(eta);
        const auto &series = recorder.series();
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
        const auto             &s = cell.summary();
        coupling::RunProvenance p;
        p.parameters = context.parameters_text;
        p.nominal    = {{"n_particles", double(parameters.cell.n_particles)},
                        {"inertial_number", parameters.cell.inertial_number},
                        {"adhesion_index", parameters.cell.adhesion_index},
                        {"size_ratio", parameters.cell.size_ratio},
                        {"friction", parameters.cell.friction},
                        {"chi", cell.chi()},
                        {"cell_width", cell.width()},
                        {"top_wall_velocity", cell.top_wall_velocity()},
                        {"top_wall_mass", cell.top_wall_mass()},
                        {"shear_strain", cell.strain()},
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
        p.effects = cell.active_effects();
        return p;
      }

      void
      finish()
      {
        const double shear_seconds = seconds_since(started);
        const auto   summary =
          coupling::summarize(recorder.series(), parameters.measurements.rules);
        const auto prov = provenance();
        coupling::write_shear_hdf5(output.file("shear.h5"),
                                   recorder.series(),
                                   summary,
                                   prov);
        coupling::write_text_atomically(output.file("summary.json"),
                                        coupling::shear_summary_json(summary,
                                                                     prov));
        std::string picture_problem;
        if (parameters.output.picture)
          {
            auto               options = parameters.output.picture_options;
            std::ostringstream title;
            title << "I = " << parameters.cell.inertial_number
                  << ", eta = " << parameters.cell.adhesion_index << ", strain "
                  << std::setprecision(3) << cell.strain();
            options.title = title.str();
            picture_problem =
              coupling::write_force_picture(output.file("force_network.png"),
                                            network.applied_to(cell.snapshot()),
                                            options);
            const std::string profile_problem =
              coupling::write_profile_plot(output.file("velocity_profile.png"),
                                           summary,
                                           "steady velocity profile, " +
                                             title.str(),
                                           options.gnuplot);
            if (picture_problem.empty())
              picture_problem = profile_problem;
          }
        write_run_log(summary, shear_seconds);
        // A finished run has nothing to resume; a stale checkpoint must not
        // be picked up by a later run in the same directory.
        std::filesystem::remove(output.file(checkpoint_name));
        if (!context.quiet)
          print_summary(summary, shear_seconds);
        for (const auto &w : summary.warnings())
          std::cerr << "cohflow shear: warning: " << w << std::endl;
        if (!picture_problem.empty())
          std::cerr << "cohflow shear: warning: no picture: " << picture_problem
                    << std::endl;
      }

      std::string
      summary_table(const coupling::ShearSummary &s) const
      {
        std::ostringstream out;
        out << "steady window: strain " << s.steady_strain_start << " to "
            << cell.strain() << ", " << s.steady.n << " records\n";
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
          std::max(1e-12, cell.strain() - session_start_strain);
        std::ostringstream per_strain;
        per_strain << std::setprecision(3) << shear_seconds / strain
                   << " s wall, " << (cpu_seconds() - shear_cpu_start) / strain;
        log() << "shear: done in " << duration(shear_seconds) << " ("
              << per_strain.str() << " s CPU per unit strain); results in "
              << output.path().string() << "\n"
              << summary_table(s) << std::flush;
      }

      void
      write_run_log(const coupling::ShearSummary &s, double shear_seconds)
      {
        std::ostringstream out;
        const auto        &t = cell.summary();
        out << "cohflow shear run log\n"
            << "parameter file: " << context.parameter_file.string() << "\n"
            << "active effects:\n";
        for (const auto &e : cell.active_effects())
          out << "  " << e << "\n";
        out << "preparation wall time: " << preparation_seconds << " s, CPU "
            << preparation_cpu_seconds << " s (0 when resumed)\n"
            << "shear wall time (this session): " << shear_seconds << " s, CPU "
            << cpu_seconds() - shear_cpu_start << " s for "
            << cell.strain() - session_start_strain << " strain\n"
            << "NLGS: " << t.steps << " steps, " << t.mean_sweeps_per_step()
            << " sweeps/step, max " << t.max_sweeps_in_a_step << ", "
            << t.steps_not_converged << " steps not converged\n"
            << "NLGS sweeps per step: " << dem::describe_sweep_distribution(t)
            << "\n"
            << describe_bonds(cell.engine().bond_statistics())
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
