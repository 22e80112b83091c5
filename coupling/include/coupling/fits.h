#pragma once

// Fits of the paper's closed forms to a rheology table, by weighted
// nonlinear least squares (Eigen's Levenberg-Marquardt, unsupported module,
// with a central-difference Jacobian). Every fit uses each cell's MEASURED
// I and eta (velocity-profile slope, measured p), never the grid targets,
// and weights each point by 1/se^2 with se its standard error. q/p is the
// ratio of the time-averaged q and p throughout (shear_run.h).
//
//   mu(I)   = mu1 + (mu2 - mu1)/(1 + I0/I)                 (P6), eta = 0
//   c/p     = (q/p - sin phi')/cos phi',  sin phi' = mu(I)   (P4)
//   Ic      = I / sqrt(1 + alpha eta)                       (P7)
//   c/p     = k0 eta / (1 - beta ln(1 - Ic))                (P8), eta > 0
//   nu      = nu_max(eta) (1 - b Ic),  nu_max = nu_max0/(1 + eta/eta0)
//
// c/p uses the consistent form of (P4): the paper's printed eq. (5),
// (q/p)/cos phi' - mu, gives c != 0 at eta = 0 (design.md section 4).
// The paper does not give f(Ic) of nu = nu_max f(Ic); the linear
// dilatancy 1 - b Ic is our choice, fitted jointly with nu_max0 and eta0.
//
// alpha is chosen by the best collapse of c/p: the alpha that minimises
// the weighted chi^2 of the (k0, beta) fit, found by a scan of
// [0, alpha_max] and a golden-section refinement of the best bracket.
//
// Parameter errors are 1 sigma from the covariance (J^T W J)^-1 at the
// optimum, scaled by the reduced chi^2 (so that they reflect the actual
// scatter when the model or the standard errors are off). For the collapse,
// a final joint LM fit of (k0, beta, alpha) started at the collapse optimum
// gives the covariance with alpha's correlations included.

#include <coupling/rheology.h>
#include <coupling/rheology_table.h>

#include <cstddef>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// One measured point: measured I and eta, the value and its standard
  /// error (the weight is 1/sigma^2).
  struct FitPoint
  {
    double inertial_number = 0;
    double adhesion_index  = 0;
    double value           = 0;
    double sigma           = 0;
  };

  struct FitResult
  {
    bool ok = false; ///< converged, finite and every parameter determined
    bool converged = false; ///< the minimizer converged to finite values
    std::string                  message;
    std::vector<FittedParameter> parameters;
    double                       chi_squared = 0;
    std::size_t                  n_points    = 0;
    std::size_t                  dof         = 0; ///< n_points - parameters

    double
    reduced_chi_squared() const
    {
      return dof > 0 ? chi_squared / dof : 0.0;
    }

    /// Throws std::out_of_range for an unknown name.
    const FittedParameter &
    operator[](const std::string &name) const;

    FitSummary
    summary(const std::string &name) const;
  };

  // --- the closed forms
  double
  mu_of_i(double mu1, double mu2, double i0, double inertial_number);

  double
  cohesive_inertial_number(double inertial_number,
                           double adhesion_index,
                           double alpha);

  /// (P8); NaN for Ic >= 1.
  double
  cohesion_law(double k0,
               double beta,
               double cohesive_inertial_number,
               double adhesion_index);

  // --- the fits (points with a non-finite or non-positive sigma are
  // refused: ok = false with the reason)
  /// mu1, mu2, I0 from eta = 0 points (value = q/p).
  FitResult
  fit_mu_of_i(const std::vector<FitPoint> &points);

  /// k0, beta at fixed alpha (value = c/p, eta > 0).
  FitResult
  fit_cohesion(const std::vector<FitPoint> &points, double alpha);

  /// k0, beta and the alpha of the best collapse, in [0, alpha_max].
  FitResult
  fit_cohesion_collapse(const std::vector<FitPoint> &points,
                        double                       alpha_max = 1.0);

  /// nu_max0, eta0, b at fixed alpha (value = nu).
  FitResult
  fit_packing_fraction(const std::vector<FitPoint> &points, double alpha);

  struct CalibrationOptions
  {
    /// Also fit points whose status is "not converged" (short test runs);
    /// shear-banded and failed points are never fitted.
    bool   include_not_converged = false;
    double alpha_max             = 1.0;
  };

  /// Runs the fits on @p table: mu(I) from its eta = 0 points, then c/p per
  /// point (stored in the table), then the collapse fit and nu. Stores the
  /// fit summaries "mu_of_I", "cohesion", "packing_fraction" in the table
  /// (a fit without enough points is stored with ok = false and why).
  std::vector<FitSummary>
  calibrate(RheologyTable &table, const CalibrationOptions &options = {});

  /// The fitted closed-form law of @p table as the coefficients of the
  /// registered "cohesive mu(I)" law (rheology.h): mu1, mu2, I0 from
  /// "mu_of_I", k0, beta, alpha from "cohesion". Throws TableError naming
  /// the fit that is missing or failed.
  RheologyCoefficients
  fitted_coefficients(const RheologyTable &table);
} // namespace cohflow::coupling
