#include <coupling/fits.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// A model in internal parameters (positive ones are fitted as their
    /// logarithm so that LM cannot step them through zero).
    struct Model
    {
      std::vector<std::string> names;
      std::vector<bool>        logarithmic; ///< internal = log(external)
      std::function<double(const Eigen::VectorXd &external, const FitPoint &)>
        evaluate;

      Eigen::VectorXd
      external(const Eigen::VectorXd &internal) const
      {
        Eigen::VectorXd x = internal;
        for (int k = 0; k < x.size(); ++k)
          if (logarithmic[k])
            x[k] = std::exp(internal[k]);
        return x;
      }

      Eigen::VectorXd
      internal(const Eigen::VectorXd &external) const
      {
        Eigen::VectorXd x = external;
        for (int k = 0; k < x.size(); ++k)
          if (logarithmic[k])
            x[k] = std::log(external[k]);
        return x;
      }
    };

    /// Weighted residuals (model - value)/sigma, in Eigen's functor form.
    struct Residuals
    {
      using Scalar = double;
      enum
      {
        InputsAtCompileTime = Eigen::Dynamic,
        ValuesAtCompileTime = Eigen::Dynamic
      };
      using InputType    = Eigen::VectorXd;
      using ValueType    = Eigen::VectorXd;
      using JacobianType = Eigen::MatrixXd;

      const Model                 *model;
      const std::vector<FitPoint> *points;

      int
      inputs() const
      {
        return int(model->names.size());
      }
      int
      values() const
      {
        return int(points->size());
      }

      int
      operator()(const Eigen::VectorXd &internal, Eigen::VectorXd &r) const
      {
        const Eigen::VectorXd x = model->external(internal);
        for (std::size_t k = 0; k < points->size(); ++k)
          {
            const auto  &p = (*points)[k];
            const double m = model->evaluate(x, p);
            // A model outside its domain (Ic >= 1) gets a large finite
            // residual: LM then steps back instead of failing on a NaN.
            r[int(k)] = std::isfinite(m) ? (m - p.value) / p.sigma : 1e6;
          }
        return 0;
      }
    };

    std::string
    check_points(const std::vector<FitPoint> &points, std::size_t n_params)
    {
      for (const auto &p : points)
        if (!(std::isfinite(p.sigma) && p.sigma > 0) ||
            !std::isfinite(p.value) || !std::isfinite(p.inertial_number) ||
            !std::isfinite(p.adhesion_index))
          return "a point has a non-finite value or a non-positive standard "
                 "error";
      if (points.size() <= n_params)
        {
          std::ostringstream out;
          out << points.size() << " points for " << n_params
              << " parameters: too few";
          return out.str();
        }
      return "";
    }

    /// Central-difference Jacobian of the weighted residuals.
    Eigen::MatrixXd
    jacobian(const Residuals &f, const Eigen::VectorXd &x)
    {
      Eigen::MatrixXd J(f.values(), f.inputs());
      Eigen::VectorXd rp(f.values()), rm(f.values());
      for (int k = 0; k < f.inputs(); ++k)
        {
          const double    h  = 1e-6 * std::max(1.0, std::abs(x[k]));
          Eigen::VectorXd xp = x, xm = x;
          xp[k] += h;
          xm[k] -= h;
          f(xp, rp);
          f(xm, rm);
          J.col(k) = (rp - rm) / (2 * h);
        }
      return J;
    }

    FitResult
    least_squares(const Model                 &model,
                  const std::vector<FitPoint> &points,
                  const Eigen::VectorXd       &start)
    {
      FitResult result;
      result.n_points = points.size();
      if (const auto problem = check_points(points, model.names.size());
          !problem.empty())
        {
          result.message = problem;
          return result;
        }
      result.dof = points.size() - model.names.size();

      Residuals                                         f{&model, &points};
      Eigen::NumericalDiff<Residuals, Eigen::Central>   diff(f);
      Eigen::LevenbergMarquardt<decltype(diff), double> lm(diff);
      lm.parameters.xtol   = 1e-12;
      lm.parameters.ftol   = 1e-12;
      lm.parameters.maxfev = 20000;
      Eigen::VectorXd x    = model.internal(start);
      const auto      info = lm.minimize(x);

      Eigen::VectorXd r(f.values());
      f(x, r);
      result.chi_squared        = r.squaredNorm();
      const Eigen::MatrixXd J   = jacobian(f, x);
      const Eigen::MatrixXd JtJ = J.transpose() * J;
      const double scale = std::max(1e-300, result.reduced_chi_squared());
      const Eigen::MatrixXd cov = JtJ.inverse() * scale;
      const Eigen::VectorXd ext = model.external(x);
      for (std::size_t k = 0; k < model.names.size(); ++k)
        {
          const double sd_internal = std::sqrt(cov(k, k));
          // Delta method through the log transform: d exp(u) = exp(u) du.
          const double sd =
            model.logarithmic[k] ? ext[k] * sd_internal : sd_internal;
          result.parameters.push_back({model.names[k], ext[k], sd});
        }
      const bool converged =
        info == Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall ||
        info == Eigen::LevenbergMarquardtSpace::RelativeErrorTooSmall ||
        info ==
          Eigen::LevenbergMarquardtSpace::RelativeErrorAndReductionTooSmall ||
        info == Eigen::LevenbergMarquardtSpace::CosinusTooSmall ||
        info == Eigen::LevenbergMarquardtSpace::XtolTooSmall ||
        info == Eigen::LevenbergMarquardtSpace::FtolTooSmall ||
        info == Eigen::LevenbergMarquardtSpace::GtolTooSmall;
      const bool finite =
        std::all_of(result.parameters.begin(),
                    result.parameters.end(),
                    [](const auto &p) {
                      return std::isfinite(p.value) && std::isfinite(p.error);
                    });
      result.converged =
        converged && finite && std::isfinite(result.chi_squared);
      result.ok = result.converged;
      std::ostringstream out;
      out << (result.ok ? "converged" : "did not converge") << " (LM status "
          << int(info) << ", " << lm.nfev << " evaluations)";
      // A parameter whose 1-sigma error exceeds its value is not determined
      // by the data (e.g. mu2 and I0 when the I range is too narrow): the
      // curve may still describe the data, the parameters cannot be used.
      for (const auto &p : result.parameters)
        if (result.ok && !(p.error < std::abs(p.value)))
          {
            result.ok = false;
            out << "; " << p.name << " is not determined by the data (error "
                << p.error << " > |" << p.value << "|)";
          }
      result.message = out.str();
      return result;
    }

    /// Whether @p name is the only parameter the fit calls undetermined
    /// (its error above its value) and nothing else went wrong.
    bool
    undetermined_only(const FitResult &fit, const std::string &name)
    {
      for (const auto &p : fit.parameters)
        if (!(p.error < std::abs(p.value)) && p.name != name)
          return false;
      return fit.converged;
    }

    double
    median_inertial_number(const std::vector<FitPoint> &points)
    {
      std::vector<double> i;
      for (const auto &p : points)
        i.push_back(p.inertial_number);
      std::nth_element(i.begin(), i.begin() + i.size() / 2, i.end());
      return i.empty() ? 0.1 : i[i.size() / 2];
    }

    FitResult
    fail(const std::string &why)
    {
      FitResult r;
      r.message = why;
      return r;
    }
  } // namespace

  const FittedParameter &
  FitResult::operator[](const std::string &name) const
  {
    for (const auto &p : parameters)
      if (p.name == name)
        return p;
    throw std::out_of_range("no fitted parameter '" + name + "'");
  }

  FitSummary
  FitResult::summary(const std::string &name) const
  {
    return {name, ok, message, parameters, reduced_chi_squared(), n_points};
  }

  double
  mu_of_i(double mu1, double mu2, double i0, double inertial_number)
  {
    return mu1 + (mu2 - mu1) / (1 + i0 / inertial_number);
  }

  double
  cohesive_inertial_number(double inertial_number,
                           double adhesion_index,
                           double alpha)
  {
    return inertial_number / std::sqrt(1 + alpha * adhesion_index);
  }

  double
  cohesion_law(double k0, double beta, double ic, double adhesion_index)
  {
    if (!(ic < 1))
      return nan;
    return k0 * adhesion_index / (1 - beta * std::log(1 - ic));
  }

  FitResult
  fit_mu_of_i(const std::vector<FitPoint> &points)
  {
    Model m{{"mu1", "mu2", "I0"},
            {false, false, true},
            [](const Eigen::VectorXd &x, const FitPoint &p) {
              return mu_of_i(x[0], x[1], x[2], p.inertial_number);
            }};
    if (points.empty())
      return fail("no eta = 0 points");
    double lo = 1e300, hi = -1e300;
    for (const auto &p : points)
      lo = std::min(lo, p.value), hi = std::max(hi, p.value);
    Eigen::VectorXd start(3);
    start << lo, hi + 0.1, median_inertial_number(points);
    return least_squares(m, points, start);
  }

  FitResult
  fit_cohesion(const std::vector<FitPoint> &points, double alpha)
  {
    Model m{{"k0", "beta"},
            {false, false},
            [alpha](const Eigen::VectorXd &x, const FitPoint &p) {
              const double ic = cohesive_inertial_number(p.inertial_number,
                                                         p.adhesion_index,
                                                         alpha);
              return cohesion_law(x[0], x[1], ic, p.adhesion_index);
            }};
    if (points.empty())
      return fail("no eta > 0 points");
    double k0 = 0;
    for (const auto &p : points)
      k0 = std::max(k0, p.value / std::max(1e-12, p.adhesion_index));
    Eigen::VectorXd start(2);
    start << k0, 1.0;
    return least_squares(m, points, start);
  }

  FitResult
  fit_cohesion_collapse(const std::vector<FitPoint> &points, double alpha_max)
  {
    const auto chi2 = [&](double alpha) {
      const auto r = fit_cohesion(points, alpha);
      return r.ok ? r.chi_squared : 1e300;
    };
    // Scan, then golden-section search inside the best bracket.
    const int           n_scan = 20;
    std::vector<double> a(n_scan + 1), c(n_scan + 1);
    for (int k = 0; k <= n_scan; ++k)
      a[k] = alpha_max * k / n_scan, c[k] = chi2(a[k]);
    const int best = int(std::min_element(c.begin(), c.end()) - c.begin());
    if (c[best] >= 1e300)
      return fit_cohesion(points, 0.0); // reports why
    double lo = a[std::max(0, best - 1)], hi = a[std::min(n_scan, best + 1)];
    const double g  = (std::sqrt(5.0) - 1) / 2;
    double       x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double       f1 = chi2(x1), f2 = chi2(x2);
    while (hi - lo > 1e-7 * std::max(1.0, alpha_max))
      if (f1 < f2)
        hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = chi2(x1);
      else
        lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = chi2(x2);
    double alpha = 0.5 * (lo + hi);
    if (c[best] < chi2(alpha))
      alpha = a[best]; // the optimum sits on the scan (e.g. alpha = 0)

    // Polish (k0, beta, alpha) jointly from the collapse optimum: the same
    // minimum, and the full covariance (k0, beta correlate with alpha).
    const FitResult at = fit_cohesion(points, alpha);
    if (!at.ok)
      return at;
    Model           joint{{"k0", "beta", "alpha"},
                {false, false, false},
                [](const Eigen::VectorXd &x, const FitPoint &p) {
                  const double ic =
                    cohesive_inertial_number(p.inertial_number,
                                             p.adhesion_index,
                                             std::max(0.0, x[2]));
                  return cohesion_law(x[0], x[1], ic, p.adhesion_index);
                }};
    Eigen::VectorXd start(3);
    start << at["k0"].value, at["beta"].value, alpha;
    FitResult  result = least_squares(joint, points, start);
    const bool left_optimum =
      !(result.chi_squared <= at.chi_squared * (1 + 1e-9));
    if (left_optimum && !result.parameters.empty())
      {
        result.ok = false;
        result.message += "; the joint polish left the collapse optimum";
      }
    // The collapse optimum with alpha undetermined, when the joint fit
    // cannot say more.
    const auto undetermined = [&](const std::string &why) {
      FitResult bounded = at;
      bounded.ok        = false;
      bounded.dof       = result.dof;
      bounded.parameters.push_back({"alpha", alpha, NAN});
      bounded.message += "; alpha is not determined in [0, " +
                         std::to_string(alpha_max) + "] (" + why + ")";
      return bounded;
    };
    if (result.parameters.empty()) // e.g. three points for three parameters
      return undetermined("joint fit: " + result.message);
    const double a_fit = result["alpha"].value;
    // alpha >= 0 may be consistent with 0 (error above its value): that is
    // a bound, not an undetermined parameter, as long as the data confine
    // it to less than half of its search range; the law at the fitted
    // alpha then describes the data and is usable.
    const double a_error = result["alpha"].error;
    if (!result.ok && result.converged && !left_optimum &&
        !(a_error < std::abs(a_fit)) && undetermined_only(result, "alpha") &&
        a_fit >= 0 && a_error < 0.5 * alpha_max)
      {
        result.ok = true;
        // Replace least_squares' "alpha is not determined (...)" note.
        const std::string note = "; alpha is not determined by the data";
        if (const auto at_note = result.message.find(note);
            at_note != std::string::npos)
          result.message.erase(at_note,
                               result.message.find(')', at_note) + 1 - at_note);
        result.message += "; alpha is consistent with 0 (1-sigma " +
                          std::to_string(a_error) + ")";
      }
    if (!(a_fit >= 0 && a_fit <= alpha_max))
      return undetermined("the joint fit left the range");
    if (result.ok && (a_fit <= 1e-9 || a_fit >= alpha_max))
      result.message += "; alpha at the end of its search range [0, " +
                        std::to_string(alpha_max) + "]";
    return result;
  }

  FitResult
  fit_packing_fraction(const std::vector<FitPoint> &points, double alpha)
  {
    Model m{{"nu_max0", "eta0", "b"},
            {false, true, false},
            [alpha](const Eigen::VectorXd &x, const FitPoint &p) {
              const double ic = cohesive_inertial_number(p.inertial_number,
                                                         p.adhesion_index,
                                                         alpha);
              return x[0] / (1 + p.adhesion_index / x[1]) * (1 - x[2] * ic);
            }};
    if (points.empty())
      return fail("no points");
    double hi = 0;
    for (const auto &p : points)
      hi = std::max(hi, p.value);
    // Without eta > 0 points eta0 is not identifiable: fit nu_max(0) and b
    // alone, and say why eta0 is missing (a cohesionless campaign).
    const bool cohesive =
      std::any_of(points.begin(), points.end(), [](const FitPoint &p) {
        return p.adhesion_index > 0;
      });
    if (!cohesive)
      {
        Model           dry{{"nu_max0", "b"},
                  {false, false},
                  [](const Eigen::VectorXd &x, const FitPoint &p) {
                    return x[0] * (1 - x[1] * p.inertial_number);
                  }};
        Eigen::VectorXd start(2);
        start << hi, 0.5;
        FitResult r = least_squares(dry, points, start);
        r.message += "; eta0 needs eta > 0 points";
        return r;
      }
    Eigen::VectorXd start(3);
    start << hi, 100.0, 0.5;
    return least_squares(m, points, start);
  }

  namespace
  {
    bool
    fittable(CellStatus s, const CalibrationOptions &o)
    {
      return s == CellStatus::ok ||
             (o.include_not_converged && s == CellStatus::not_converged);
    }

    /// Points of @p field with the measured I and eta of each grid point.
    std::vector<FitPoint>
    points_of(const RheologyTable                   &t,
              const std::string                     &field,
              const CalibrationOptions              &o,
              const std::function<bool(double eta)> &select)
    {
      std::vector<FitPoint> out;
      for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
        for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
          {
            const auto p = t.point(i, j);
            if (!fittable(p.status, o) || !select(t.adhesion_indices()[j]))
              continue;
            const auto &e = p.fields.at(field);
            out.push_back({p.fields.at("inertial_number").mean,
                           p.fields.at("adhesion_index").mean,
                           e.mean,
                           e.standard_error});
          }
      return out;
    }

    /// c/p per point from (P4) with sin phi' = mu(measured I). Its errors
    /// are those of q/p over cos phi' (the mu(I) fit's own error is common
    /// to all points and not propagated).
    std::vector<Estimate>
    cohesion_values(const RheologyTable &t, const FitResult &mu)
    {
      std::vector<Estimate> c;
      for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
        for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
          {
            const auto   p       = t.point(i, j);
            const auto   q       = p.fields.at("q_over_p");
            const double s       = mu_of_i(mu["mu1"].value,
                                     mu["mu2"].value,
                                     mu["I0"].value,
                                     p.fields.at("inertial_number").mean);
            const double cos_phi = std::sqrt(std::max(0.0, 1 - s * s));
            c.push_back({(q.mean - s) / cos_phi,
                         q.std / cos_phi,
                         q.standard_error / cos_phi});
          }
      return c;
    }
  } // namespace

  std::vector<FitSummary>
  calibrate(RheologyTable &table, const CalibrationOptions &options)
  {
    std::vector<FitSummary> fits;
    const FitResult         mu =
      fit_mu_of_i(points_of(table, "q_over_p", options, [](double eta) {
        return eta == 0;
      }));
    fits.push_back(mu.summary("mu_of_I"));
    double alpha    = 0;
    bool   collapse = false;
    // c/p needs the mu(I) curve over the data, not determined parameters:
    // a converged fit with finite parameters serves.
    const bool mu_curve =
      std::all_of(mu.parameters.begin(),
                  mu.parameters.end(),
                  [](const auto &p) { return std::isfinite(p.value); }) &&
      !mu.parameters.empty();
    if (mu_curve)
      {
        table.set_cohesion(cohesion_values(table, mu));
        const FitResult coh =
          fit_cohesion_collapse(points_of(table,
                                          "c_over_p",
                                          options,
                                          [](double eta) { return eta > 0; }),
                                options.alpha_max);
        fits.push_back(coh.summary("cohesion"));
        collapse = coh.ok;
        if (coh.ok)
          alpha = coh["alpha"].value;
      }
    else
      fits.push_back(fail("needs the mu(I) fit").summary("cohesion"));
    FitResult nu = fit_packing_fraction(points_of(table,
                                                  "packing_fraction",
                                                  options,
                                                  [](double) { return true; }),
                                        alpha);
    nu.message += collapse ? " (at the collapse's alpha)" :
                             " (with alpha = 0: no collapse fit)";
    fits.push_back(nu.summary("packing_fraction"));
    table.set_fits(fits);
    return fits;
  }
} // namespace cohflow::coupling

namespace cohflow::coupling
{
  namespace
  {
    double
    parameter(const RheologyTable &t,
              const std::string   &fit,
              const std::string   &name)
    {
      const auto f = t.fit(fit);
      if (!f)
        throw TableError("the table has no '" + fit +
                         "' fit: run the fits first");
      if (!f->ok)
        throw TableError("the '" + fit +
                         "' fit of the table failed: " + f->message);
      for (const auto &p : f->parameters)
        if (p.name == name)
          return p.value;
      throw TableError("the '" + fit + "' fit has no parameter '" + name + "'");
    }

    /// A fitted coefficient outside the range the parameter file allows
    /// for it (Rheology/<name>) is refused, naming the fit: a fit marked ok
    /// can still hold NaN or an unphysical value (a hand-edited table, an
    /// older fit), which the flow would otherwise blame on the scene.
    void
    require_in_range(const std::string &fit,
                     const std::string &name,
                     double             value,
                     double             lo,
                     double             hi,
                     bool               lo_open = false)
    {
      if (std::isfinite(value) && (lo_open ? value > lo : value >= lo) &&
          value <= hi)
        return;
      std::ostringstream out;
      out << "the '" << fit << "' fit of the table has " << name << " = "
          << value << ", outside " << (lo_open ? "(" : "[") << lo << ", " << hi
          << (std::isfinite(hi) ? "]" : ")") << " (the range of Rheology/"
          << name << ")";
      throw TableError(out.str());
    }
  } // namespace

  RheologyCoefficients
  fitted_coefficients(const RheologyTable &t)
  {
    RheologyCoefficients c;
    c.mu1                = parameter(t, "mu_of_I", "mu1");
    c.mu2                = parameter(t, "mu_of_I", "mu2");
    c.I0                 = parameter(t, "mu_of_I", "I0");
    c.k0                 = parameter(t, "cohesion", "k0");
    c.beta               = parameter(t, "cohesion", "beta");
    c.alpha              = parameter(t, "cohesion", "alpha");
    constexpr double inf = std::numeric_limits<double>::infinity();
    require_in_range("mu_of_I", "mu1", c.mu1, 0, 1);
    require_in_range("mu_of_I", "mu2", c.mu2, 0, 1);
    require_in_range("mu_of_I", "I0", c.I0, 0, inf, true);
    require_in_range("cohesion", "k0", c.k0, 0, inf);
    require_in_range("cohesion", "beta", c.beta, 0, inf);
    require_in_range("cohesion", "alpha", c.alpha, 0, inf);
    if (!(c.mu2 > c.mu1))
      {
        std::ostringstream out;
        out << "the 'mu_of_I' fit of the table has mu2 = " << c.mu2
            << " <= mu1 = " << c.mu1 << " (mu2 must exceed mu1)";
        throw TableError(out.str());
      }
    return c;
  }
} // namespace cohflow::coupling
