#pragma once

// What accuracy costs: the points of an error-against-CPU-time study
// (`cohflow bench`, docs/accuracy.md), their errors and the Pareto front.
//
// Error model. Against a reference point (the most accurate setting the
// study affords), a point's bias is its value minus the reference's, and
// what one run of that setting gets wrong is its total error
// sqrt(bias^2 + se^2) (its bias and its own noise); the reference's own
// standard error says how well a bias is resolved. A quantity a run
// reports as an error already (a continuum solve against its closed-form
// reference) is its own total error, without noise.

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// A measured value and its standard error (0 for an exact one).
  struct MeasuredValue
  {
    double value          = 0;
    double standard_error = 0;
  };

  /// A point's error in one quantity, relative to the reference value's
  /// magnitude (for a reported error: the value itself, no noise).
  struct PointError
  {
    double bias            = 0; ///< (value - reference) / |reference|
    double noise           = 0; ///< own standard error / |reference|
    double reference_noise = 0; ///< reference's standard error / |ref|
    double total           = 0; ///< sqrt(bias^2 + noise^2)
    /// Whether the bias stands out of both noises (|bias| > 2 sigma).
    bool resolved = false;
  };

  PointError
  error_against(const MeasuredValue &point, const MeasuredValue &reference);

  PointError
  reported_error(const MeasuredValue &point);

  /// The indices of the points that no other point beats: none costs no
  /// more and errs no more, one of the two strictly. Points with a
  /// non-finite cost or error are never on it. In order of cost.
  std::vector<std::size_t>
  pareto_front(const std::vector<double> &cost,
               const std::vector<double> &error);

  struct AccuracyPoint
  {
    std::string                label; ///< its setting, e.g. "h=5e-3 tol=1e-4"
    double                     cpu_seconds = 0;
    std::vector<MeasuredValue> values; ///< one per study quantity
    /// Why the run's result is not to be trusted (a shear band, no steady
    /// state, a solve that did not converge); empty: none. A flagged point
    /// is reported and drawn but never on the front.
    std::string flag;
  };

  struct AccuracyStudy
  {
    std::string              title;
    std::vector<std::string> quantities;
    /// The index of the reference point, or none: every value is a
    /// reported error.
    static constexpr std::size_t reported  = std::size_t(-1);
    std::size_t                  reference = reported;
    std::vector<AccuracyPoint>   points;

    /// One quantity's errors, point by point.
    std::vector<PointError>
    errors(std::size_t quantity) const;
  };

  /// One row per point and quantity: the setting, CPU s, the value, its
  /// standard error, bias, noise, reference noise, total error, resolved,
  /// on the front, flag. '#' lines say what the reference is.
  std::string
  accuracy_csv(const AccuracyStudy &study);

  /// One PNG per quantity, `<stem>_<quantity>.png` in @p directory: total
  /// error against CPU s on log axes, every point labelled by its setting,
  /// the front drawn through. Returns the problems (empty: all drawn).
  std::vector<std::string>
  write_accuracy_plots(const std::filesystem::path &directory,
                       const std::string           &stem,
                       const AccuracyStudy         &study);
} // namespace cohflow::coupling
