#pragma once

// Parameter-file glue for `cohflow dem-flow`: the gravity-driven DEM flows
// of dem/gravity_flow.h. The grains (subsection Sample) and the solver
// (subsection Numerics) are read by the shear cell's structs, with the same
// entries, so a flow and the shear cells behind a table name their grains
// alike. Dimensionless: lengths in d, times in t0 = sqrt(d / g), stresses
// in rho g d.

#include <deal.II/base/parameter_handler.h>

#include <coupling/gravity_flow_runner.h>
#include <coupling/picture.h>
#include <dem/gravity_flow.h>

#include "shear_parameters.h"

namespace cohflow::apps
{
  /// subsection Scene: which flow, its slope or confinement, its cohesion.
  /// Without @p loading, only the entries a continuum scene does not
  /// imply (base roughness, top-wall mass): `verify` derives the others.
  struct FlowSceneParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm, bool loading = true);
    static void
    parse_parameters(dealii::ParameterHandler   &prm,
                     dem::GravityFlowParameters &cell);

  private:
    /// Scene, Angle, Confining stress, Bond number.
    static void
    declare_loading(dealii::ParameterHandler &prm);
  };

  /// subsection Settling: the preparation before the flow starts
  struct SettlingParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    static void
    parse_parameters(dealii::ParameterHandler   &prm,
                     dem::GravityFlowParameters &cell);
  };

  /// subsection Run: records, steady state, averaging, checkpoints
  struct FlowRunParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    static void
    parse_parameters(dealii::ParameterHandler         &prm,
                     coupling::GravityFlowRunSettings &run);
  };

  /// subsection Coarse graining: kernel, width, points, blocking
  struct CoarseGrainingParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    static void
    parse_parameters(dealii::ParameterHandler         &prm,
                     coupling::GravityFlowRunSettings &run);
  };

  /// subsection Output: snapshots and pictures
  struct FlowOutputParameters
  {
    double                   snapshot_interval = 50; ///< t0; 0: none
    bool                     picture           = true;
    coupling::PictureOptions picture_options;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Everything `cohflow dem-flow` reads.
  struct DemFlowParameters
  {
    dem::GravityFlowParameters       cell;
    coupling::GravityFlowRunSettings run;
    SampleParameters                 sample;
    FlowOutputParameters             output;

    /// Without @p loading: subsection Scene without what a continuum scene
    /// implies (`verify`'s subsection DEM).
    static void
    declare_parameters(dealii::ParameterHandler &prm, bool loading = true);
    /// Throws ParameterError for values their Pattern admits but the
    /// physics does not.
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace cohflow::apps
