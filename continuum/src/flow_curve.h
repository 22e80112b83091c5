#pragma once

// What the solver asks of the flow curve tau(gammadot) at the scene's
// pressures, apart from the assembly: where it stops increasing (the line
// search's convexity bound) and whether it is well posed at all (the
// checks before solving). Plain C++.

#include <coupling/rheology.h>
#include <coupling/rheology_analytic.h>

#include <string>
#include <vector>

namespace cohflow::continuum
{
  /// The smallest rate with d tau_reg / d gammadot < 0 on a log grid of
  /// rates (factor 1.1, from far inside a plug to I ~ 1e4 at the pressure
  /// floor) at pressures p0 1.2^k over the scene's range; infinity where
  /// the curve increases at every rate.
  class DecreasingRates
  {
  public:
    /// Tabulates for @p epsilon (kept if it already is), over pressures
    /// [p_min, p_max].
    void
    tabulate(const coupling::Rheology &law,
             double                    epsilon,
             double                    p_min,
             double                    p_max);

    /// Conservative between grid pressures and rates: the smaller of the
    /// two bracketing pressures' values, one rate step lower; 0 when
    /// nothing is tabulated (epsilon = 0).
    double
    at(double p) const;

  private:
    std::vector<double> first_rate;
    double              p0 = 0, epsilon = 0;
  };

  /// Cases with no steady state or an ill-posed flow curve, found from the
  /// scene's reference profile before any work: "" when all is well.
  std::string
  diagnose_before_solving(const coupling::Rheology         &law,
                          const coupling::ReferenceProfile &reference);
} // namespace cohflow::continuum
