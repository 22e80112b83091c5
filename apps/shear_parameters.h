#pragma once

// Parameter-file glue for `cohflow shear`: one struct per subsection, each
// with declare_parameters / parse_parameters, filling the plain structs of
// dem/ and coupling/ (which stay free of ParameterHandler). Everything is
// dimensionless: lengths in mean diameters d, stresses in sigma_n, time in
// t0 = d sqrt(rho / sigma_n).

#include <deal.II/base/parameter_handler.h>

#include <coupling/picture.h>
#include <coupling/shear_run.h>
#include <dem/gravity_flow.h>
#include <dem/measurements.h>
#include <dem/shear_cell.h>

namespace cohflow::apps
{
  /// subsection Sample: the grains, shared by the shear cell and the DEM
  /// flows (`dem-flow`), and the cell's shape (the shear cell's aspect
  /// ratio, a flow's width).
  struct SampleParameters
  {
    double d_min = 1, d_max = 10; ///< only d_max / d_min matters
    template <typename Cell>
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    template <typename Cell>
    void
    parse_parameters(dealii::ParameterHandler &prm, Cell &);
  };

  /// subsection Loading
  struct LoadingParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    static void
    parse_parameters(dealii::ParameterHandler &prm, dem::ShearCellParameters &);
  };

  /// subsection Numerics, shared by the shear cell and the DEM flows
  struct NumericsParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    template <typename Cell>
    static void
    parse_parameters(dealii::ParameterHandler &prm, Cell &);
  };

  /// subsection Compaction (the shear cell's preparation)
  struct CompactionParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    static void
    parse_parameters(dealii::ParameterHandler &prm, dem::ShearCellParameters &);
  };

  /// subsection Run: strain, records, checkpoints
  struct RunParameters
  {
    double checkpoint_interval = 1.0; ///< strain; 0: no checkpoints
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, dem::ShearCellParameters &);
  };

  /// subsection Measurements: control volume, thresholds, steady state,
  /// shear-band rule
  struct MeasurementParameters
  {
    dem::MeasurementSettings settings;
    /// Profile bins per gap height; 0: one bin per mean diameter.
    unsigned int           profile_bins = 0;
    coupling::SummaryRules rules;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Output: snapshots and picture
  struct OutputParameters
  {
    double                   snapshot_interval = 1.0; ///< strain; 0: none
    bool                     picture           = true;
    coupling::PictureOptions picture_options;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Everything `cohflow shear` reads, with the cross-subsection checks.
  struct ShearParameters
  {
    dem::ShearCellParameters cell;
    SampleParameters         sample;
    RunParameters            run;
    MeasurementParameters    measurements;
    OutputParameters         output;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for values their Pattern admits but the
    /// physics does not (d_max < d_min, a record interval longer than the
    /// run, a wall exclusion that leaves no control volume, ...).
    void
    parse_parameters(dealii::ParameterHandler &prm);

    /// Gap height the sample will have, estimated before generating it from
    /// Np, the size distribution, the aspect ratio and a packing fraction
    /// of 0.8 (as the cell sizes its width).
    double
    estimated_height() const;
  };
} // namespace cohflow::apps
