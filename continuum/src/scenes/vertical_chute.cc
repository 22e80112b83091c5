// Vertical chute: flow down between rough walls at x = +-W under a uniform
// confining pressure P. The mesh is a strip across the channel (s = x,
// component 1) with zero lateral flux (or periodic sides); the plug sits in
// the centre, the shear zones at the walls.
#include <continuum/flow_scene.h>

#include <cmath>
#include <sstream>

namespace cohflow::continuum
{
  namespace scenes
  {
    namespace
    {
      class VerticalChute : public FlowScene
      {
      public:
        using FlowScene::FlowScene;

        std::string
        name() const override
        {
          return "vertical chute";
        }

        FlowDomain
        domain(const Discretization &discretization) const override
        {
          FlowDomain d = strip_domain(discretization,
                                      -geometry.half_width,
                                      geometry.half_width);
          d.walls      = {Side::s_min, Side::s_max};
          return d;
        }

        /// The whole weight rho_b g.
        double
        body_force() const override
        {
          return bulk_density * geometry.gravity;
        }

        double
        pressure(double, double) const override
        {
          return geometry.confining_pressure;
        }

        double
        max_pressure() const override
        {
          return geometry.confining_pressure;
        }

        /// The half channel 0 <= |x| <= W, s = W - |x| from the wall.
        std::optional<coupling::ShearLayer>
        equilibrium() const override
        {
          return coupling::vertical_chute_layer(geometry.half_width,
                                                geometry.confining_pressure,
                                                bulk_density,
                                                geometry.gravity);
        }

        /// The closed form without cohesion, else semi-analytic (both
        /// halves from the half channel of equilibrium()).
        SceneReference
        reference(const coupling::Rheology &law,
                  double                    pressure_floor) const override
        {
          SceneReference reference;
          reference.profile = semi_analytic_profile(law, pressure_floor);
          reference.plug    = equilibrium_plug(law, *equilibrium());
          if (!law.cohesive())
            {
              reference.name     = "vertical chute closed form";
              reference.velocity = [c   = law.coefficients(),
                                    d   = law.grains(),
                                    g   = geometry,
                                    rho = bulk_density](double x) {
                return coupling::vertical_chute_velocity(
                  c, d, g.half_width, g.confining_pressure, rho, g.gravity, x);
              };
            }
          else
            {
              reference.name = "semi-analytic (root bracketing + quadrature)";
              reference.velocity = [profile = reference.profile,
                                    W       = geometry.half_width](double x) {
                return profile.velocity(W - std::abs(x));
              };
            }
          return reference;
        }

        /// The plug half-width exact from the equilibrium (the estimate:
        /// the profile walked from the centre line outwards, x >= 0); the
        /// reference's flux is the half channel's, twice.
        void
        summarize(const SceneReference &reference,
                  FlowSummary          &summary) const override
        {
          std::vector<const ProfilePoint *> walk;
          for (const auto &pt : summary.profile)
            if (pt.s >= 0)
              walk.push_back(&pt);
          set_plug(reference,
                   plug_from_stress_free_end(walk, 0, geometry.half_width),
                   summary);
          if (!reference.velocity)
            return;
          summary.reference_surface_velocity = reference.velocity(0.0);
          summary.reference_plug_thickness   = reference.profile.plug_thickness;
          summary.reference_flux             = reference.profile.flux() * 2;
        }

        ProfileAxis
        profile_axis() const override
        {
          return {"x", false};
        }

        /// The largest u is on the centre line, inside a plug that spans
        /// -x_c..x_c: its half-width.
        SummaryNames
        summary_names() const override
        {
          return {"centre velocity", "plug half-width"};
        }

        /// The walls hold the weight only if m W = rho_b g W / P < mu2.
        std::optional<SceneRefusal>
        refuse_steady_flow(
          const coupling::RheologyCoefficients &c) const override
        {
          const double mW = bulk_density * geometry.gravity *
                            geometry.half_width / geometry.confining_pressure;
          if (!(mW >= c.mu2))
            return std::nullopt;
          std::ostringstream message;
          message << "rho_b g W / P = " << mW << " >= mu2 = " << c.mu2
                  << ": the walls cannot hold the weight, no steady flow";
          return SceneRefusal{"Confining pressure", message.str()};
        }
      };
    } // namespace
  }   // namespace scenes

  std::unique_ptr<FlowScene>
  make_vertical_chute(const FlowGeometry              &geometry,
                      const coupling::GrainProperties &grains)
  {
    return std::make_unique<scenes::VerticalChute>(geometry, grains);
  }
} // namespace cohflow::continuum
