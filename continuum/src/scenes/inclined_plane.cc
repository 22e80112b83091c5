// Inclined plane: a uniform layer of depth h on a rough base at angle
// theta, free surface on top. The mesh is a strip of square cells in the
// depth direction z with zero lateral flux (or periodic sides): the 1D depth
// problem, u = 0 at the base.
#include "inclined_layer.h"

namespace cohflow::continuum
{
  namespace scenes
  {
    namespace
    {
      class InclinedPlane : public InclinedLayer
      {
      public:
        using InclinedLayer::InclinedLayer;

        std::string
        name() const override
        {
          return "inclined plane";
        }

        FlowDomain
        domain(const Discretization &discretization) const override
        {
          FlowDomain d = strip_domain(discretization, 0, geometry.depth);
          d.walls      = {Side::s_min};
          return d;
        }

        std::optional<coupling::ShearLayer>
        equilibrium() const override
        {
          return coupling::inclined_plane_layer(geometry.depth,
                                                theta,
                                                bulk_density,
                                                geometry.gravity);
        }

        /// Bagnold's closed form without cohesion, else semi-analytic.
        SceneReference
        reference(const coupling::Rheology &law,
                  double                    pressure_floor) const override
        {
          SceneReference reference = FlowScene::reference(law, pressure_floor);
          if (law.cohesive())
            return reference;
          reference.name = "Bagnold closed form";
          reference.velocity =
            [c = law.coefficients(), d = law.grains(), g = geometry](double z) {
              return coupling::bagnold_velocity(c,
                                                d,
                                                g.depth,
                                                g.angle * pi / 180,
                                                g.packing_fraction,
                                                g.gravity,
                                                z);
            };
          return reference;
        }
      };
    } // namespace
  }   // namespace scenes

  std::unique_ptr<FlowScene>
  make_inclined_plane(const FlowGeometry              &geometry,
                      const coupling::GrainProperties &grains)
  {
    return std::make_unique<scenes::InclinedPlane>(geometry, grains);
  }
} // namespace cohflow::continuum
