// The scene registry and what scenes share: plain C++, no deal.II.
#include <continuum/flow_scene.h>

#include <algorithm>
#include <cmath>

namespace cohflow::continuum
{
  // The built-in scenes (continuum/src/scenes/).
  std::unique_ptr<FlowScene>
  make_inclined_plane(const FlowGeometry &, const coupling::GrainProperties &);
  std::unique_ptr<FlowScene>
  make_vertical_chute(const FlowGeometry &, const coupling::GrainProperties &);
  std::unique_ptr<FlowScene>
  make_inclined_channel(const FlowGeometry &,
                        const coupling::GrainProperties &);

  namespace
  {
    using SceneFactory =
      std::unique_ptr<FlowScene> (*)(const FlowGeometry &,
                                     const coupling::GrainProperties &);

    struct Entry
    {
      std::string  name;
      std::string  description;
      SceneFactory factory;
    };

    const std::vector<Entry> &
    table()
    {
      static const std::vector<Entry> entries = {
        {"inclined plane",
         "uniform layer of depth h on a rough base at angle theta (1D depth "
         "profile), free surface on top",
         make_inclined_plane},
        {"vertical chute",
         "flow between rough walls at x = +-W under a confining pressure P",
         make_vertical_chute},
        {"inclined channel",
         "cross-section of an inclined channel with rough side walls at y = "
         "+-W and base, free surface on top (adaptive refinement)",
         make_inclined_channel}};
      return entries;
    }
  } // namespace

  FlowDomain
  strip_domain(const Discretization &discretization,
               const double          s_min,
               const double          s_max)
  {
    FlowDomain         d;
    const unsigned int n       = discretization.coarse_cells;
    const unsigned int columns = discretization.periodic_strip ? 2 : 1;
    const double       L       = s_max - s_min;
    d.x_min                    = 0;
    d.x_max =
      columns * L / (n * std::pow(2.0, discretization.global_refinements));
    d.s_min               = s_min;
    d.s_max               = s_max;
    d.cells_x             = columns;
    d.cells_s             = n;
    d.periodic_x          = discretization.periodic_strip;
    d.flux_per_unit_width = true;
    d.refine_rows_only    = true;
    return d;
  }

  FlowScene::FlowScene(const FlowGeometry              &geometry,
                       const coupling::GrainProperties &grains)
    : geometry(geometry)
    , bulk_density(geometry.packing_fraction * grains.density)
  {}

  std::optional<coupling::ShearLayer>
  FlowScene::equilibrium() const
  {
    return std::nullopt;
  }

  SceneReference
  FlowScene::reference(const coupling::Rheology &law,
                       const double              pressure_floor) const
  {
    SceneReference reference;
    if (!equilibrium())
      return reference;
    reference.profile  = semi_analytic_profile(law, pressure_floor);
    reference.plug     = equilibrium_plug(law, *equilibrium());
    reference.name     = "semi-analytic (root bracketing + quadrature)";
    reference.velocity = [profile = reference.profile](double s) {
      return profile.velocity(s);
    };
    return reference;
  }

  // 8000 intervals: the profile's own error (~1e-6) stays far below the
  // finite-element errors it measures.
  coupling::ReferenceProfile
  FlowScene::semi_analytic_profile(const coupling::Rheology &law,
                                   const double pressure_floor) const
  {
    return coupling::semi_analytic_profile(law,
                                           *equilibrium(),
                                           8000,
                                           pressure_floor);
  }

  namespace
  {
    // sigma - tau(0, p) at the distance t from the stress-free end: >= 0
    // where the layer yields.
    double
    yield_margin(const coupling::Rheology   &law,
                 const coupling::ShearLayer &layer,
                 const double                t)
    {
      const double s = layer.length - t;
      return layer.shear_stress(s) - law.yield_stress(layer.pressure(s));
    }
  } // namespace

  // The scan from the end finds the first yielded point: geometrically
  // spaced points t = L 2^-j (j = 52 ... 14) resolve a plug far thinner
  // than any mesh, then 8192 uniform ones (a yielded band narrower than
  // L/8192 inside a plug is passed over: no mesh of the solver resolves it
  // either). The crossing is then bisected until the bracket's ends are
  // adjacent doubles: about 60 halvings.
  Plug
  equilibrium_plug(const coupling::Rheology   &law,
                   const coupling::ShearLayer &layer)
  {
    const coupling::UncountedQueries diagnostic(law);
    const double                     L = layer.length;
    std::vector<double>              scan;
    for (int j = 52; j >= 14; --j)
      scan.push_back(std::ldexp(L, -j));
    constexpr unsigned int n_uniform = 8192;
    for (unsigned int i = 1; i <= n_uniform; ++i)
      scan.push_back(L * i / n_uniform);
    double plug_end = 0; // the last unyielded point, 0: the end itself
    for (const double t : scan)
      {
        if (!(yield_margin(law, layer, t) >= 0))
          {
            plug_end = t;
            continue;
          }
        if (plug_end == 0)
          return {0, true}; // yields right at the end: no plug
        double lo = plug_end, hi = t;
        for (unsigned int k = 0; k < 200; ++k)
          {
            const double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi)
              break;
            (yield_margin(law, layer, mid) >= 0 ? hi : lo) = mid;
          }
        return {0.5 * (lo + hi), true};
      }
    return {L, false};
  }

  namespace
  {
    // The rate at which the regularized stress carries sigma: bisection on
    // [0, hi], the regularized stress being 0 at rest and growing with the
    // rate (bracket widened from the larger of the unregularized rate and
    // epsilon), to 1e-14 relative.
    double
    regularized_rate(const coupling::Rheology &law,
                     const double              p,
                     const double              sigma,
                     const double              rate,
                     const double              epsilon)
    {
      if (!(sigma > 0))
        return 0;
      const auto excess = [&](double g) {
        return law.viscosity(g, p, epsilon).viscosity * g - sigma;
      };
      double lo = 0, hi = 2 * std::max(rate, epsilon);
      for (unsigned int k = 0; k < 200 && excess(hi) < 0; ++k)
        lo = hi, hi *= 2;
      for (unsigned int k = 0; k < 200 && hi - lo > 1e-14 * hi; ++k)
        {
          const double mid            = 0.5 * (lo + hi);
          (excess(mid) < 0 ? lo : hi) = mid;
        }
      return 0.5 * (lo + hi);
    }
  } // namespace

  RegularizationError
  regularization_error(const coupling::Rheology         &law,
                       const coupling::ReferenceProfile &profile,
                       const double                      epsilon)
  {
    const coupling::UncountedQueries diagnostic(law);
    RegularizationError              error;
    const auto                      &points = profile.points;
    if (points.size() < 2 || !(epsilon > 0))
      return error;
    // The reference's own trapezoid rule, so that its quadrature error
    // cancels in the difference.
    double u_reg = 0, previous_rate = 0, difference = 0, norm = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const auto  &q    = points[i];
        const double rate = regularized_rate(
          law, q.pressure, q.stress, law.shear_rate(q.I, q.pressure), epsilon);
        if (i > 0)
          u_reg += 0.5 * (q.s - points[i - 1].s) * (rate + previous_rate);
        previous_rate  = rate;
        const double w = (i > 0 ? q.s - points[i - 1].s : 0) +
                         (i + 1 < points.size() ? points[i + 1].s - q.s : 0);
        difference += w * (u_reg - q.velocity) * (u_reg - q.velocity);
        norm += w * q.velocity * q.velocity;
      }
    if (norm > 0)
      error.l2 = std::sqrt(difference / norm);
    if (points.back().velocity > 0)
      error.at_end = u_reg / points.back().velocity - 1;
    return error;
  }

  Plug
  plug_from_stress_free_end(const std::vector<const ProfilePoint *> &walk,
                            const double                             s_end,
                            const double full_thickness)
  {
    Plug plug;
    bool all_unyielded = walk.size() > 1;
    for (std::size_t i = 1; i < walk.size(); ++i)
      {
        const double g = walk[i]->stress - walk[i]->yield_stress;
        if (g >= 0)
          {
            all_unyielded = false;
            if (i > 1)
              {
                const double g0 =
                  walk[i - 1]->stress - walk[i - 1]->yield_stress;
                const double t = g0 / (g0 - g);
                const double s =
                  walk[i - 1]->s + t * (walk[i]->s - walk[i - 1]->s);
                plug.thickness = std::abs(s - s_end);
              }
            break;
          }
      }
    if (all_unyielded)
      plug.thickness = full_thickness;
    plug.flowing = !all_unyielded;
    return plug;
  }

  void
  set_plug(const SceneReference &reference,
           const Plug           &estimate,
           FlowSummary          &summary)
  {
    summary.plug_thickness_from_solution = estimate.thickness;
    const Plug &plug       = reference.plug ? *reference.plug : estimate;
    summary.plug_thickness = plug.thickness;
    summary.flowing        = plug.flowing;
    summary.plug_method =
      reference.plug ? "equilibrium" : "finite-element stress";
  }

  std::unique_ptr<FlowScene>
  create_scene(const FlowGeometry              &geometry,
               const coupling::GrainProperties &grains)
  {
    for (const auto &e : table())
      if (e.name == geometry.scene)
        return e.factory(geometry, grains);
    throw UnknownScene("unknown scene '" + geometry.scene +
                       "'; registered: " + scene_name_list(", "));
  }

  std::vector<std::string>
  scene_names()
  {
    std::vector<std::string> names;
    for (const auto &e : table())
      names.push_back(e.name);
    return names;
  }

  std::string
  scene_description(const std::string &name)
  {
    for (const auto &e : table())
      if (e.name == name)
        return e.description;
    return "";
  }

  std::string
  scene_name_list(const std::string &separator)
  {
    std::string out;
    for (const auto &e : table())
      out += (out.empty() ? "" : separator) + e.name;
    return out;
  }
} // namespace cohflow::continuum
