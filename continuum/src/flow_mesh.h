#pragma once

// Mesh geometry of the flow solver (deal.II; included by flow_solver.cc
// only): the graded rectangle of Discretization::grading.

#include <deal.II/base/point.h>
#include <deal.II/grid/manifold.h>

#include <continuum/flow_scene.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace cohflow::continuum
{
  /// The rectangle of a domain graded toward both x sides and the s_max
  /// side: chart coordinates (xi, t) in [-1, 1] x [0, 1] map to
  ///   x = x_c + w sign(xi) (1 - (1 - |xi|)^g),  s = s_min + h (1 - (1 -
  ///   t)^g),
  /// so that cells of equal chart size shrink as (distance)^g toward
  /// those sides. New vertices of every global refinement are placed in
  /// the chart: the grading holds on every mesh of the grid sequence
  /// (adaptive cycles refine at midpoints, solve_adaptive_cycle()).
  class GradedRectangle : public dealii::ChartManifold<2, 2, 2>
  {
  public:
    explicit GradedRectangle(const FlowDomain &d)
      : centre(0.5 * (d.x_min + d.x_max))
      , half_width(0.5 * (d.x_max - d.x_min))
      , s_min(d.s_min)
      , height(d.s_max - d.s_min)
      , g(d.grading)
    {}

    std::unique_ptr<dealii::Manifold<2, 2>>
    clone() const override
    {
      return std::make_unique<GradedRectangle>(*this);
    }

    dealii::Point<2>
    push_forward(const dealii::Point<2> &chart) const override
    {
      const double xi = chart[0], t = chart[1];
      return {centre + half_width *
                         std::copysign(1 - std::pow(1 - std::abs(xi), g), xi),
              s_min + height * (1 - std::pow(1 - t, g))};
    }

    dealii::Point<2>
    pull_back(const dealii::Point<2> &x) const override
    {
      const double a = std::min(1.0, std::abs(x[0] - centre) / half_width);
      const double b = std::clamp((x[1] - s_min) / height, 0.0, 1.0);
      return {std::copysign(1 - std::pow(1 - a, 1 / g), x[0] - centre),
              1 - std::pow(1 - b, 1 / g)};
    }

  private:
    double centre, half_width, s_min, height, g;
  };
} // namespace cohflow::continuum
