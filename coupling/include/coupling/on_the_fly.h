#pragma once

// On-the-fly calibration's oracle: a rheology that answers a continuum
// solver's queries from a (possibly empty) DEM table where the table is
// good enough there, and records the cells it lacks (docs/on_the_fly.md).
//
// A query (I, p) has eta = fc/(p d). Its stencil is the grid's nodes the
// interpolation at it uses: in ln I the two nodes around it and their
// outer neighbours (the monotone cubic's slopes read them), in eta the two
// rows around it (one where it sits on a row, as eta = 0 does without
// adhesion); outside the grid it is clamped to the grid's edge (counted).
// The interpolation runs over the table completed by the prior law (a
// stated closed form) at the nodes without a cell, so that one continuous
// law answers every query. A query is answered from the table proper when
// every stencil node has an ok cell and the error estimate is below the
// tolerance:
//
//   error = [se(q/p) + |q/p - q/p_linear,I| + |q/p_quad,eta - q/p|]/(q/p),
//
// the DEM noise propagated through the interpolation weights, plus
// estimates of the interpolation error in each direction: the monotone
// cubic in ln I against the linear interpolant between the bracketing
// nodes, and the linear interpolation in eta against the quadratic through
// the two bracketing rows and the next one. Otherwise:
// - a node without a cell yet joins the pending cells (replica 0);
// - an estimate above the tolerance requests the next replica of the
//   stencil's nodes while there are replicas left, else it is "noisy";
// - a node whose cell failed, banded or did not converge makes the query
//   "unresolved" (answered from the table over the remaining points).

#include <coupling/campaign.h>
#include <coupling/rheology.h>
#include <coupling/rheology_table.h>
#include <coupling/rheology_tabulated.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// What the oracle did with the queries of one solve.
  struct OracleCounts
  {
    std::uint64_t queries    = 0;
    std::uint64_t from_table = 0; ///< answered from the table
    std::uint64_t missing    = 0; ///< a stencil node had no cell yet
    /// Error above tolerance: the next replica of the stencil requested.
    std::uint64_t replicas_requested = 0;
    std::uint64_t noisy        = 0; ///< error above tolerance, no replica left
    std::uint64_t unresolved   = 0; ///< a stencil node failed / banded / ...
    std::uint64_t outside_grid = 0; ///< clamped to the grid's edge
    double        largest_error_answered = 0; ///< over the table's answers

    void
    merge(const OracleCounts &o);
  };

  class OnTheFlyRheology : public Rheology
  {
  public:
    /// @p table is read as it is now (the oracle does not change it);
    /// @p prior answers what the table cannot; @p tolerance on the
    /// relative error of q/p; @p source names the table in messages.
    OnTheFlyRheology(const GrainProperties          &grains,
                     const RheologyTable            &table,
                     std::shared_ptr<const Rheology> prior,
                     double                          tolerance,
                     const std::string              &source);

    std::string
    name() const override
    {
      return "on the fly";
    }
    bool
    cohesive() const override
    {
      return grain.adhesion_force > 0;
    }
    StressState
    at_inertial_number(double I, double p) const override;
    const RheologyCoefficients &
    coefficients() const override
    {
      return prior->coefficients();
    }
    std::optional<GrainMaterial>
    material() const override
    {
      return table.provenance.material;
    }
    bool
    measured() const override
    {
      return true;
    }

    /// Whether queries record the cells they lack (default) or only get
    /// their answers: the loop answers a solve's iterations without
    /// recording (an iterate far from the solution asks for cells the
    /// flow never visits) and then records the converged state's queries.
    void
    record_requests(bool on) const;

    /// The cells the recorded queries asked for, in key order.
    std::vector<CellKey>
    pending() const;
    /// Stencil nodes whose cells cannot be used (failed, banded, not
    /// converged), with their status and reason.
    std::map<CellKey, std::string>
    unusable() const;
    OracleCounts
    counts() const;
    /// Whether the table has a usable interpolation at all.
    bool
    has_table_law() const
    {
      return bool(tabulated);
    }

  private:
    struct Stencil
    {
      std::vector<std::size_t> i, eta; ///< bracketing nodes (1 or 2 each)
      /// Every I node the cubic reads: i and their outer neighbours.
      std::vector<std::size_t> i_support;
      double                   t       = 0; ///< position in ln I in [0, 1]
      bool                     outside = false;
    };

    Stencil
    stencil(double I, double eta) const;
    /// The error estimate of the table's answer at (I, eta).
    double
    error_estimate(const Stencil &s, double I, double eta) const;
    /// Asks for the next replica of the stencil's nodes; false if none is
    /// left.
    bool
    request_replicas(const Stencil &s, std::set<CellKey> &asked) const;

    const RheologyTable               &table;
    std::shared_ptr<const Rheology>    prior;
    std::unique_ptr<TabulatedRheology> tabulated;
    double                             tolerance;
    /// Per node (replica ignored): the replicas run, and whether one is
    /// not ok (with its reason).
    std::map<std::pair<std::size_t, std::size_t>, std::size_t> replicas_run;
    std::map<std::pair<std::size_t, std::size_t>, std::string> not_ok;

    mutable std::mutex                     mutex;
    mutable bool                           recording = true;
    mutable std::set<CellKey>              wanted;
    mutable std::map<CellKey, std::string> unusable_nodes;
    mutable OracleCounts                   tally;
  };

  /// A stand-in for a DEM cell that costs nothing: @p law's q/p at the
  /// task's targets (at the pressure that gives its eta with @p law's fc),
  /// with the relative standard error @p relative_error, status ok. For
  /// tests and demonstrations of the oracle, never for results.
  RunRecord
  closed_form_cell(const Rheology &law,
                   const CellTask &task,
                   double          relative_error);
} // namespace cohflow::coupling
