#include <coupling/rheology.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cohflow::coupling
{
  double
  mu_of_I(const RheologyCoefficients &c, double I)
  {
    return c.mu1 + (c.mu2 - c.mu1) * I / (I + c.I0);
  }

  double
  dmu_dI(const RheologyCoefficients &c, double I)
  {
    return (c.mu2 - c.mu1) * c.I0 / ((I + c.I0) * (I + c.I0));
  }

  void
  validate(const GrainProperties &g, const RheologyCoefficients &c)
  {
    auto require = [](bool ok, const std::string &what) {
      if (!ok)
        throw std::invalid_argument(what);
    };
    require(g.diameter > 0, "grain diameter must be > 0");
    require(g.density > 0, "grain density must be > 0");
    require(g.adhesion_force >= 0, "adhesion force must be >= 0");
    require(c.mu1 >= 0, "mu1 must be >= 0");
    require(c.mu2 > c.mu1, "mu2 must be > mu1 (mu(I) increases with I)");
    require(c.mu2 < 1,
            "mu2 must be < 1: mu is sin(phi'), and cos(phi') enters tau");
    require(c.I0 > 0, "I0 must be > 0");
    require(c.cohesion >= 0, "cohesion must be >= 0");
    require(c.k0 >= 0, "k0 must be >= 0");
    require(c.beta >= 0, "beta must be >= 0");
    require(c.alpha >= 0, "alpha must be >= 0");
    require(c.max_cohesive_inertial_number > 0 &&
              c.max_cohesive_inertial_number < 1,
            "the Ic clamp must lie in (0, 1)");
  }

  std::string
  FlowCurveCheck::message() const
  {
    if (monotone)
      return "";
    std::ostringstream out;
    out << "flow curve non-monotone in this range: tau(I) decreases for I in ["
        << first_decreasing_I << ", " << last_decreasing_I
        << "] (min dtau/dI / p = " << min_slope
        << "); steady solutions are not unique there (shear banding)";
    return out.str();
  }

  double
  QueryCoverage::fraction_inside() const
  {
    return n_queries > 0 ? double(n_inside) / n_queries : 1.0;
  }

  double
  QueryCoverage::mean_relative_error() const
  {
    return n_with_error > 0 ? sum_relative_error / n_with_error : 0.0;
  }

  void
  QueryCoverage::merge(const QueryCoverage &o)
  {
    tracked = tracked || o.tracked;
    if (source.empty())
      source = o.source, policy = o.policy, note = o.note;
    n_queries += o.n_queries;
    n_inside += o.n_inside;
    n_below_I += o.n_below_I;
    n_above_I += o.n_above_I;
    n_below_eta += o.n_below_eta;
    n_above_eta += o.n_above_eta;
    n_flagged += o.n_flagged;
    min_I   = std::min(min_I, o.min_I);
    max_I   = std::max(max_I, o.max_I);
    min_eta = std::min(min_eta, o.min_eta);
    max_eta = std::max(max_eta, o.max_eta);
    n_with_error += o.n_with_error;
    sum_relative_error += o.sum_relative_error;
    max_relative_error = std::max(max_relative_error, o.max_relative_error);
  }

  std::string
  QueryCoverage::message() const
  {
    std::ostringstream out;
    if (tracked && n_inside < n_queries)
      out << 100 * (1 - fraction_inside()) << " % of the " << n_queries
          << " rheology queries fell outside " << source << " (I below "
          << n_below_I << ", above " << n_above_I << "; eta below "
          << n_below_eta << ", above " << n_above_eta << "; queried I in ["
          << min_I << ", " << max_I << "], eta in [" << min_eta << ", "
          << max_eta << "]) and got: " << policy << ". ";
    if (tracked && n_flagged > 0)
      out << n_flagged << " queries used flagged (not ok) table points. ";
    out << note;
    std::string s = out.str();
    while (!s.empty() && s.back() == ' ')
      s.pop_back();
    return s;
  }

  std::string
  QueryCoverage::to_text() const
  {
    std::ostringstream out;
    out << "rheology queries (" << source << "): " << n_queries << ", "
        << 100 * fraction_inside() << " % inside; queried I in [" << min_I
        << ", " << max_I << "], eta in [" << min_eta << ", " << max_eta
        << "]; outside: " << policy << "\n"
        << "relative stress standard error (inside queries): max "
        << max_relative_error << ", mean " << mean_relative_error() << "\n";
    return out.str();
  }

  std::string
  QueryCoverage::to_json() const
  {
    auto quoted = [](const std::string &s) {
      std::string q = "\"";
      for (char c : s)
        q +=
          (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      return q + "\"";
    };
    std::ostringstream out;
    out << std::setprecision(10) << "{\n"
        << "  \"source\": " << quoted(source) << ",\n"
        << "  \"out_of_range\": " << quoted(policy) << ",\n"
        << "  \"queries\": " << n_queries << ",\n"
        << "  \"inside\": " << n_inside << ",\n"
        << "  \"fraction_inside\": " << fraction_inside() << ",\n"
        << "  \"below_I\": " << n_below_I << ",\n"
        << "  \"above_I\": " << n_above_I << ",\n"
        << "  \"below_eta\": " << n_below_eta << ",\n"
        << "  \"above_eta\": " << n_above_eta << ",\n"
        << "  \"flagged\": " << n_flagged << ",\n"
        << "  \"min_I\": " << min_I << ",\n"
        << "  \"max_I\": " << max_I << ",\n"
        << "  \"min_eta\": " << min_eta << ",\n"
        << "  \"max_eta\": " << max_eta << ",\n"
        << "  \"queries_with_error\": " << n_with_error << ",\n"
        << "  \"max_relative_stress_error\": " << max_relative_error << ",\n"
        << "  \"mean_relative_stress_error\": " << mean_relative_error()
        << ",\n"
        << "  \"note\": " << quoted(note) << "\n"
        << "}\n";
    return out.str();
  }

  Rheology::Rheology(const GrainProperties &grains)
    : grain(grains)
  {}

  double
  Rheology::inertial_number(double gammadot, double p) const
  {
    return std::abs(gammadot) * grain.diameter * std::sqrt(grain.density / p);
  }

  double
  Rheology::shear_rate(double I, double p) const
  {
    return I / grain.diameter * std::sqrt(p / grain.density);
  }

  StressState
  Rheology::at_shear_rate(double gammadot, double p) const
  {
    return at_inertial_number(inertial_number(gammadot, p), p);
  }

  double
  Rheology::dtau_drate(const StressState &state, double p) const
  {
    return state.dtau_dI * grain.diameter * std::sqrt(grain.density / p);
  }

  double
  Rheology::yield_stress(double p) const
  {
    return at_inertial_number(0, p).shear_stress;
  }

  ViscosityState
  Rheology::viscosity(double gammadot, double p, double epsilon) const
  {
    ViscosityState v;
    const double   g   = std::abs(gammadot);
    v.regularized_rate = std::sqrt(g * g + epsilon * epsilon);
    const double gr    = v.regularized_rate;
    v.stress           = at_shear_rate(gr, p);
    const double tau   = v.stress.shear_stress;
    const double dtau  = dtau_drate(v.stress, p);
    v.viscosity        = tau / gr;
    // eta(gr) = tau(gr)/gr, gr'(g) = g/gr.
    const double deta_dgr = (dtau * gr - tau) / (gr * gr);
    v.dviscosity_drate    = deta_dgr * g / gr;
    v.dstress_drate       = v.viscosity + g * v.dviscosity_drate;
    return v;
  }

  FlowCurveCheck
  Rheology::check_flow_curve(double       p,
                             double       I_min,
                             double       I_max,
                             unsigned int n) const
  {
    // Non-monotone means that tau decreases over a nonzero range of I: two
    // consecutive scan points with dtau/dI < 0, so that tau falls across
    // the scan interval between them (to the scan's resolution). A single
    // point with a negative slope (between increasing neighbours, or the
    // end point I_max alone) is not an interval: it would be reported as
    // "I in [a, a]", and it is not reported (its slope still counts in
    // min_slope). The range reported runs from the first such interval's
    // start to the last one's end.
    const UncountedQueries diagnostic(*this);
    FlowCurveCheck         check;
    const double ratio = std::log(I_max / I_min) / std::max(1u, n - 1);
    bool         previous_decreasing = false;
    double       previous_I          = 0;
    for (unsigned int i = 0; i < n; ++i)
      {
        const double      I     = I_min * std::exp(ratio * i);
        const StressState s     = at_inertial_number(I, p);
        const double      slope = s.dtau_dI / p;
        check.ic_clamped        = check.ic_clamped || s.ic_clamped;
        check.min_slope = i == 0 ? slope : std::min(check.min_slope, slope);
        const bool decreasing = slope < 0;
        if (decreasing && previous_decreasing)
          {
            if (check.monotone)
              check.first_decreasing_I = previous_I;
            check.monotone          = false;
            check.last_decreasing_I = I;
          }
        previous_decreasing = decreasing;
        previous_I          = I;
      }
    return check;
  }

  FlowCurveCheck
  Rheology::check_flow_curve_at_adhesion_index(double       eta,
                                               double       I_min,
                                               double       I_max,
                                               unsigned int n) const
  {
    if (grain.adhesion_force <= 0 || eta <= 0)
      return check_flow_curve(1.0, I_min, I_max, n);
    return check_flow_curve(grain.adhesion_force / (eta * grain.diameter),
                            I_min,
                            I_max,
                            n);
  }
} // namespace cohflow::coupling
