#pragma once

// `cohflow flow` with Rheology/Model = on the fly: the continuum solve and
// the DEM cells it asks for, round after round (docs/on_the_fly.md).
//
// A round solves the flow with the oracle of coupling/on_the_fly.h over
// the table as it is, gathers the cells its queries asked for (all ranks),
// runs them as one batch through the campaign machinery (threads; the MPI
// task farm under mpirun) into the persistent table (every finished cell
// written at once: a killed run loses no cell and recomputes none), and
// goes on. Stopping rule: a round whose queries asked for no cell — every
// query answered from the table within the tolerance, or on cells that
// cannot be improved (noisy with every replica run, failed, banded: said
// in warnings) — is the last; the table did not change after its solve,
// so its profile is the answer. Refused midway: a tolerance below the
// cells' noise; stopped: Maximum rounds, a signal.

#include <continuum/flow_summary.h>
#include <coupling/campaign.h>
#include <coupling/campaign_cell.h>
#include <coupling/on_the_fly.h>
#include <coupling/rheology_table.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "flow_parameters.h"
#include "verb.h"

namespace cohflow::apps
{
  class OnTheFlyCalibration
  {
  public:
    OnTheFlyCalibration(const FlowParameters &parameters,
                        const RunContext     &context);

    /// The process exit code: 0 settled and converged, 1 not (said why on
    /// stderr), 130/143 interrupted.
    int
    run();

  private:
    struct Round
    {
      coupling::OracleCounts counts;
      double                 profile_change    = 0;
      std::size_t            cells_requested   = 0;
      std::size_t            cells_run         = 0;
      double                 cells_cpu_seconds = 0;
    };

    const FlowParameters                 &parameters;
    const OnTheFlyParameters             &settings;
    const RunContext                     &context;
    std::filesystem::path                 table_file;
    coupling::RheologyTable               table;
    std::unique_ptr<coupling::Rheology>   truth; ///< closed-form micro
    std::vector<coupling::ShearCellSetup> setups;
    std::vector<Round>                    rounds;
    std::string                           outcome;
    bool                                  interrupted = false;

    std::ostream &
    log() const;
    void
    open_table();
    coupling::CellRunner
    cell_runner();
    std::string
    noise_refusal() const;
    std::string
    too_noisy(const coupling::OracleCounts &counts) const;
    std::size_t
    run_cells(const std::vector<coupling::CellKey> &keys);
    void
    record_converged_queries(const coupling::OnTheFlyRheology &law,
                             const continuum::FlowSummary     &summary) const;
    void
    report_round(const Round &round, std::size_t n) const;
    std::string
    rounds_json() const;
    /// on_the_fly.json, written by rank 0; collective.
    void
    write_rounds() const;
    int
    finish(const continuum::FlowSummary     &summary,
           const coupling::OnTheFlyRheology &law);
    int
    stop(const std::string &why);
  };
} // namespace cohflow::apps
