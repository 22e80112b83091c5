#pragma once

// The "DEM table" law: tau(I, p) = p (q/p)(I, eta), eta = fc/(p d), read
// from a cohflow rheology table (rheology_table.h, docs/rheology_table.md).
//
// Interpolation (docs/flow.md, "DEM table"):
//   in x = ln I  monotone piecewise-cubic Hermite (Steffen 1990) per eta
//                row: C1, no overshoot, monotone where the data are, local
//                extrema only at nodes; third order for smooth data;
//   in eta       linear between rows (second order; the Newton solver
//                differentiates in I at fixed p only, so C0 in eta is
//                enough).
// The nodes are the grid's target (I, eta); the points' measured I and eta
// are compared with them and a large offset is reported.
// Usable points: status ok, not converged or shear band (the latter two
// flagged: queries using them are counted); failed / not run / missing q/p
// are holes, and a row is interpolated over its remaining points (at least
// two, else it is dropped).
// Outside the covered region a query follows the OutOfRangePolicy; every
// query is counted (QueryCoverage). The standard error of q/p at a query
// propagates the points' standard errors through the (bi)linear weights of
// the stencil, se^2 = sum w_k^2 se_k^2 (independent points).

#include <coupling/rheology.h>
#include <coupling/rheology_registry.h>
#include <coupling/rheology_table.h>

#include <cstddef>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cohflow::coupling
{
  /// A query outside the table under OutOfRangePolicy::error.
  class TableRangeError : public std::domain_error
  {
  public:
    using std::domain_error::domain_error;
  };

  /// Monotone piecewise-cubic Hermite interpolation of y(x) (Steffen, A&A
  /// 239, 443, 1990): the node slopes are the parabola through three
  /// neighbours, limited to twice the smaller adjacent secant and set to 0
  /// where the secants change sign.
  class MonotoneCubic
  {
  public:
    MonotoneCubic() = default;
    /// Throws std::invalid_argument for fewer than two nodes, sizes that
    /// differ, or x not strictly increasing.
    MonotoneCubic(std::vector<double> x, std::vector<double> y);

    double
    front() const
    {
      return xs.front();
    }
    double
    back() const
    {
      return xs.back();
    }

    /// Interval k (x_k <= x <= x_{k+1}) and t = (x - x_k)/(x_{k+1} - x_k)
    /// for x clamped into [front(), back()].
    std::pair<std::size_t, double>
    locate(double x) const;

    /// y(x) and y'(x) for x in [front(), back()] (clamped).
    std::pair<double, double>
    value_and_derivative(double x) const;

    const std::vector<double> &
    slopes() const
    {
      return ms;
    }

  private:
    std::vector<double> xs, ys, ms;
  };

  /// The interpolated table at one (I, eta), clamped into the covered
  /// region; the flags say where the query was.
  struct TableSample
  {
    double q_over_p = 0;
    double dq_dI    = 0; ///< d(q/p)/dI at fixed eta (0 where I is clamped)
    /// Propagated standard error of q/p (NaN if a point has none).
    double standard_error = 0;
    bool   below_I = false, above_I = false;
    bool   below_eta = false, above_eta = false;
    bool   flagged = false; ///< a not-ok point carries weight

    bool
    inside() const
    {
      return !(below_I || above_I || below_eta || above_eta);
    }
  };

  /// A row of the table whose q/p decreases with I at fixed eta.
  struct TableRowCheck
  {
    double         adhesion_index = 0;
    FlowCurveCheck check; ///< from the data's secants (min_slope: d(q/p)/dI)
    /// Largest decrease between neighbours in units of its standard error
    /// sqrt(se_k^2 + se_{k+1}^2); below ~2 it may be noise.
    double largest_drop_in_errors = 0;
  };

  class TabulatedRheology : public Rheology
  {
  public:
    /// @p source names the table in messages (its file). Throws TableError
    /// (naming @p source) when no row has two usable points, or when
    /// @p policy is closed form and the table has no usable fits.
    TabulatedRheology(const GrainProperties      &grains,
                      const RheologyTable        &table,
                      OutOfRangePolicy            policy,
                      const std::string          &source,
                      const RheologyCoefficients &fallback_coefficients = {});

    std::string
    name() const override
    {
      return "DEM table";
    }

    std::optional<GrainMaterial>
    material() const override
    {
      return table_material;
    }

    bool
    measured() const override
    {
      return true;
    }

    bool
    cohesive() const override
    {
      return grain.adhesion_force > 0;
    }

    StressState
    at_inertial_number(double I, double p) const override;

    /// The table's fitted closed form if it has one, else the coefficients
    /// it was built with (only the default references of the flow solver
    /// for fc = 0 use them).
    const RheologyCoefficients &
    coefficients() const override
    {
      return coeff;
    }

    QueryCoverage
    coverage() const override;

    void
    reset_coverage() const override;

    void
    pause_counting() const override;

    void
    resume_counting() const override;

    /// Whether the table has a usable fitted closed form (mu_of_I and
    /// cohesion fits), which coefficients() then returns.
    bool
    has_fitted_law() const
    {
      return fitted;
    }

    /// Interpolation at (I, eta) clamped into the table; not counted.
    TableSample
    sample(double I, double eta) const;

    /// Covered range of the eta rows and of I (union over the rows).
    std::pair<double, double>
    adhesion_index_range() const;
    std::pair<double, double>
    inertial_number_range() const;

    /// Rows whose data decrease with I (empty: monotone table).
    const std::vector<TableRowCheck> &
    non_monotone_rows() const
    {
      return decreasing_rows;
    }

    /// A sentence about the table itself ("" if nothing): dropped rows,
    /// non-monotone rows, measured I/eta far from the grid.
    const std::string &
    table_note() const
    {
      return note;
    }

  private:
    struct Row
    {
      double              eta = 0;
      MonotoneCubic       curve; ///< q/p over ln I
      std::vector<double> standard_error;
      std::vector<bool>   flagged;
    };

    std::vector<Row>             rows;
    OutOfRangePolicy             policy;
    std::string                  source, note;
    RheologyCoefficients         coeff;
    std::unique_ptr<Rheology>    closed_form;
    std::vector<TableRowCheck>   decreasing_rows;
    bool                         fitted = false;
    std::optional<GrainMaterial> table_material;
    mutable std::mutex           mutex;
    mutable int                  paused = 0; ///< nested pauses
    mutable QueryCoverage        counts;
  };

  /// The "DEM table" law of the registry: reads parameters.table.file
  /// (TableError naming it when missing, foreign or unusable).
  std::unique_ptr<Rheology>
  make_tabulated_rheology(const RheologyParameters &parameters);

  /// parameters.table.file, or TableError saying that law @p law needs one.
  const std::filesystem::path &
  required_table_file(const RheologyParameters &parameters,
                      const std::string        &law);

  /// A table in the cohflow format holding the closed-form "cohesive mu(I)"
  /// law with coefficients @p c at the grid points (NOT DEM data: for tests
  /// and scenes until a campaign table is shipped). One ok replica per
  /// point, measured I and eta equal to the targets, q/p and c/p exact with
  /// standard error (and std) @p relative_error times the value, fits
  /// "mu_of_I" and "cohesion" holding @p c with zero errors. The provenance
  /// says all this.
  RheologyTable
  closed_form_table(const RheologyCoefficients &c,
                    std::vector<double>         inertial_numbers,
                    std::vector<double>         adhesion_indices,
                    double                      relative_error);

  /// n values from @p a to @p b, evenly spaced in log (a, b > 0) or not.
  std::vector<double>
  spaced(double a, double b, std::size_t n, bool logarithmic);
} // namespace cohflow::coupling
