#pragma once

// The derived fields of the flow solver's ParaView output (deal.II;
// included by flow_solver.cc only).

#include <deal.II/base/point.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <coupling/rheology.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cohflow::continuum
{
  /// shear_rate, pressure, inertial_number, viscosity and shear_stress of
  /// the solution at the output points, and the marks where the values are
  /// the numerics': at_pressure_floor, ic_clamped.
  class FlowPostprocessor : public dealii::DataPostprocessor<2>
  {
  public:
    FlowPostprocessor(const coupling::Rheology                       &law,
                      std::function<double(const dealii::Point<2> &)> pressure,
                      double                                          epsilon,
                      double                                          p_floor)
      : law(law)
      , pressure(std::move(pressure))
      , epsilon(epsilon)
      , p_floor(p_floor)
    {}

    void
    evaluate_scalar_field(
      const dealii::DataPostprocessorInputs::Scalar<2> &in,
      std::vector<dealii::Vector<double>>              &out) const override
    {
      for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
        {
          const double gd = in.solution_gradients[q].norm();
          const double p  = pressure(in.evaluation_points[q]);
          const auto   v  = law.viscosity(gd, p, epsilon);
          out[q](0)       = gd;
          out[q](1)       = p;
          out[q](2)       = law.inertial_number(gd, p);
          out[q](3)       = v.viscosity;
          out[q](4)       = v.viscosity * gd;
          // Marks where the values are the numerics', not the flow's:
          // p clamped at the floor (the free surface, the channel's top
          // corners), Ic clamped below 1 (I -> infinity there).
          out[q](5) = p <= p_floor ? 1 : 0;
          out[q](6) = v.stress.ic_clamped ? 1 : 0;
        }
    }

    std::vector<std::string>
    get_names() const override
    {
      return {"shear_rate",
              "pressure",
              "inertial_number",
              "viscosity",
              "shear_stress",
              "at_pressure_floor",
              "ic_clamped"};
    }

    dealii::UpdateFlags
    get_needed_update_flags() const override
    {
      return dealii::update_gradients | dealii::update_quadrature_points;
    }

  private:
    const coupling::Rheology                             &law;
    const std::function<double(const dealii::Point<2> &)> pressure;
    const double                                          epsilon, p_floor;
  };

} // namespace cohflow::continuum
