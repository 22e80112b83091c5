// Inclined channel with side walls: the fully developed streamwise velocity
// u(y, z) over the cross-section [-W, W] x [0, h] (y is component 0, s = z),
// u = 0 on the side walls and the base, free surface on top. No closed
// form and no 1D equilibrium: no reference. The profile is the centre line.
#include <cmath>

#include "inclined_layer.h"

namespace cohflow::continuum
{
  namespace scenes
  {
    namespace
    {
      class InclinedChannel : public InclinedLayer
      {
      public:
        using InclinedLayer::InclinedLayer;

        std::string
        name() const override
        {
          return "inclined channel";
        }

        /// Square-ish cells, an even number across so that y = 0 is a
        /// mesh line.
        FlowDomain
        domain(const Discretization &discretization) const override
        {
          const unsigned int n = discretization.coarse_cells;
          const unsigned int half =
            std::max(1u,
                     static_cast<unsigned int>(
                       std::round(geometry.half_width / geometry.depth * n)));
          FlowDomain d;
          d.x_min   = -geometry.half_width;
          d.x_max   = geometry.half_width;
          d.s_min   = 0;
          d.s_max   = geometry.depth;
          d.cells_x = 2 * half;
          d.cells_s = n;
          d.walls   = {Side::x_min, Side::x_max, Side::s_min};
          d.grading = discretization.grading;
          return d;
        }
      };
    } // namespace
  }   // namespace scenes

  std::unique_ptr<FlowScene>
  make_inclined_channel(const FlowGeometry              &geometry,
                        const coupling::GrainProperties &grains)
  {
    return std::make_unique<scenes::InclinedChannel>(geometry, grains);
  }
} // namespace cohflow::continuum
