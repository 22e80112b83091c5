#pragma once

// Fully developed granular shear flows with a pressure-dependent rheology:
// a scalar nonlinear elliptic problem for the streamwise velocity u,
//   -div(eta_eff(|grad u|, p) grad u) = f,
// solved with deal.II (Q_k elements, p4est mesh, Trilinos AMG) in
// shear_flow.cc. This header carries no deal.II: including it costs nothing.
//
// Scenes (design §5); every mesh is 2D so that one code path (p4est, MPI)
// serves all of them:
//   inclined plane   a strip of square cells in the depth direction z
//                    (component 1), zero lateral flux: the 1D depth
//                    problem; u = 0 at the base, stress-free surface;
//                    lithostatic p, f = rho_b g sin(theta).
//   vertical chute   a strip across the channel x in [-W, W] (component 1),
//                    rough walls u = 0, uniform confining P, f = rho_b g.
//   inclined channel the cross-section (y, z) in [-W, W] x [0, h]: side walls
//                    and base u = 0, free surface on top, adaptive refinement.

#include <coupling/rheology.h>

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cohflow::continuum
{
  enum class Scene
  {
    inclined_plane,
    vertical_chute,
    inclined_channel
  };

  /// "inclined plane" | "vertical chute" | "inclined channel".
  std::string
  scene_name(Scene scene);
  /// Inverse of scene_name(); throws std::invalid_argument.
  Scene
  scene_from_name(const std::string &name);

  struct FlowGeometry
  {
    Scene  scene              = Scene::inclined_plane;
    double depth              = 0.04; ///< h [m] (plane, channel)
    double angle              = 25;   ///< theta [degrees] (plane, channel)
    double half_width         = 0.02; ///< W [m] (chute, channel)
    double confining_pressure = 500;  ///< P [Pa] (chute)
    double packing_fraction   = 0.6;  ///< nu: rho_b = nu rho_s
    double gravity            = 9.81; ///< g [m/s^2]
  };

  struct Discretization
  {
    unsigned int degree             = 2; ///< Q_k
    unsigned int coarse_cells       = 4; ///< across the profile direction
    unsigned int global_refinements = 3;
    /// Plane and chute strips: periodic sides instead of zero flux (the 2D
    /// periodic version of the same 1D problem).
    bool         periodic_strip   = false;
    unsigned int adaptive_cycles  = 0; ///< Kelly refinement cycles after
    double       refine_fraction  = 0.3;
    double       coarsen_fraction = 0.0;
  };

  struct NonlinearSolverSettings
  {
    /// epsilon in gammadot_reg = sqrt(gammadot^2 + epsilon^2) [1/s].
    double regularization = 1e-3;
    /// Continuation ladder epsilon * factor^k, k = steps ... 0.
    unsigned int continuation_steps  = 2;
    double       continuation_factor = 10;
    /// Solve at the target epsilon first and climb the continuation ladder
    /// only if that fails; false: always the whole ladder.
    bool adaptive_continuation = true;
    /// Grid sequencing: solve first on the mesh with this many fewer global
    /// refinements (to 1e-3), then refine everywhere, interpolate, solve.
    unsigned int coarse_mesh_levels = 2;
    /// p is clamped to this fraction of the largest pressure (p -> 0 at a
    /// free surface would make eta_eff singular).
    double       pressure_floor        = 1e-6;
    unsigned int picard_iterations     = 3;
    unsigned int max_newton_iterations = 40;
    /// On ||R|| / ||F||. Round-off puts a floor near 1e-16 times the
    /// viscosity contrast (plug tau_y/epsilon against the flowing layer).
    double tolerance = 1e-7;
    /// Relative CG tolerance per solve; with inexact_newton the tightest
    /// one used (Eisenstat-Walker forcing terms above it).
    double linear_tolerance = 1e-8;
    /// Eisenstat-Walker (choice 2) forcing terms: loose CG early, tight
    /// only where Newton converges quadratically.
    bool inexact_newton = true;
    /// Keep the AMG hierarchy across Newton steps; rebuilt when CG needs
    /// twice the iterations per decade it needed on a fresh hierarchy.
    bool reuse_preconditioner = true;
    /// The tangent keeps at least this fraction of eta_eff as its smallest
    /// eigenvalue (positive-definite safeguard where the flow curve
    /// decreases). Granular flow curves are flat, d ln tau / d ln I ~ I/I0,
    /// so the fraction must be small or it cuts legitimate tangents.
    double tangent_safety = 1e-4;
    /// Primal-dual (stress-velocity) Newton: the rank-one term of the
    /// tangent uses an independent direction iterate w (w |grad u|_reg =
    /// grad u at convergence, |w| <= 1, updated by its own linearization)
    /// instead of grad u / |grad u|_reg. The same solution; robust where
    /// the stress saturates (mu(I) at I >> I0). false: plain Newton.
    bool primal_dual_newton = true;
    /// Damped steps chosen by the slope of the dissipation potential (whose
    /// gradient is the residual) while the trial path stays where the
    /// regularized flow curve increases (the potential convex along it);
    /// halving on ||R|| otherwise, near the tolerance, or when false.
    bool line_search_on_energy = true;
  };

  struct FlowProblem
  {
    FlowGeometry            geometry;
    Discretization          discretization;
    NonlinearSolverSettings solver;
  };

  struct OutputSettings
  {
    std::filesystem::path directory;
    bool                  quiet       = false;
    bool                  write_files = true; ///< VTU, CSV, PNG, summary
  };

  /// One sample of the profile along the centre line (or the strip edge).
  struct ProfilePoint
  {
    double s            = 0; ///< z (plane, channel) or x (chute) [m]
    double u            = 0; ///< [m/s]
    double u_reference  = 0; ///< reference profile, 0 when there is none
    double pressure     = 0;
    double I            = 0;
    double viscosity    = 0; ///< eta_eff [Pa s]
    double shear_rate   = 0;
    double stress       = 0; ///< eta_eff |grad u|
    double yield_stress = 0;
  };

  struct NonlinearStep
  {
    std::string  kind; ///< "picard" or "newton"
    double       epsilon           = 0;
    double       residual          = 0; ///< ||R|| / ||F|| after the step
    double       step_length       = 1;
    unsigned int linear_iterations = 0;
    unsigned int safeguarded       = 0; ///< points where the tangent was cut
  };

  struct FlowSummary
  {
    Scene        scene = Scene::inclined_plane;
    std::string  rheology;
    unsigned int n_ranks = 1;
    std::size_t  n_cells = 0, n_dofs = 0;
    bool         converged = false;
    bool         flowing   = false;
    /// Sentences for the user: "" when nothing is unusual.
    std::string diagnosis;
    double      epsilon = 0;

    double flux             = 0; ///< m^2/s per unit width; m^3/s (channel)
    double surface_velocity = 0; ///< largest u on the profile
    /// Unsheared thickness from the surface (plane, channel) or plug
    /// half-width (chute), from stress < yield stress on the profile.
    double plug_thickness = 0;

    std::string reference; ///< name of the reference profile, "" if none
    double      reference_l2_error         = -1; ///< ||u - u_ref|| / ||u_ref||
    double      reference_surface_velocity = 0;
    double      reference_plug_thickness   = 0;
    double      reference_flux             = 0;

    unsigned int picard_iterations = 0, newton_iterations = 0;
    unsigned int newton_iterations_last_stage = 0;
    unsigned int linear_solves = 0, linear_iterations = 0;
    double       final_residual = 0;
    /// Round-off floor of |R|/|F| (roundoff_floor() in shear_flow.cc) of
    /// the last solve, at its final state (0 if that state's matrix was not
    /// assembled). Checked from |R|/|F| < 100 tolerance on: a solve whose
    /// residual falls below it is converged.
    double       roundoff_floor    = 0;
    unsigned int ic_clamped_points = 0;

    unsigned int continuation_stages = 0; ///< epsilon stages, all meshes
    unsigned int amg_setups          = 0;
    /// Inexact-Newton CG solves stopped at their budget (residual halved).
    unsigned int truncated_linear_solves = 0;
    /// Damped steps (lambda < 1) whose length the potential's slope chose,
    /// and line searches that fell back to ||R|| because the path reached a
    /// decreasing part of the flow curve (no convexity there).
    unsigned int energy_steps     = 0;
    unsigned int energy_fallbacks = 0;

    double nonlinear_solve_time = 0; ///< [s], all stages
    double linear_solve_time    = 0; ///< [s], sum over linear solves
    /// Nonlinear solve on the final mesh only [s].
    double final_nonlinear_solve_time = 0;
    /// One linear solve of the final size: assemble the tangent at the
    /// solution, build the AMG, CG to `linear_tolerance` from zero [s].
    double one_linear_solve_time = 0;
    /// The same two in process CPU time (a shared machine's honest cost).
    double       final_nonlinear_solve_cpu_time = 0;
    double       one_linear_solve_cpu_time      = 0;
    unsigned int one_linear_solve_iterations    = 0;
    double       wall_time                      = 0;

    std::vector<ProfilePoint>  profile;
    std::vector<NonlinearStep> history;
    /// (n_dofs, reference_l2_error) per adaptive cycle.
    std::vector<std::pair<std::size_t, double>> cycles;

    /// The summary as JSON (without the profile and history).
    std::string
    to_json() const;
    /// A few readable lines.
    std::string
    to_text() const;
  };

  /// The solver (deal.II tutorial shape inside: setup_system,
  /// assemble_system, solve, output_results, refine_mesh, process_solution).
  class ShearFlow
  {
  public:
    ShearFlow(const FlowProblem        &problem,
              const coupling::Rheology &law,
              MPI_Comm                  communicator = MPI_COMM_WORLD);
    ~ShearFlow();

    /// Replaces the default reference u(s) (closed form or semi-analytic).
    void
    set_reference(const std::string            &name,
                  std::function<double(double)> velocity);

    FlowSummary
    run(const OutputSettings &output);

  private:
    class Implementation;
    std::unique_ptr<Implementation> impl;
  };
} // namespace cohflow::continuum
