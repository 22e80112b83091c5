#pragma once

// The constitutive law of dense (cohesive) granular flow, queried at a
// shear rate and a pressure, with the derivatives a Newton solver needs.
// No deal.II here: the continuum solver and the DEM calibration both use it.
//
// Conventions (design §4, paper eqs. 4-8):
//   I   = gammadot d sqrt(rho_s / p)               inertial number
//   mu  = sin phi'(I) = mu1 + (mu2 - mu1)/(1 + I0/I)    (P6)
//   eta = fc / (p d)                                adhesion index (P3)
//   Ic  = I / sqrt(1 + alpha eta)                   (P7)
//   c/p = k0 eta / (1 - beta ln(1 - Ic))            (P8)
//   tau = p sin phi' + c cos phi'                   (P4, the consistent form)
// The paper's (P5) prints "- mu(I)" after dividing by cos phi'; taken
// literally it gives c != 0 at eta = 0, so we use (P4) as written.

#include <coupling/material.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// Grain-scale constants that turn (gammadot, p) into (I, eta).
  struct GrainProperties
  {
    double diameter = 1e-3; ///< d [m]
    double density  = 2500; ///< rho_s [kg/m^3]
    /// Adhesion force fc between two grains. The calibration is 2D, where
    /// fc is a force per unit length [N/m] and eta = fc/(p d) is
    /// dimensionless; fc/d is the cohesive stress scale. 0: no adhesion.
    double adhesion_force = 0;
  };

  /// Coefficients of the closed-form laws (paper defaults).
  struct RheologyCoefficients
  {
    double mu1 = 0.29; ///< quasi-static friction, eq. 6
    double mu2 = 0.80; ///< limiting friction at large I, eq. 6
    double I0  = 0.19; ///< eq. 6
    /// Constant cohesion c [Pa] of the "constant cohesion" law.
    double cohesion = 0;
    double k0       = 0.02; ///< c/(p eta) at I -> 0, eq. 8
    double beta     = 6.4;  ///< eq. 8
    double alpha    = 0.08; ///< eq. 7
    /// Ic is clamped to this value: eq. 8 diverges at Ic = 1.
    double max_cohesive_inertial_number = 1 - 1e-6;
  };

  /// Everything a law returns at one state.
  struct StressState
  {
    double inertial_number          = 0;     ///< I
    double adhesion_index           = 0;     ///< eta = fc/(p d)
    double cohesive_inertial_number = 0;     ///< Ic
    double friction                 = 0;     ///< mu(I) = sin phi'
    double cohesion                 = 0;     ///< c [Pa]
    double shear_stress             = 0;     ///< tau [Pa]
    double dtau_dI                  = 0;     ///< at fixed p [Pa]
    bool   ic_clamped               = false; ///< Ic hit the clamp
  };

  /// Regularized effective viscosity, eta_eff = tau(gr, p) / gr with
  /// gr = sqrt(gammadot^2 + epsilon^2), and its derivatives.
  struct ViscosityState
  {
    StressState stress;               ///< evaluated at the regularized rate gr
    double      regularized_rate = 0; ///< gr [1/s]
    double      viscosity        = 0; ///< eta_eff [Pa s]
    double      dviscosity_drate = 0; ///< d eta_eff / d gammadot [Pa s^2]
    /// d(eta_eff gammadot)/d gammadot: the tangent of the regularized flow
    /// curve. Negative where the flow curve decreases (ill-posed).
    double dstress_drate = 0;
  };

  /// Result of scanning a flow curve tau(I) at fixed p for monotonicity.
  struct FlowCurveCheck
  {
    bool   monotone           = true;
    double first_decreasing_I = 0; ///< start of the first decreasing range
    double last_decreasing_I  = 0; ///< end of the last decreasing range
    double min_slope          = 0; ///< min dtau/dI / p over the scan
    bool   ic_clamped         = false;
    /// "" when monotone, else a sentence for the user.
    std::string
    message() const;
  };

  /// What a law with a bounded domain (a table) was asked since its last
  /// reset_coverage(): where the queries fell and how uncertain the answers
  /// were. Closed-form laws track nothing (tracked = false). Counts add up
  /// over MPI ranks (merge()).
  struct QueryCoverage
  {
    bool          tracked = false;
    std::string   source; ///< what the law reads (e.g. the table file)
    std::string   policy; ///< what a query outside the domain gets
    std::uint64_t n_queries = 0;
    std::uint64_t n_inside  = 0; ///< inside the domain in I and eta
    /// Outside in each direction (a query may be outside in two).
    std::uint64_t n_below_I = 0, n_above_I = 0;
    std::uint64_t n_below_eta = 0, n_above_eta = 0;
    /// Inside, but interpolated from a flagged (not ok) point.
    std::uint64_t n_flagged = 0;
    /// Range of the queries (I and eta = fc/(p d) as asked).
    double min_I   = std::numeric_limits<double>::infinity();
    double max_I   = -std::numeric_limits<double>::infinity();
    double min_eta = std::numeric_limits<double>::infinity();
    double max_eta = -std::numeric_limits<double>::infinity();
    /// Relative standard error of the stress, se(tau)/tau, over the inside
    /// queries whose data have a standard error.
    std::uint64_t n_with_error       = 0;
    double        sum_relative_error = 0;
    double        max_relative_error = 0;
    /// About the law's data themselves (non-monotone rows, ...), "" if none.
    std::string note;

    double
    fraction_inside() const;
    double
    mean_relative_error() const;
    /// Adds the counts and widens the ranges (@p o from another rank).
    void
    merge(const QueryCoverage &o);
    /// "" when every query was inside and the note is empty; else
    /// sentences for the user.
    std::string
    message() const;
    /// Two readable lines (queries, inside fraction, ranges, errors).
    std::string
    to_text() const;
    /// One JSON object with every field above.
    std::string
    to_json() const;
  };

  /// Abstract rheology. Implementations give tau(I, p) and dtau/dI; the
  /// shear-rate form and the regularized viscosity are derived here once.
  class Rheology
  {
  public:
    explicit Rheology(const GrainProperties &grains);
    virtual ~Rheology() = default;

    /// The name under which the law is registered.
    virtual std::string
    name() const = 0;

    /// Whether the law evaluates any cohesive term (effects on demand).
    virtual bool
    cohesive() const = 0;

    /// tau and dtau/dI at inertial number @p I >= 0 and pressure @p p > 0.
    virtual StressState
    at_inertial_number(double I, double p) const = 0;

    /// Coefficients of eq. 6 (every law here has a mu(I) part).
    virtual const RheologyCoefficients &
    coefficients() const = 0;

    const GrainProperties &
    grains() const
    {
      return grain;
    }

    /// The material whose DEM measurements the law comes from (grains,
    /// adhesion rule and break distance): a table's, if it records one;
    /// empty for a closed form with chosen coefficients.
    virtual std::optional<GrainMaterial>
    material() const
    {
      return std::nullopt;
    }

    /// Whether the law comes from DEM measurements (a table): then an
    /// empty material() means the table does not record it.
    virtual bool
    measured() const
    {
      return false;
    }

    /// Queries since the last reset (tracked = false for closed forms).
    virtual QueryCoverage
    coverage() const
    {
      return {};
    }

    /// Forgets the queries so far.
    virtual void
    reset_coverage() const
    {}

    /// Diagnostics (check_flow_curve(), the reference profiles of
    /// rheology_analytic.h) do not count as queries: they pause the count
    /// with an UncountedQueries guard, so that coverage() describes what a
    /// solver asked. Nested pauses add up.
    virtual void
    pause_counting() const
    {}
    virtual void
    resume_counting() const
    {}

    /// I = gammadot d sqrt(rho_s/p).
    double
    inertial_number(double gammadot, double p) const;

    /// gammadot = (I/d) sqrt(p/rho_s).
    double
    shear_rate(double I, double p) const;

    /// tau at (gammadot, p); dtau_dI is still with respect to I.
    StressState
    at_shear_rate(double gammadot, double p) const;

    /// dtau/dgammadot at fixed p.
    double
    dtau_drate(const StressState &state, double p) const;

    /// The yield stress tau(I = 0, p): below it the material does not flow.
    double
    yield_stress(double p) const;

    /// Regularized effective viscosity at (gammadot, p) with epsilon > 0.
    ViscosityState
    viscosity(double gammadot, double p, double epsilon) const;

    /// Scans tau(I) at fixed @p p on @p n log-spaced points in
    /// [I_min, I_max] and reports where it decreases.
    FlowCurveCheck
    check_flow_curve(double       p,
                     double       I_min = 1e-5,
                     double       I_max = 1.0,
                     unsigned int n     = 400) const;

    /// The same scan at a fixed adhesion index @p eta (p = fc/(eta d)).
    /// For a law without adhesion the pressure does not matter.
    FlowCurveCheck
    check_flow_curve_at_adhesion_index(double       eta,
                                       double       I_min = 1e-5,
                                       double       I_max = 1.0,
                                       unsigned int n     = 400) const;

  protected:
    GrainProperties grain;
  };

  /// Pauses the query count of a law for its lifetime.
  class UncountedQueries
  {
  public:
    explicit UncountedQueries(const Rheology &law)
      : law(law)
    {
      law.pause_counting();
    }
    ~UncountedQueries()
    {
      law.resume_counting();
    }
    UncountedQueries(const UncountedQueries &) = delete;
    UncountedQueries &
    operator=(const UncountedQueries &) = delete;

  private:
    const Rheology &law;
  };

  /// mu(I) of eq. 6 and its derivative.
  double
  mu_of_I(const RheologyCoefficients &c, double I);
  double
  dmu_dI(const RheologyCoefficients &c, double I);

  /// Throws std::invalid_argument naming the first coefficient or grain
  /// property that is unphysical (e.g. mu2 <= mu1, mu2 >= 1, d <= 0).
  void
  validate(const GrainProperties &grains, const RheologyCoefficients &c);
} // namespace cohflow::coupling
