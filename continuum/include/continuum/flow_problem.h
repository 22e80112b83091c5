#pragma once

// What a continuum flow run is asked to do: the scene and its geometry, the
// discretization, the nonlinear solver's settings, where the output goes.
// Plain structs (no deal.II): apps/ fills them from the parameter file.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace cohflow::continuum
{
  /// The scene by its registered name (flow_scene.h) and the geometry and
  /// loading it reads; each scene reads the fields it needs.
  struct FlowGeometry
  {
    std::string scene              = "inclined plane";
    double      depth              = 0.04; ///< h [m] (plane, channel)
    double      angle              = 25;   ///< theta [degrees] (plane, channel)
    double      half_width         = 0.02; ///< W [m] (chute, channel)
    double      confining_pressure = 500;  ///< P [Pa] (chute)
    double      packing_fraction   = 0.6;  ///< nu: rho_b = nu rho_s
    double      gravity            = 9.81; ///< g [m/s^2]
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
    /// The inclined channel: cells graded toward the side walls and the
    /// free surface (where they meet, the corners limit the flux's
    /// convergence), the cell size there shrinking as (distance)^grading
    /// on every refinement; 1: uniform.
    double grading = 1;
  };

  /// How each linearized system is solved.
  enum class LinearSolver
  {
    /// direct on a strip, AMG-preconditioned CG on a 2D domain.
    automatic,
    amg_cg,
    /// A sparse factorization (Trilinos Amesos, KLU) of every matrix: on a
    /// strip, whose matrix is banded, O(N) per solve where AMG-CG's
    /// iterations grow with the mesh and the plug's viscosity contrast.
    direct
  };

  struct NonlinearSolverSettings
  {
    /// epsilon in gammadot_reg = sqrt(gammadot^2 + epsilon^2) [1/s].
    double regularization = 1e-3;
    /// > 0: a target for the regularization's own relative L2 error. Where
    /// the flow is 1D (plane, chute) epsilon is lowered from
    /// `regularization` by factors of 10 (at most 6) until that error
    /// (regularization_error(), flow_scene.h) is at most half the target,
    /// the other half left to the mesh; the channel's estimate (plug creep)
    /// is only checked after the solve. 0: epsilon as given.
    double accuracy = 0;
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
    double       linear_tolerance = 1e-8;
    LinearSolver linear_solver    = LinearSolver::automatic;
    /// Where the solve starts on a strip (plane, chute): u(s) at ascending
    /// s, e.g. an earlier run's profile, interpolated linearly onto the
    /// first mesh; empty: u = 0.
    std::vector<std::pair<double, double>> initial_profile;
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
    bool                  quiet = false;
    /// VTU, profile CSV and PNG, summary, coverage (a table law's).
    bool write_files = true;
  };
} // namespace cohflow::continuum
