#pragma once

// subsections On the fly and Micro cell of `cohflow flow` (Rheology/Model
// = on the fly): the oracle's tolerance and round limit and the micro
// model; Micro cell is a `cohflow calibrate` parameter file (the shear cell
// and the Campaign grid the queries are snapped to) nested as it is.

#include <deal.II/base/parameter_handler.h>

#include <string>

#include "calibrate_parameters.h"

namespace cohflow::apps
{
  struct OnTheFlyParameters
  {
    /// Largest accepted error estimate of q/p at a query (relative).
    double       tolerance  = 0.05;
    unsigned int max_rounds = 8;
    /// "DEM shear cell", or "closed form": the Rheology subsection's
    /// cohesive mu(I) law evaluated at the cell's targets, a stand-in for
    /// DEM that costs nothing (tests, demonstrations of the oracle).
    std::string micro_model = "DEM shear cell";
    /// Closed form: the relative standard error given to its q/p.
    double closed_form_error = 0.01;
    /// Closed form: its law is the Rheology subsection's (the prior's)
    /// with mu1 and mu2 raised by this, so that the prior is not the
    /// answer.
    double              closed_form_shift = 0.05;
    CalibrateParameters micro_cell;
    /// subsection Micro cell as a `cohflow calibrate` parameter file (the
    /// table's campaign parameters).
    std::string micro_cell_text;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace cohflow::apps
