#include "on_the_fly_flow.h"

#include <deal.II/base/mpi.h>

#include <continuum/collective.h>
#include <continuum/flow_solver.h>
#include <coupling/campaign_cell.h>
#include <coupling/json.h>
#include <coupling/on_the_fly.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_registry.h>
#include <coupling/version.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "interrupt.h"
#include "progress.h"

namespace cohflow::apps
{
  namespace
  {
    using dealii::Utilities::MPI::this_mpi_process;

    bool
    is_root()
    {
      return this_mpi_process(MPI_COMM_WORLD) == 0;
    }

    /// The union of every rank's keys (each rank saw its cells' queries).
    std::vector<coupling::CellKey>
    all_ranks(const std::vector<coupling::CellKey> &mine)
    {
      std::vector<unsigned long long> flat;
      for (const auto &k : mine)
        flat.insert(flat.end(), {k.i_index, k.eta_index, k.replica});
      std::set<coupling::CellKey> all;
      for (const auto &v :
           dealii::Utilities::MPI::all_gather(MPI_COMM_WORLD, flat))
        for (std::size_t n = 0; n + 2 < v.size(); n += 3)
          all.insert({v[n], v[n + 1], v[n + 2]});
      return {all.begin(), all.end()};
    }

    coupling::OracleCounts
    summed(const coupling::OracleCounts &c)
    {
      using dealii::Utilities::MPI::max;
      using dealii::Utilities::MPI::sum;
      const MPI_Comm         w = MPI_COMM_WORLD;
      coupling::OracleCounts s;
      s.queries                = sum(c.queries, w);
      s.from_table             = sum(c.from_table, w);
      s.missing                = sum(c.missing, w);
      s.replicas_requested     = sum(c.replicas_requested, w);
      s.noisy                  = sum(c.noisy, w);
      s.unresolved             = sum(c.unresolved, w);
      s.outside_grid           = sum(c.outside_grid, w);
      s.largest_error_answered = max(c.largest_error_answered, w);
      return s;
    }

    /// Relative L2 difference of two profiles on the same mesh.
    double
    profile_change(const std::vector<continuum::ProfilePoint> &a,
                   const std::vector<continuum::ProfilePoint> &b)
    {
      if (a.size() != b.size() || a.empty())
        return std::numeric_limits<double>::quiet_NaN();
      double d2 = 0, n2 = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
        {
          d2 += (a[k].u - b[k].u) * (a[k].u - b[k].u);
          n2 += b[k].u * b[k].u;
        }
      return n2 > 0 ? std::sqrt(d2 / n2) : 0.0;
    }
  } // namespace

  OnTheFlyCalibration::OnTheFlyCalibration(const FlowParameters &parameters,
                                           const RunContext     &context)
    : parameters(parameters)
    , settings(parameters.on_the_fly)
    , context(context)
    , table_file(parameters.rheology.table.file)
  {}

  std::ostream &
  OnTheFlyCalibration::log() const
  {
    static std::ostringstream sink;
    if (context.quiet || !is_root())
      {
        sink.str("");
        return sink;
      }
    return std::cout;
  }

  void
  OnTheFlyCalibration::open_table()
  {
    const auto &c       = settings.micro_cell.campaign;
    const auto material = coupling::material_of(settings.micro_cell.shear.cell);
    if (std::filesystem::exists(table_file))
      {
        table = coupling::read_table(table_file);
        if (table.inertial_numbers() != c.inertial_numbers ||
            table.adhesion_indices() != c.adhesion_indices ||
            table.n_replicas() != c.replicas ||
            table.provenance.base_seed != settings.micro_cell.shear.cell.seed)
          throw coupling::OutputError(
            "the grid of '" + table_file.string() +
            "' (I, eta, replicas, seed) differs from Micro cell/Campaign's: "
            "give another Rheology/Table file, or the grid it was made with");
        if (table.provenance.material)
          coupling::require_same_material(*table.provenance.material,
                                          "table",
                                          material,
                                          "Micro cell",
                                          "add cells to '" +
                                            table_file.string() + "'");
        log() << "on the fly: " << table_file.string() << " has "
              << table.runs().size() << " of " << table.n_cells() << " cells"
              << std::endl;
        return;
      }
    table = settings.micro_cell.new_table(settings.micro_cell_text);
    // Rank 0 writes; every rank learns whether it could (the others would
    // go on into the solve's collectives without it).
    continuum::all_ranks_or_none([&] {
      if (is_root())
        coupling::write_table(table_file, table);
    });
    log() << "on the fly: new table " << table_file.string() << " ("
          << c.inertial_numbers.size() << " I x " << c.adhesion_indices.size()
          << " eta x " << c.replicas << " replicas, none run)" << std::endl;
  }

  coupling::CellRunner
  OnTheFlyCalibration::cell_runner()
  {
    if (settings.micro_model == "closed form")
      {
        auto p = parameters.rheology_parameters();
        p.coefficients.mu1 += settings.closed_form_shift;
        p.coefficients.mu2 += settings.closed_form_shift;
        truth = coupling::create_rheology("cohesive mu(I)", p);
        return [this](const coupling::CellTask &task) {
          return coupling::closed_form_cell(*truth,
                                            task,
                                            settings.closed_form_error);
        };
      }
    setups.clear();
    const auto &c = settings.micro_cell.campaign;
    for (std::size_t i = 0; i < c.inertial_numbers.size(); ++i)
      {
        setups.push_back(settings.micro_cell.cell_setup(i));
        setups.back().checkpoint_directory = context.output.file("cells");
        setups.back().checkpoint_interval =
          settings.micro_cell.shear.run.checkpoint_interval;
        setups.back().stop_requested = [] { return stop_requested(); };
      }
    std::filesystem::create_directories(context.output.file("cells"));
    return [this](const coupling::CellTask &task) {
      return coupling::run_shear_cell(setups[task.key.i_index], task);
    };
  }

  /// The DEM noise of the cells run so far against the tolerance: the
  /// median relative standard error of q/p over the ok cells, over the
  /// square root of the replicas (the best a node can get). Empty if the
  /// tolerance is above it.
  std::string
  OnTheFlyCalibration::noise_refusal() const
  {
    std::vector<double> relative;
    for (const auto &run : table.runs())
      if (run.status == coupling::CellStatus::ok)
        if (const auto q = run.values.find("q_over_p");
            q != run.values.end() && q->second.mean > 0 &&
            std::isfinite(q->second.standard_error))
          relative.push_back(q->second.standard_error / q->second.mean);
    if (relative.empty())
      return "";
    std::nth_element(relative.begin(),
                     relative.begin() + relative.size() / 2,
                     relative.end());
    const double noise =
      relative[relative.size() / 2] / std::sqrt(double(table.n_replicas()));
    if (noise <= settings.tolerance)
      return "";
    std::ostringstream out;
    out << "On the fly/Tolerance = " << settings.tolerance
        << " is below the DEM noise level " << noise
        << " (median relative standard error of q/p over the "
        << relative.size() << " ok cells, over sqrt(" << table.n_replicas()
        << " replicas)): no table can answer within it; raise the "
           "Tolerance, or Micro cell/Run/Shear strain or Campaign/Replicas";
    return out.str();
  }

  /// Queries above the tolerance with every replica run: the noise, if it
  /// explains it, else the interpolation.
  std::string
  OnTheFlyCalibration::too_noisy(const coupling::OracleCounts &c) const
  {
    if (const auto refusal = noise_refusal(); !refusal.empty())
      return refusal;
    return std::to_string(c.noisy) +
           " queries of the converged flow have error estimates above "
           "On the fly/Tolerance = " +
           std::to_string(settings.tolerance) +
           " with every replica run: the interpolation between the grid's "
           "nodes (refine Micro cell/Campaign/Inertial numbers) or the "
           "cells' noise there (more Replicas or Shear strain)";
  }

  std::size_t
  OnTheFlyCalibration::run_cells(const std::vector<coupling::CellKey> &keys)
  {
    const std::set<coupling::CellKey> wanted(keys.begin(), keys.end());
    coupling::CampaignOptions         o;
    o.threads = settings.micro_cell.campaign.threads;
    o.wanted  = [&wanted](const coupling::CellKey &k) {
      return wanted.count(k) > 0;
    };
    o.persist = [this](const coupling::RheologyTable &t) {
      coupling::write_table(table_file, t);
    };
    o.stop_requested = [] { return stop_requested(); };
    o.progress       = [this](const coupling::CampaignProgress &p) {
      log() << "  cell " << p.done_now
            << ": I = " << p.last->target_inertial_number
            << ", eta = " << p.last->target_adhesion_index << ", "
            << coupling::to_string(p.last->status) << ", "
            << std::setprecision(3) << p.last->cpu_seconds << " CPU s, ETA "
            << duration(p.eta) << std::endl;
    };
    const std::size_t before = table.runs().size();
    const auto        report = coupling::run_campaign(table, cell_runner(), o);
    // Every rank continues with rank 0's table (the one persisted).
    MPI_Barrier(MPI_COMM_WORLD);
    if (!is_root())
      table = coupling::read_table(table_file);
    if (dealii::Utilities::MPI::max(unsigned(report.interrupted > 0 ||
                                             report.pending > 0),
                                    MPI_COMM_WORLD))
      interrupted = true;
    return table.runs().size() - before;
  }

  std::string
  OnTheFlyCalibration::rounds_json() const
  {
    using coupling::json::number;
    std::ostringstream out;
    out << "{\n  \"format\": \"cohflow on-the-fly calibration\",\n"
        << "  \"table\": " << coupling::json::quoted(table_file.string())
        << ",\n  \"tolerance\": " << number(settings.tolerance)
        << ",\n  \"micro_model\": "
        << coupling::json::quoted(settings.micro_model)
        << ",\n  \"cells_in_table\": " << table.runs().size()
        << ",\n  \"grid_cells\": " << table.n_cells() << ",\n  \"rounds\": [";
    for (std::size_t r = 0; r < rounds.size(); ++r)
      {
        const auto &x = rounds[r];
        out << (r ? "," : "") << "\n    {\"round\": " << r + 1
            << ", \"queries\": " << x.counts.queries
            << ", \"from_table\": " << x.counts.from_table
            << ", \"missing\": " << x.counts.missing
            << ", \"replicas_requested\": " << x.counts.replicas_requested
            << ", \"noisy\": " << x.counts.noisy
            << ", \"unresolved\": " << x.counts.unresolved
            << ", \"outside_grid\": " << x.counts.outside_grid
            << ", \"largest_error_answered\": "
            << number(x.counts.largest_error_answered)
            << ", \"profile_change\": " << number(x.profile_change)
            << ", \"cells_requested\": " << x.cells_requested
            << ", \"cells_run\": " << x.cells_run
            << ", \"cells_cpu_seconds\": " << number(x.cells_cpu_seconds)
            << "}";
      }
    out << "\n  ],\n  \"cells\": [";
    for (std::size_t k = 0; k < table.runs().size(); ++k)
      {
        const auto &run = table.runs()[k];
        out << (k ? "," : "")
            << "\n    {\"I\": " << number(run.target_inertial_number)
            << ", \"eta\": " << number(run.target_adhesion_index)
            << ", \"replica\": " << run.key.replica << ", \"status\": "
            << coupling::json::quoted(coupling::to_string(run.status))
            << ", \"cpu_seconds\": " << number(run.cpu_seconds) << "}";
      }
    out << "\n  ],\n  \"outcome\": " << coupling::json::quoted(outcome)
        << "\n}\n";
    return out.str();
  }

  /// What the converged flow needs: the law's queries at the profile's
  /// states (the strip's profile holds every state of a plane or chute).
  void
  OnTheFlyCalibration::record_converged_queries(
    const coupling::OnTheFlyRheology &law,
    const continuum::FlowSummary     &summary) const
  {
    law.record_requests(true);
    if (!is_root())
      return; // the profile is every rank's: rank 0 asks (pending is shared)
    for (const auto &point : summary.profile)
      if (point.pressure > 0 && std::isfinite(point.I))
        law.at_inertial_number(point.I, point.pressure);
  }

  void
  OnTheFlyCalibration::report_round(const Round &round, std::size_t n) const
  {
    const auto &c = round.counts;
    log() << "on the fly: round " << n << ": " << c.queries << " queries, "
          << c.from_table << " from the table (largest error "
          << std::setprecision(3) << c.largest_error_answered << "), "
          << c.missing << " waiting for a cell, " << c.replicas_requested
          << " for a replica, " << c.noisy << " noisy, " << c.unresolved
          << " on unusable cells, " << c.outside_grid
          << " outside the grid (clamped)";
    if (std::isfinite(round.profile_change))
      log() << "; profile changed by " << round.profile_change;
    log() << std::endl;
  }

  int
  OnTheFlyCalibration::run()
  {
    open_table();
    std::vector<continuum::ProfilePoint> previous;
    for (unsigned int n = 1; n <= settings.max_rounds; ++n)
      {
        coupling::OnTheFlyRheology law(parameters.grains.grains,
                                       table,
                                       parameters.law,
                                       settings.tolerance,
                                       table_file.string());
        law.record_requests(false);
        continuum::FlowSolver solver(parameters.problem(), law);
        const auto summary = solver.run({context.output.path(), true, true});
        if (!summary.converged)
          {
            // Its state is not the flow's: the cells it would ask for
            // are not the ones the flow needs.
            Round round;
            round.counts = summed(law.counts());
            rounds.push_back(round);
            return stop("the solve of round " + std::to_string(n) +
                        " did not converge, so it cannot say which cells "
                        "the flow needs: " +
                        summary.diagnosis);
          }
        record_converged_queries(law, summary);
        Round round;
        round.counts          = summed(law.counts());
        round.profile_change  = profile_change(summary.profile, previous);
        previous              = summary.profile;
        const auto pending    = all_ranks(law.pending());
        round.cells_requested = pending.size();
        report_round(round, n);
        if (pending.empty())
          {
            rounds.push_back(round);
            if (round.counts.noisy > 0)
              return stop(too_noisy(round.counts));
            return finish(summary, law);
          }
        if (const auto refusal = noise_refusal(); !refusal.empty())
          {
            rounds.push_back(round);
            return stop(refusal);
          }
        log() << "on the fly: running " << pending.size() << " cells ("
              << settings.micro_model << ")" << std::endl;
        const std::size_t runs_before = table.runs().size();
        round.cells_run               = run_cells(pending);
        for (std::size_t k = runs_before; k < table.runs().size(); ++k)
          round.cells_cpu_seconds += table.runs()[k].cpu_seconds;
        rounds.push_back(round);
        if (interrupted)
          return stop("interrupted; the finished cells are in " +
                      table_file.string() + ": continue with --resume");
      }
    return stop("the table did not settle in " +
                std::to_string(settings.max_rounds) +
                " rounds (On the fly/Maximum rounds): the last solve still "
                "asked for cells");
  }

  int
  OnTheFlyCalibration::finish(const continuum::FlowSummary     &summary,
                              const coupling::OnTheFlyRheology &law)
  {
    const auto unusable = law.unusable();
    outcome             = unusable.empty() ?
                            "settled: every query answered from the table" :
                            "settled, with queries on unusable cells";
    write_rounds();
    std::size_t cells = 0;
    double      cpu   = 0;
    for (const auto &r : rounds)
      {
        cells += r.cells_run;
        cpu += r.cells_cpu_seconds;
      }
    log() << "on the fly: settled after " << rounds.size() << " rounds; "
          << cells << " cells run (" << cpu << " CPU s), "
          << table.runs().size() << " of the grid's " << table.n_cells()
          << " in " << table_file.string() << "; surface velocity "
          << summary.surface_velocity << " m/s" << std::endl;
    if (is_root())
      for (const auto &[key, reason] : unusable)
        std::cerr << "cohflow flow: warning: on the fly: cell I = "
                  << table.inertial_numbers()[key.i_index]
                  << ", eta = " << table.adhesion_indices()[key.eta_index]
                  << " is not usable (" << reason
                  << "); the queries on it were answered from the table "
                     "around it"
                  << std::endl;
    if (!summary.converged && is_root())
      std::cerr << "cohflow flow: not converged: " << summary.diagnosis
                << std::endl;
    if (!unusable.empty() && is_root())
      std::cerr << "cohflow flow: on the fly: "
                << rounds.back().counts.unresolved
                << " queries of the converged flow rest on unusable cells "
                   "(above): not a calibrated result"
                << std::endl;
    return summary.converged && unusable.empty() ? 0 : 1;
  }

  int
  OnTheFlyCalibration::stop(const std::string &why)
  {
    outcome = why;
    write_rounds();
    if (is_root())
      std::cerr << "cohflow flow: on the fly: " << why << std::endl;
    return interrupted ? interrupted_exit_code() : 1;
  }

  void
  OnTheFlyCalibration::write_rounds() const
  {
    // Rank 0 writes; a failed write stops every rank with its reason.
    continuum::all_ranks_or_none([&] {
      if (is_root())
        coupling::write_text_atomically(context.output.file("on_the_fly.json"),
                                        rounds_json());
    });
  }
} // namespace cohflow::apps
