#pragma once

// Parameter-file glue for `cohflow verify case.prm`: a continuum flow scene
// (the subsections of `cohflow flow`) plus subsection DEM (the particle
// numerics of `cohflow dem-flow`, without what the scene implies) and
// subsection Verification (where the DEM result is, the comparison rules).
//
// One set of grain parameters describes both: the DEM flow's slope is the
// scene's Angle, its Bond number Bo = fc / (rho_s g d^2) comes from
// subsection Grains, its confinement (chute) is the scene's Confining
// pressure over rho_s g d. The continuum's Depth (plane), Half width
// (chute) and Packing fraction are replaced by the DEM layer's (the
// uniform layer of the same weight): that is what makes the two the same
// flow.

#include <deal.II/base/parameter_handler.h>

#include <coupling/verification.h>

#include <filesystem>
#include <string>

#include "dem_flow_parameters.h"
#include "flow_parameters.h"

namespace cohflow::apps
{
  /// subsection Verification
  struct VerificationParameters
  {
    /// A finished `dem-flow` directory to reuse; empty: run the DEM flow
    /// in <output>/dem (or reuse it there).
    std::filesystem::path     dem_result;
    coupling::ComparisonRules rules;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  struct VerifyParameters
  {
    FlowParameters         flow;
    DemFlowParameters      dem;
    VerificationParameters verification;
    /// The complete `dem-flow` parameter file of the DEM half (ShortPRM):
    /// what a reused DEM result must have been run with.
    std::string dem_parameters_text;
    /// The same for a freshly declared dem-flow file (all defaults): a
    /// DEM result made before an entry existed agrees at its default.
    std::string dem_defaults_text;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for values their Pattern admits but the
    /// physics does not, and for a table of other grains than the DEM's.
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace cohflow::apps
