#pragma once

// A scene of the continuum solver (design §5), chosen by name like a
// rheology: its domain and walls, the driving force and the pressure of the
// momentum balance, the exact equilibrium stress where the flow is
// one-dimensional, the reference profile, and the summary quantities read
// off the solution's profile (plug, reference values). Plain C++: a scene
// is a light translation unit, and the deal.II solver builds the mesh from
// its FlowDomain.
//
// Adding a scene: one file in continuum/src/scenes/ implementing FlowScene,
// and its line in the registry (continuum/src/flow_scene.cc). Every mesh is
// 2D, so that one code path (p4est, MPI) serves all of them.

#include <continuum/flow_problem.h>
#include <continuum/flow_summary.h>
#include <coupling/rheology.h>
#include <coupling/rheology_analytic.h>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::continuum
{
  /// The sides of the rectangular domain, numbered as the boundary ids of
  /// deal.II's colorized rectangle.
  enum class Side : unsigned int
  {
    x_min = 0,
    x_max = 1,
    s_min = 2,
    s_max = 3
  };

  /// The rectangle [x_min, x_max] x [s_min, s_max] of cells_x x cells_s
  /// coarse cells. The profile coordinate s is component 1; the profile is
  /// sampled on the line x = 0, which must be a mesh line.
  struct FlowDomain
  {
    double       x_min = 0, x_max = 1, s_min = 0, s_max = 1;
    unsigned int cells_x = 1, cells_s = 1;
    bool         periodic_x = false; ///< the x_min and x_max sides identified
    std::vector<Side> walls;         ///< u = 0; the other sides are stress-free
    /// The flux is per unit width: the integral of u divided by the
    /// domain's width (a strip standing for a 1D layer).
    bool flux_per_unit_width = false;
    /// > 1: cells graded toward both x sides and the s_max side by this
    /// power (Discretization::grading).
    double grading = 1;
    /// A strip standing for a 1D profile: each global refinement doubles
    /// its rows and keeps its columns, so that its DoFs grow like the
    /// nodes across the profile, not like their square (adaptive cycles
    /// still split cells in four).
    bool refine_rows_only = false;
  };

  /// A strip along s: one column of cells, two if periodic (p4est does not
  /// connect a tree to itself), as wide as the cells of the finest global
  /// refinement are tall (cells_s coarse rows). With zero flux through the
  /// sides, or periodic sides, the solution is exactly the 1D profile; walls
  /// at neither end.
  FlowDomain
  strip_domain(const Discretization &discretization,
               double                s_min,
               double                s_max);

  /// The unsheared layer next to a stress-free end.
  struct Plug
  {
    double thickness = 0;
    bool   flowing   = false;
  };

  /// What the finite-element solution is compared with.
  struct SceneReference
  {
    std::string                   name;     ///< "" when there is none
    std::function<double(double)> velocity; ///< u(s)
    /// The semi-analytic profile of the scene's equilibrium (empty without
    /// one): plug, flux, and the checks before solving.
    coupling::ReferenceProfile profile;
    /// The plug of the scene's equilibrium, exact (equilibrium_plug());
    /// none without an equilibrium (the channel).
    std::optional<Plug> plug;
  };

  /// How the profile's coordinate is labelled and drawn.
  struct ProfileAxis
  {
    std::string name;     ///< column of profile.csv: "z", "x"
    bool        vertical; ///< drawn upwards (a depth profile)
  };

  /// A parameter of subsection Scene that rules out a steady flow, and why.
  struct SceneRefusal
  {
    std::string parameter;
    std::string message;
  };

  class FlowScene
  {
  public:
    FlowScene(const FlowGeometry              &geometry,
              const coupling::GrainProperties &grains);
    virtual ~FlowScene() = default;

    /// The name it is registered under.
    virtual std::string
    name() const = 0;

    /// Domain, coarse cells and walls for @p discretization.
    virtual FlowDomain
    domain(const Discretization &discretization) const = 0;

    /// f in -div(eta_eff grad u) = f [Pa/m]: the driving weight.
    virtual double
    body_force() const = 0;

    /// p at (x, s) [Pa], before the solver's floor (p -> 0 at a free
    /// surface).
    virtual double
    pressure(double x, double s) const = 0;

    /// The largest pressure: the solver's floor is a fraction of it.
    virtual double
    max_pressure() const = 0;

    /// The exact equilibrium of a fully developed layer: shear stress and
    /// pressure along s from the momentum balance alone, from the wall to
    /// the stress-free end. None where the flow is not one-dimensional.
    virtual std::optional<coupling::ShearLayer>
    equilibrium() const;

    /// The reference for @p law: a closed form where one exists, else the
    /// semi-analytic profile of equilibrium(); none without an equilibrium.
    /// @p pressure_floor as in the solver.
    virtual SceneReference
    reference(const coupling::Rheology &law, double pressure_floor) const;

    /// Fills the scene's summary quantities from summary.profile (and the
    /// reference's where there is one): plug_thickness, flowing,
    /// reference_surface_velocity, reference_plug_thickness,
    /// reference_flux.
    virtual void
    summarize(const SceneReference &reference, FlowSummary &summary) const = 0;

    virtual ProfileAxis
    profile_axis() const = 0;

    /// What the scene calls summary.surface_velocity and plug_thickness
    /// (the plane's surface velocity and plug thickness are the chute's
    /// centre velocity and plug half-width).
    virtual SummaryNames
    summary_names() const = 0;

    /// Why the scene can have no steady flow with the mu(I) part @p c of
    /// the law, checked before any work; none if it can.
    virtual std::optional<SceneRefusal>
    refuse_steady_flow(const coupling::RheologyCoefficients &c) const = 0;

  protected:
    /// The semi-analytic profile of equilibrium() (which must exist).
    coupling::ReferenceProfile
    semi_analytic_profile(const coupling::Rheology &law,
                          double                    pressure_floor) const;

    const FlowGeometry geometry;
    const double       bulk_density; ///< rho_b = nu rho_s
  };

  /// The plug next to the stress-free end of @p layer from the
  /// equilibrium stress alone, which is exact where the flow is 1D (the
  /// stress is statically determinate there, whatever the law or the
  /// regularization): walking from the end s = length towards the wall,
  /// where sigma(s) first reaches the yield stress tau(0, p(s)) of @p law,
  /// bisected to round-off. With p = 0 at the end itself (a free surface)
  /// the end is skipped: the solver's pressure floor is a numerical device
  /// and does not make a plug. Yielded nowhere: no flow, the plug is the
  /// whole layer. Diagnostic queries (a table's coverage is not touched).
  Plug
  equilibrium_plug(const coupling::Rheology   &law,
                   const coupling::ShearLayer &layer);

  /// What the regularization alone does to a 1D flow.
  struct RegularizationError
  {
    /// ||u_reg - u|| / ||u|| in L2 along the layer.
    double l2 = 0;
    /// (u_reg - u) / u at the stress-free end: the plug's creep (about
    /// epsilon times the plug thickness) plus the sheared zone's shift.
    double at_end = 0;
  };

  /// The profile u_reg of the regularized law the solver solves,
  /// tau(gammadot_reg, p) gammadot / gammadot_reg = sigma with gammadot_reg
  /// = sqrt(gammadot^2 + epsilon^2), on the points of @p profile (the
  /// unregularized semi-analytic one, with the same stress, pressure and
  /// quadrature), compared with it: the error a finite-element solution
  /// keeps however fine the mesh. Diagnostic queries.
  RegularizationError
  regularization_error(const coupling::Rheology         &law,
                       const coupling::ReferenceProfile &profile,
                       double                            epsilon);

  /// Walks @p walk (profile points ordered from the stress-free end at
  /// @p s_end towards a wall; the end itself, at zero stress, is skipped)
  /// while the stress stays below the yield stress; the edge is
  /// interpolated where it crosses. Unyielded everywhere: no flow, and
  /// the plug is @p full_thickness.
  Plug
  plug_from_stress_free_end(const std::vector<const ProfilePoint *> &walk,
                            double                                   s_end,
                            double full_thickness);

  /// summary.plug_thickness, plug_method and flowing from @p reference's
  /// exact plug where it has one (plane, chute), else from @p estimate, the
  /// finite-element one (channel), which is kept in
  /// plug_thickness_from_solution either way.
  void
  set_plug(const SceneReference &reference,
           const Plug           &estimate,
           FlowSummary          &summary);

  /// Thrown for a name no scene is registered under; what() lists them.
  class UnknownScene : public std::invalid_argument
  {
  public:
    using std::invalid_argument::invalid_argument;
  };

  /// The scene registered under geometry.scene.
  std::unique_ptr<FlowScene>
  create_scene(const FlowGeometry              &geometry,
               const coupling::GrainProperties &grains);

  /// Registered names, in registration order.
  std::vector<std::string>
  scene_names();

  /// One-line description of a registered scene ("" if unknown).
  std::string
  scene_description(const std::string &name);

  /// "inclined plane|vertical chute|inclined channel" (a Selection).
  std::string
  scene_name_list(const std::string &separator = "|");
} // namespace cohflow::continuum
