#include "flow_curve.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cohflow::continuum
{
  void
  DecreasingRates::tabulate(const coupling::Rheology &law,
                            const double              eps,
                            const double              p_min,
                            const double              p_max)
  {
    constexpr double inf = std::numeric_limits<double>::infinity();
    if (!first_rate.empty() && epsilon == eps)
      return;
    epsilon = eps;
    first_rate.clear();
    if (!(eps > 0))
      return; // no table: at() = 0, no potential search
    // Not queries of the solve (a table law's coverage); a law that refuses
    // a rate (a table outside its range with the error policy) is taken
    // as decreasing there.
    const coupling::UncountedQueries diagnostic(law);
    const auto                       decreases = [&](double rate, double p) {
      try
        {
          return law.viscosity(rate, p, eps).dstress_drate < 0;
        }
      catch (const std::exception &)
        {
          return true;
        }
    };
    p0 = std::max(p_min, 1e-9 * p_max);
    for (double p = p0; p > 0 && p <= 1.2001 * p_max; p *= 1.2)
      {
        double first = inf;
        for (double rate = std::max(1e-2 * eps, 1e-12);
             rate < 1e7 && first == inf;
             rate *= 1.1)
          if (decreases(rate, p))
            first = rate;
        first_rate.push_back(first);
      }
  }

  double
  DecreasingRates::at(const double p) const
  {
    if (first_rate.empty())
      return 0;
    const double      x = std::log(std::max(p, p0) / p0) / std::log(1.2);
    const std::size_t k =
      std::min(static_cast<std::size_t>(x), first_rate.size() - 1);
    const std::size_t k1 = std::min(k + 1, first_rate.size() - 1);
    return std::min(first_rate[k], first_rate[k1]) / 1.1;
  }

  std::string
  diagnose_before_solving(const coupling::Rheology         &law,
                          const coupling::ReferenceProfile &reference)
  {
    if (reference.no_steady_flow)
      return "no steady flow at this angle/width: the driving stress exceeds "
             "tau(I) for every I at some depth (tan(theta) >= mu2 or "
             "m W >= mu2).";
    // Flow curve tau(I) at fixed p along the layer: decreasing where the
    // material shears makes the problem ill-posed; inside a plug it only
    // matters if the plug starts to yield.
    const auto       &points = reference.points;
    const std::size_t stride = std::max<std::size_t>(1, points.size() / 200);
    std::string       sheared, unsheared;
    for (std::size_t i = 0; i < points.size(); i += stride)
      {
        const auto &pt    = points[i];
        const auto  check = law.check_flow_curve(pt.pressure, 1e-5, 1.0, 100);
        if (check.monotone)
          continue;
        std::string &note = pt.plug ? unsheared : sheared;
        if (note.empty())
          note = check.message() + " (at p = " + std::to_string(pt.pressure) +
                 " Pa" + (pt.plug ? ", where the material is unsheared" : "") +
                 "). ";
      }
    std::string notes = sheared + unsheared;
    if (reference.multiple_roots)
      notes += "several inertial numbers balance the stress at some depth. ";
    return notes;
  }
} // namespace cohflow::continuum
