#pragma once

// What the inclined plane and the inclined channel share: a layer of depth h
// at angle theta under gravity, with a free surface on top (s = z, the
// height above the base). Plain C++.

#include <continuum/flow_scene.h>

#include <cmath>
#include <sstream>

namespace cohflow::continuum::scenes
{
  constexpr double pi = 3.14159265358979323846;

  class InclinedLayer : public FlowScene
  {
  public:
    InclinedLayer(const FlowGeometry              &g,
                  const coupling::GrainProperties &grains)
      : FlowScene(g, grains)
      , theta(g.angle * pi / 180)
      , weight(bulk_density * g.gravity * std::sin(theta))
      , lithostatic(bulk_density * g.gravity * std::cos(theta))
    {}

    /// The streamwise weight rho_b g sin(theta).
    double
    body_force() const override
    {
      return weight;
    }

    /// Lithostatic: rho_b g cos(theta) (h - z).
    double
    pressure(double, double z) const override
    {
      return lithostatic * (geometry.depth - z);
    }

    double
    max_pressure() const override
    {
      return lithostatic * geometry.depth;
    }

    ProfileAxis
    profile_axis() const override
    {
      return {"z", true};
    }

    /// The largest u is at the free surface, the plug under it.
    SummaryNames
    summary_names() const override
    {
      return {"surface velocity", "plug thickness"};
    }

    /// A steady flow needs mu1 < tan(theta) < mu2.
    std::optional<SceneRefusal>
    refuse_steady_flow(const coupling::RheologyCoefficients &c) const override
    {
      const double t = std::tan(geometry.angle * pi / 180);
      if (!(t <= c.mu1 || t >= c.mu2))
        return std::nullopt;
      std::ostringstream message;
      message << "tan(theta) = " << t
              << " is outside the flowing range (mu1, mu2) = (" << c.mu1 << ", "
              << c.mu2 << "): no steady flow at this angle";
      return SceneRefusal{"Angle", message.str()};
    }

    /// The plug under the free surface (exact from the equilibrium on a
    /// plane; on a channel's centre line, the profile walked down from the
    /// surface), and the reference's values where it has them.
    void
    summarize(const SceneReference &reference,
              FlowSummary          &summary) const override
    {
      std::vector<const ProfilePoint *> walk;
      for (auto it = summary.profile.rbegin(); it != summary.profile.rend();
           ++it)
        walk.push_back(&*it);
      set_plug(reference,
               plug_from_stress_free_end(walk, geometry.depth, geometry.depth),
               summary);
      if (!reference.velocity)
        return;
      summary.reference_surface_velocity = reference.velocity(geometry.depth);
      if (reference.profile.points.empty())
        return; // no equilibrium profile (a cross-section)
      summary.reference_plug_thickness = reference.profile.plug_thickness;
      summary.reference_flux           = reference.profile.flux();
    }

  protected:
    const double theta; ///< [rad]

  private:
    const double weight, lithostatic;
  };
} // namespace cohflow::continuum::scenes
