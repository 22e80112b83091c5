#include "on_the_fly_parameters.h"

#include <sstream>

#include "parameter_file.h"

namespace cohflow::apps
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  void
  OnTheFlyParameters::declare_parameters(ParameterHandler &prm)
  {
    const OnTheFlyParameters d;
    prm.enter_subsection("On the fly");
    prm.declare_entry("Tolerance",
                      std::to_string(d.tolerance),
                      Patterns::Double(1e-6, 1),
                      "Largest accepted error estimate of q/p at a query, "
                      "relative: the cells' standard error propagated "
                      "through the interpolation plus the cubic-linear "
                      "difference in ln I (docs/on_the_fly.md). A tolerance "
                      "below the cells' noise is refused once it is known.");
    prm.declare_entry("Maximum rounds",
                      std::to_string(d.max_rounds),
                      Patterns::Integer(1, 100),
                      "Solves (each followed by the cells it asked for) "
                      "before the loop gives up and says why.");
    prm.declare_entry("Micro model",
                      d.micro_model,
                      Patterns::Selection("DEM shear cell|closed form"),
                      "What computes a missing table point: the shear cell "
                      "of subsection Micro cell, or (a stand-in that costs "
                      "nothing, for tests and demonstrations) the Rheology "
                      "subsection's cohesive mu(I) law at the cell's "
                      "targets.");
    prm.declare_entry("Closed-form error",
                      std::to_string(d.closed_form_error),
                      Patterns::Double(0, 1),
                      "Micro model = closed form: the relative standard "
                      "error its q/p is given.");
    prm.declare_entry("Closed-form shift",
                      std::to_string(d.closed_form_shift),
                      Patterns::Double(-0.5, 0.5),
                      "Micro model = closed form: its law is the Rheology "
                      "subsection's cohesive mu(I) (which is also the prior, "
                      "the law of queries no cell answers yet) with mu1 and "
                      "mu2 raised by this, so that the prior is not the "
                      "answer.");
    prm.leave_subsection();
    prm.enter_subsection("Micro cell");
    CalibrateParameters::declare_parameters(prm);
    prm.leave_subsection();
  }

  void
  OnTheFlyParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("On the fly");
    tolerance         = prm.get_double("Tolerance");
    max_rounds        = prm.get_integer("Maximum rounds");
    micro_model       = prm.get("Micro model");
    closed_form_error = prm.get_double("Closed-form error");
    closed_form_shift = prm.get_double("Closed-form shift");
    prm.leave_subsection();
    micro_cell_text = subsection_text(prm, "Micro cell");
    prm.enter_subsection("Micro cell");
    try
      {
        micro_cell.parse_parameters(prm);
      }
    catch (ParameterError &e)
      {
        prm.leave_subsection();
        e.subsection.insert(e.subsection.begin(), "Micro cell");
        throw;
      }
    prm.leave_subsection();
  }
} // namespace cohflow::apps
