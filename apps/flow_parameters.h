#pragma once

// Parameter-file glue for `cohflow flow`: one struct per subsection, each
// with declare_parameters / parse_parameters, filling the plain structs of
// continuum/ and coupling/ (which stay free of ParameterHandler).

#include <deal.II/base/parameter_handler.h>

#include <continuum/flow_problem.h>
#include <coupling/rheology_registry.h>

#include <memory>
#include <string>

#include "on_the_fly_parameters.h"

namespace cohflow::apps
{
  /// subsection Scene
  struct SceneParameters
  {
    continuum::FlowGeometry geometry;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Grains
  struct GrainParameters
  {
    coupling::GrainProperties grains;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Rheology: the law by name (registry) and its coefficients
  /// (or, for "DEM table", its table file and out-of-range policy).
  struct RheologyChoice
  {
    std::string                    model = "cohesive mu(I)";
    coupling::RheologyCoefficients coefficients;
    coupling::TableLawSettings     table;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Discretization
  struct DiscretizationParameters
  {
    continuum::Discretization discretization;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Nonlinear solver
  struct NonlinearSolverParameters
  {
    continuum::NonlinearSolverSettings solver;
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Everything `cohflow flow` reads, with the law built from it (once: a
  /// table is read here, so that a missing or foreign one is refused before
  /// any work) and the scene's steady-flow check (flowing range of the
  /// angle, chute width) done at parse time.
  struct FlowParameters
  {
    SceneParameters           scene;
    GrainParameters           grains;
    RheologyChoice            rheology;
    DiscretizationParameters  discretization;
    NonlinearSolverParameters nonlinear;
    /// Used when Rheology/Model = on the fly.
    OnTheFlyParameters on_the_fly;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for values their Pattern admits but the
    /// physics does not.
    void
    parse_parameters(dealii::ParameterHandler &prm);

    continuum::FlowProblem
    problem() const;
    coupling::RheologyParameters
    rheology_parameters() const;

    /// The law of subsection Rheology, built by parse_parameters().
    std::shared_ptr<const coupling::Rheology> law;

  private:
    std::shared_ptr<const coupling::Rheology>
    build_law() const;
    void
    refuse_what_cannot_flow() const;
    /// Refuses a mesh whose estimated memory exceeds the machines' (with
    /// the estimate, at Discretization/Global refinements).
    void
    refuse_meshes_beyond_memory() const;
    /// Refuses a law that does not read fc (mu(I), constant cohesion)
    /// with a nonzero Grains/Adhesion force.
    void
    refuse_ignored_adhesion() const;
    /// Refuses a Nonlinear solver/Initial guess off this scene's profile.
    void
    refuse_initial_guess_off_the_profile() const;
  };
} // namespace cohflow::apps
