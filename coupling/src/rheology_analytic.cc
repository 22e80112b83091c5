#include <coupling/rheology_analytic.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cohflow::coupling
{
  ShearLayer
  inclined_plane_layer(double depth,
                       double angle,
                       double bulk_density,
                       double gravity)
  {
    const double weight = bulk_density * gravity;
    return {[=](double z) { return weight * std::sin(angle) * (depth - z); },
            [=](double z) { return weight * std::cos(angle) * (depth - z); },
            depth};
  }

  ShearLayer
  vertical_chute_layer(double half_width,
                       double confining_pressure,
                       double bulk_density,
                       double gravity)
  {
    const double weight = bulk_density * gravity;
    return {[=](double s) { return weight * (half_width - s); },
            [=](double) { return confining_pressure; },
            half_width};
  }

  namespace
  {
    struct Root
    {
      double       I       = 0;
      unsigned int n_roots = 0;
      bool         plug    = false;
      bool         found   = false;
    };

    // Stable root of tau(I, p) = sigma: the smallest I where tau - sigma
    // rises through zero.
    Root
    solve_for_I(const Rheology &law, double p, double sigma)
    {
      Root r;
      auto F = [&](double I) {
        return law.at_inertial_number(I, p).shear_stress - sigma;
      };
      if (F(0) >= 0)
        {
          r.plug = r.found = true;
          return r;
        }
      double I_hi = 1;
      while (F(I_hi) < 0 && I_hi < 1e8)
        I_hi *= 4;
      constexpr unsigned int n = 240;
      const double I_lo = 1e-12, step = std::log(I_hi / I_lo) / (n - 1);
      double       a = 0, Fa = F(0);
      bool         bracketed = false;
      double       lo = 0, hi = 0;
      for (unsigned int i = 0; i < n; ++i)
        {
          const double b = I_lo * std::exp(step * i), Fb = F(b);
          if ((Fa < 0) != (Fb < 0))
            {
              ++r.n_roots;
              if (!bracketed && Fa < 0)
                {
                  lo = a, hi = b, bracketed = true;
                }
            }
          a = b, Fa = Fb;
        }
      if (!bracketed)
        return r; // tau(I) < sigma for every I: no steady state
      for (unsigned int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k)
        {
          const double mid       = 0.5 * (lo + hi);
          (F(mid) < 0 ? lo : hi) = mid;
        }
      r.I     = 0.5 * (lo + hi);
      r.found = true;
      return r;
    }
  } // namespace

  ReferenceProfile
  semi_analytic_profile(const Rheology   &law,
                        const ShearLayer &layer,
                        unsigned int      n_intervals,
                        double            pressure_floor)
  {
    const UncountedQueries diagnostic(law); // a reference, not a solve
    ReferenceProfile       profile;
    const double           ds    = layer.length / n_intervals;
    double                 p_max = 0;
    for (unsigned int i = 0; i <= n_intervals; ++i)
      p_max = std::max(p_max, layer.pressure(i * ds));
    const double p_min = pressure_floor * p_max;

    double previous_rate = 0;
    for (unsigned int i = 0; i <= n_intervals; ++i)
      {
        ReferencePoint q;
        q.s             = i * ds;
        q.pressure      = std::max(layer.pressure(q.s), p_min);
        q.stress        = layer.shear_stress(q.s);
        const Root root = solve_for_I(law, q.pressure, q.stress);
        q.I             = root.I;
        q.plug          = root.plug;
        q.n_roots       = root.n_roots;
        profile.multiple_roots |= root.n_roots > 1;
        profile.no_steady_flow |= !root.found;
        profile.flowing |= !root.plug && root.found;
        const double rate = law.shear_rate(q.I, q.pressure);
        q.velocity        = i == 0 ? 0 :
                                     profile.points.back().velocity +
                                0.5 * ds * (rate + previous_rate);
        previous_rate     = rate;
        profile.points.push_back(q);
      }
    for (auto it = profile.points.rbegin();
         it != profile.points.rend() && it->plug;
         ++it)
      profile.plug_thickness = layer.length - it->s;

    std::ostringstream diagnosis;
    if (profile.no_steady_flow)
      diagnosis << "no steady flow: the driving stress exceeds tau(I) for "
                   "every I at some depth. ";
    if (!profile.flowing && !profile.no_steady_flow)
      diagnosis << "no flow: the stress is below the yield stress everywhere "
                   "(plug thicker than the layer). ";
    if (profile.multiple_roots)
      diagnosis << "flow curve non-monotone in this range: several I solve "
                   "tau(I, p) = sigma at some depth; the first rising root is "
                   "taken. ";
    profile.diagnosis = diagnosis.str();
    if (!profile.diagnosis.empty())
      profile.diagnosis.pop_back();
    return profile;
  }

  double
  ReferenceProfile::velocity(double s) const
  {
    if (points.empty())
      return 0;
    if (s <= points.front().s)
      return points.front().velocity;
    if (s >= points.back().s)
      return points.back().velocity;
    const double ds = points[1].s - points[0].s;
    const auto   i  = std::min<std::size_t>(s / ds, points.size() - 2);
    const double t  = (s - points[i].s) / ds;
    return (1 - t) * points[i].velocity + t * points[i + 1].velocity;
  }

  double
  ReferenceProfile::flux() const
  {
    double sum = 0;
    for (std::size_t i = 1; i < points.size(); ++i)
      sum += 0.5 * (points[i].s - points[i - 1].s) *
             (points[i].velocity + points[i - 1].velocity);
    return sum;
  }

  double
  bagnold_inertial_number(const RheologyCoefficients &c, double tan_theta)
  {
    return c.I0 * (tan_theta - c.mu1) / (c.mu2 - tan_theta);
  }

  double
  bagnold_velocity(const RheologyCoefficients &c,
                   const GrainProperties      &grains,
                   double                      depth,
                   double                      angle,
                   double                      packing_fraction,
                   double                      gravity,
                   double                      z)
  {
    const double I = bagnold_inertial_number(c, std::tan(angle));
    return 2. / 3. * I / grains.diameter *
           std::sqrt(packing_fraction * gravity * std::cos(angle)) *
           (std::pow(depth, 1.5) - std::pow(std::max(depth - z, 0.), 1.5));
  }

  double
  constant_cohesion_plug_thickness(double cohesion,
                                   double bulk_density,
                                   double gravity,
                                   double angle,
                                   double mu1)
  {
    return cohesion /
           (bulk_density * gravity * std::cos(angle) * (std::tan(angle) - mu1));
  }

  double
  vertical_chute_velocity(const RheologyCoefficients &c,
                          const GrainProperties      &grains,
                          double                      half_width,
                          double                      confining_pressure,
                          double                      bulk_density,
                          double                      gravity,
                          double                      x)
  {
    const double m  = bulk_density * gravity / confining_pressure;
    const double xc = c.mu1 / m;
    const double ax = std::clamp(std::abs(x), xc, half_width);
    return c.I0 / grains.diameter *
           std::sqrt(confining_pressure / grains.density) *
           ((ax - half_width) +
            (c.mu2 - c.mu1) / m *
              std::log((c.mu2 - m * ax) / (c.mu2 - m * half_width)));
  }
} // namespace cohflow::coupling
