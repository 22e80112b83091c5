#pragma once

// Parameter-file glue for `cohflow calibrate`: the shear-cell subsections
// of `cohflow shear` (reused as they are, through ShearParameters) plus
// subsection Campaign, the grid of target (I, eta), replicas and threads.
// Loading/Inertial number and Loading/Adhesion index are set per cell from
// the grid; Output (snapshots, picture) is not used.

#include <deal.II/base/parameter_handler.h>

#include <coupling/campaign_cell.h>
#include <coupling/fits.h>
#include <coupling/material.h>
#include <coupling/rheology_table.h>

#include <optional>
#include <string>
#include <vector>

#include "shear_parameters.h"

namespace cohflow::apps
{
  /// subsection Campaign
  struct CampaignParameters
  {
    std::vector<double> inertial_numbers; ///< increasing
    std::vector<double> adhesion_indices; ///< increasing
    /// Shear strain per I (empty: Run/Shear strain for every cell).
    std::vector<double> shear_strains;
    /// Time step per I (empty: Numerics/Time step for every cell).
    std::vector<double>          time_steps;
    unsigned int                 replicas = 1;
    unsigned int                 threads  = 1; ///< 0: every hardware thread
    coupling::CalibrationOptions fits;
    bool                         figures = true;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for a grid that is not increasing, repeats a
    /// value, or has too few points.
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  struct CalibrateParameters
  {
    ShearParameters    shear;
    CampaignParameters campaign;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// The shear checks of ShearParameters with the grid's largest I in
    /// place of Loading/Inertial number.
    void
    parse_parameters(dealii::ParameterHandler &prm);

    /// Throws ParameterError for what a campaign would run without using:
    /// a grid without eta = 0 (the fits need it, and would fail after
    /// every cell ran) and `cohflow shear` entries it ignores
    /// (Loading/Inertial number, Loading/Adhesion index, Output) set away
    /// from their defaults: a shear file given to calibrate ran the
    /// default 30-cell grid.
    void
    refuse_what_calibrate_ignores(const dealii::ParameterHandler &prm) const;

    /// The cells at the I of index @p i_index: with a per-I shear strain,
    /// the record interval and transient strain scale with it (the same
    /// number of records per cell).
    coupling::ShearCellSetup
    cell_setup(std::size_t i_index) const;

    /// An empty table of this campaign's grid, its provenance stamped
    /// (@p parameters_text: the campaign's parameter file).
    coupling::RheologyTable
    new_table(const std::string &parameters_text) const;
  };

  /// The material of the cells of @p table: recorded in it, or, for a table
  /// written before it was recorded, what its campaign parameters say (a
  /// parameter the text predates at its value before it existed); empty
  /// for a table whose campaign parameters are not a calibrate parameter
  /// file (not measured by DEM: the closed-form table).
  std::optional<coupling::GrainMaterial>
  table_material(const coupling::RheologyTable &table);
} // namespace cohflow::apps
