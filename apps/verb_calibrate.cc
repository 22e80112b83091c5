// `cohflow calibrate campaign.prm`: a calibration campaign of plane-shear
// cells over a grid of target (I, eta) and replicas (coupling/campaign.h),
// on a thread pool and, under mpirun, as a task farm over ranks. The
// rheology table (table.h5) is rewritten atomically after every finished
// cell; --resume continues an interrupted campaign from it. At the end:
// the fits (coupling/fits.h) into the table, table.csv, fits.txt and the
// paper's figures. Options: --jobs N (cells at once), --max-cells N (stop
// after N cells this session; resume later).

#include <deal.II/base/mpi.h>

#include <continuum/collective.h>
#include <coupling/figures.h>
#include <coupling/fits.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_table.h>
#include <coupling/version.h>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "calibrate_parameters.h"
#include "interrupt.h"
#include "parameter_file.h"
#include "progress.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr const char *table_name = "table.h5";

    bool
    is_root()
    {
      return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    }


    /// The last cell's result in one line.
    std::string
    describe(const coupling::RunRecord &r)
    {
      std::ostringstream out;
      out << "I = " << r.target_inertial_number
          << ", eta = " << r.target_adhesion_index << ", replica "
          << r.key.replica << ": " << coupling::to_string(r.status);
      if (r.has_values())
        {
          const auto &q = r.values.at("q_over_p");
          out << std::setprecision(4) << ", q/p = " << q.mean << " +- "
              << q.standard_error
              << ", nu = " << r.values.at("packing_fraction").mean
              << ", I_meas = " << r.values.at("inertial_number").mean;
        }
      out << ", " << duration(r.wall_seconds);
      return out.str();
    }

    /// Progress inside the running cells: the campaign's own line comes
    /// only when a cell ends, and a slow cohesive cell runs for an hour.
    /// At most one line a minute per cell: its strain and ETA.
    class RunningCells
    {
    public:
      explicit RunningCells(std::ostream &out)
        : out(out)
      {}

      /// @p strain reached of the cell's @p total.
      void
      report(const coupling::CellTask &task, double strain, double total)
      {
        const std::lock_guard<std::mutex> lock(mutex);
        auto [it, first] =
          cells.try_emplace(task.key, Cell{Clock::now(), Clock::now(), strain});
        Cell &c = it->second;
        if (first || seconds_since(c.last_line) < 60)
          return;
        c.last_line       = Clock::now();
        const double rate = (strain - c.strain0) / seconds_since(c.start);
        out << "calibrate:   running I = " << task.inertial_number
            << ", eta = " << task.adhesion_index << ": strain "
            << std::setprecision(3) << strain << " of " << total << ", ETA "
            << duration(rate > 0 ? (total - strain) / rate : 0) << std::endl;
      }

    private:
      struct Cell
      {
        Clock::time_point start, last_line;
        double            strain0;
      };

      std::ostream                     &out;
      std::mutex                        mutex;
      std::map<coupling::CellKey, Cell> cells;
    };

    class Calibration
    {
    public:
      Calibration(const CalibrateParameters &parameters,
                  const RunContext          &context,
                  unsigned int               threads,
                  std::size_t                max_cells)
        : parameters(parameters)
        , context(context)
        , threads(threads)
        , max_cells(max_cells)
      {}

      int
      execute()
      {
        // Rank 0 opens or creates the table; every rank learns whether
        // that worked before any cell runs (the others would wait forever).
        std::string problem;
        if (is_root())
          problem = open_table();
        problem = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, problem, 0);
        if (!problem.empty())
          {
            if (is_root())
              std::cerr << "cohflow calibrate: " << problem << std::endl;
            return 2;
          }
        // A failure on rank 0 (the table cannot be written) reaches every
        // rank: all stop together (continuum/collective.h).
        coupling::CampaignReport report;
        continuum::all_ranks_or_none([&] { report = run_cells(); });
        const bool stopped_early = stop_requested();
        int        code          = 0;
        continuum::all_ranks_or_none([&] {
          if (!is_root())
            return;
          if (report.environment_failures > 0)
            code = stop_environment_failure(report);
          else if (stopped_early && report.pending > 0)
            code = stop_interrupted(report);
          else
            finish(report);
        });
        if (!is_root())
          return stopped_early ? interrupted_exit_code() : 0;
        return code;
      }

    private:
      const CalibrateParameters &parameters;
      const RunContext          &context;
      unsigned int               threads;
      std::size_t                max_cells;
      coupling::RheologyTable    table;

      std::filesystem::path
      table_file() const
      {
        return context.output.file(table_name);
      }

      /// Half-run cells keep their checkpoints here (coupling/campaign.h).
      std::filesystem::path
      checkpoint_directory() const
      {
        return context.output.file("cells");
      }

      void
      report_half_run_cells()
      {
        std::size_t n = 0;
        for (const auto &entry :
             std::filesystem::directory_iterator(checkpoint_directory()))
          n += entry.path().extension() == ".checkpoint";
        if (n > 0)
          log() << "calibrate: " << n
                << (n == 1 ? " half-run cell continues from its checkpoint" :
                             " half-run cells continue from their checkpoints")
                << " in " << checkpoint_directory().string() << std::endl;
      }

      std::string
      open_table()
      {
        const auto &c = parameters.campaign;
        try
          {
            if (context.output.resuming() &&
                std::filesystem::exists(table_file()))
              {
                table = coupling::read_table(table_file());
                if (table.inertial_numbers() != c.inertial_numbers ||
                    table.adhesion_indices() != c.adhesion_indices ||
                    table.n_replicas() != c.replicas ||
                    table.provenance.base_seed != parameters.shear.cell.seed)
                  return "cannot resume: the grid of '" +
                         table_file().string() +
                         "' differs from the parameter file's";
                const auto material =
                  coupling::material_of(parameters.shear.cell);
                if (const auto recorded = table_material(table))
                  coupling::require_same_material(*recorded,
                                                  "table",
                                                  material,
                                                  "parameter file",
                                                  "resume the campaign in '" +
                                                    table_file().string() +
                                                    "'");
                table.provenance.material = material;
                log() << "calibrate: resuming " << table_file().string()
                      << " with " << table.runs().size() << " of "
                      << table.n_cells() << " cells done" << std::endl;
                std::filesystem::create_directories(checkpoint_directory());
                report_half_run_cells();
                return "";
              }
            // A fresh campaign (--force) must not continue stale cells.
            std::filesystem::remove_all(checkpoint_directory());
            table = parameters.new_table(context.parameters_text);
            coupling::write_table(table_file(), table);
            std::filesystem::create_directories(checkpoint_directory());
          }
        catch (const std::exception &e)
          {
            return e.what();
          }
        return "";
      }

      std::ostream &
      log()
      {
        static std::ostringstream sink;
        if (context.quiet)
          {
            sink.str("");
            return sink;
          }
        return std::cout;
      }

      /// "4" or "4 to 20" (per-I strains).
      std::string
      strain_range() const
      {
        const auto &c  = parameters.campaign;
        auto        lo = parameters.shear.cell.shear_strain, hi = lo;
        if (!c.shear_strains.empty())
          {
            lo =
              *std::min_element(c.shear_strains.begin(), c.shear_strains.end());
            hi =
              *std::max_element(c.shear_strains.begin(), c.shear_strains.end());
          }
        std::ostringstream out;
        out << lo;
        if (hi != lo)
          out << " to " << hi;
        return out.str();
      }

      /// A signal stopped the campaign: what is kept, and how to go on.
      /// The table holds every finished cell (persisted after each one).
      int
      stop_interrupted(const coupling::CampaignReport &report)
      {
        std::cerr << "cohflow calibrate: interrupted: " << report.ran
                  << " cells run in this session, " << table.runs().size()
                  << " of " << table.n_cells() << " in "
                  << table_file().string() << "; " << report.interrupted
                  << " running cells stopped at a record boundary with a "
                     "checkpoint in "
                  << checkpoint_directory().string() << "; continue with: "
                  << resume_command("calibrate",
                                    context.parameter_file,
                                    context.output.path())
                  << std::endl;
        return interrupted_exit_code();
      }

      /// A cell could not run for the environment's sake (a full disk): it
      /// is not recorded, so that the resume, once the cause is fixed,
      /// runs it.
      int
      stop_environment_failure(const coupling::CampaignReport &report)
      {
        std::cerr << "cohflow calibrate: " << report.environment_failures
                  << (report.environment_failures == 1 ? " cell" : " cells")
                  << " could not run: " << report.environment_reason
                  << "; not recorded as failed (" << table.runs().size()
                  << " of " << table.n_cells() << " cells in "
                  << table_file().string()
                  << "); fix the cause and continue with: "
                  << resume_command("calibrate",
                                    context.parameter_file,
                                    context.output.path())
                  << std::endl;
        return 1;
      }

      coupling::CampaignReport
      run_cells()
      {
        const int n_ranks =
          dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
        if (is_root())
          log() << "calibrate: " << table.n_cells() << " cells ("
                << parameters.campaign.inertial_numbers.size() << " I x "
                << parameters.campaign.adhesion_indices.size() << " eta x "
                << parameters.campaign.replicas
                << " replicas), Np = " << parameters.shear.cell.n_particles
                << ", strain " << strain_range() << "; " << threads
                << " thread(s)"
                << (n_ranks > 1 ? " on rank 0 + " +
                                    std::to_string(n_ranks - 1) + " rank(s)" :
                                  "")
                << std::endl;
        coupling::CampaignOptions o;
        o.threads   = threads;
        o.max_cells = max_cells;
        o.persist   = [this](const coupling::RheologyTable &t) {
          coupling::write_table(table_file(), t);
        };
        o.stop_requested = [] { return stop_requested(); };
        o.progress       = [this](const coupling::CampaignProgress &p) {
          log() << "calibrate: " << p.done_total << "/" << p.n_cells
                << " cells, ETA " << duration(p.eta) << "; last "
                << describe(*p.last) << std::endl;
        };
        std::vector<coupling::ShearCellSetup> setups;
        for (std::size_t i = 0; i < parameters.campaign.inertial_numbers.size();
             ++i)
          {
            setups.push_back(parameters.cell_setup(i));
            setups.back().checkpoint_directory = checkpoint_directory();
            setups.back().checkpoint_interval =
              parameters.shear.run.checkpoint_interval;
            setups.back().stop_requested = [] { return stop_requested(); };
          }
        RunningCells running(log());
        if (!context.quiet && is_root())
          for (auto &s : setups)
            s.on_record = [&running, total = s.cell.shear_strain](
                            const coupling::CellTask &t, double e) {
              running.report(t, e, total);
            };
        return coupling::run_campaign(
          table,
          [&setups](const coupling::CellTask &task) {
            return coupling::run_shear_cell(setups[task.key.i_index], task);
          },
          o);
      }

      void
      finish(const coupling::CampaignReport &report)
      {
        log() << "calibrate: " << report.ran << " cells run in "
              << duration(report.seconds) << " (" << report.skipped
              << " already done, " << report.failed << " failed)" << std::endl;
        if (report.pending > 0)
          {
            log() << "calibrate: " << report.pending
                  << " cells still to run: continue with --resume" << std::endl;
            return;
          }
        const auto fits = coupling::calibrate(table, parameters.campaign.fits);
        coupling::write_table(table_file(), table);
        coupling::write_text_atomically(context.output.file("table.csv"),
                                        coupling::table_csv(table));
        const std::string info = coupling::table_info(table);
        coupling::write_text_atomically(context.output.file("fits.txt"), info);
        log() << info;
        for (const auto &f : fits)
          if (!f.ok)
            std::cerr << "cohflow calibrate: warning: fit " << f.name << ": "
                      << f.message << std::endl;
        if (parameters.campaign.figures)
          {
            const auto problem =
              coupling::write_figures(table, context.output.path());
            if (!problem.empty())
              std::cerr << "cohflow calibrate: warning: no figures: " << problem
                        << std::endl;
          }
      }
    };

    class CalibrateVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "calibrate";
      }

      std::vector<std::string>
      owned_files() const override
      {
        return {"table.h5",
                "table.csv",
                "fits.txt",
                "figures.dat",
                "fig*.gp",
                "fig*.png",
                "cells/"};
      }

      std::string
      summary() const override
      {
        return "calibration campaign: shear cells over a grid of (I, eta), "
               "the rheology table, the fits and the paper's figures";
      }

      bool
      can_resume() const override
      {
        return true;
      }

      /// Every cell is in the table and the fits are written (finish());
      /// a campaign whose cells all ran but which stopped before its fits
      /// were written resumes to write them.
      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        try
          {
            const auto table_file = output.file(table_name);
            if (!std::filesystem::exists(table_file) ||
                !std::filesystem::exists(output.file("fits.txt")))
              return false;
            const auto table = coupling::read_table(table_file);
            return table.runs().size() == table.n_cells();
          }
        catch (const std::exception &)
          {
            return false; // the resume says what is wrong with the table
          }
      }

      bool
      stops_on_signal() const override
      {
        return true;
      }

      void
      add_options(CLI::App &sub) override
      {
        sub
          .add_option("-j,--jobs",
                      jobs,
                      "cells at once on this process (overrides Campaign/"
                      "Number of threads)")
          ->check(CLI::Range(1u, 1024u));
        sub
          .add_option("--max-cells",
                      max_cells,
                      "stop after this many cells in this session (the "
                      "table stays resumable)")
          ->check(CLI::Range(std::size_t(1), std::size_t(1) << 40));
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        CalibrateParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
        parameters.refuse_what_calibrate_ignores(prm);
      }

      int
      run(const RunContext &context) override
      {
        const unsigned int threads =
          jobs > 0 ? jobs : parameters.campaign.threads;
        Calibration calibration(parameters, context, threads, max_cells);
        return calibration.execute();
      }

    private:
      CalibrateParameters parameters;
      unsigned int        jobs      = 0;
      std::size_t         max_cells = 0;
    };
  } // namespace

  std::unique_ptr<Verb>
  make_calibrate_verb()
  {
    return std::make_unique<CalibrateVerb>();
  }
} // namespace cohflow::apps
