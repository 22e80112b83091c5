#pragma once

// What a continuum flow run reports: the profile, the summary quantities,
// the reference comparison, the solver's counts and timings. Plain C++.

#include <coupling/rheology.h>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cohflow::continuum
{
  /// One sample of the profile along the line x = 0 (the strip's edge, the
  /// channel's centre line).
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

  /// What a scene calls its two summary quantities,
  /// FlowSummary::surface_velocity and plug_thickness (summary.txt, and
  /// alongside the unchanged keys of summary.json).
  struct SummaryNames
  {
    std::string velocity = "surface velocity"; ///< "centre velocity"
    std::string plug     = "plug thickness";   ///< "plug half-width"
  };

  struct FlowSummary
  {
    std::string scene; ///< its registered name
    std::string rheology;
    /// The material a law measured by DEM inherits from its table (grains,
    /// adhesion rule, break distance); "" for a closed form.
    std::string  material;
    unsigned int n_ranks = 1;
    std::size_t  n_cells = 0, n_dofs = 0;
    bool         converged = false;
    /// Converged because |R|/|F| reached the round-off floor (within a
    /// factor 2, roundoff_floor), above the tolerance.
    bool converged_at_roundoff_floor = false;
    bool flowing                     = false;
    /// Sentences for the user: "" when nothing is unusual.
    std::string diagnosis;
    double      epsilon = 0;
    /// The Accuracy target epsilon was chosen for (0: epsilon as given,
    /// also in the channel, whose estimate is checked after the solve).
    double accuracy = 0;

    double flux = 0; ///< m^2/s per unit width; m^3/s (channel)
    /// Largest u on the profile: the surface velocity (plane, channel), the
    /// centre velocity (chute); names.velocity says which.
    double surface_velocity = 0;
    /// Unsheared thickness from the surface (plane, channel) or plug
    /// half-width (chute); names.plug says which, plug_method how.
    double plug_thickness = 0;
    /// How plug_thickness was found: "equilibrium" (plane, chute: where
    /// the exact equilibrium stress reaches the law's yield stress, solved
    /// to round-off; equilibrium_plug() in flow_scene.h) or
    /// "finite-element stress" (channel: walking from the stress-free end,
    /// the first profile point where eta_eff |grad u| reaches it).
    std::string plug_method;
    /// The finite-element estimate, whatever plug_method says (where the
    /// plug is exact, a check of the solution).
    double       plug_thickness_from_solution = 0;
    SummaryNames names; ///< the scene's (FlowScene::summary_names())

    std::string reference; ///< name of the reference profile, "" if none
    /// ||u - u_ref|| / ||u_ref||; none without a reference, or when the
    /// reference does not flow (u_ref = 0: no relative error) or has no
    /// steady state.
    std::optional<double> reference_l2_error;
    double                reference_surface_velocity = 0;
    double                reference_plug_thickness   = 0;
    double                reference_flux             = 0;

    /// The regularization's own error, which no mesh removes: where the
    /// flow is 1D (plane, chute) ||u_reg - u|| / ||u|| of the regularized
    /// law's exact profile against the unregularized one
    /// (regularization_error() in flow_scene.h); in the channel the plug's
    /// creep, at most epsilon x plug thickness, over the surface velocity.
    /// None without a flow.
    std::optional<double> regularization_error;
    std::string           regularization_error_method;

    unsigned int picard_iterations = 0, newton_iterations = 0;
    unsigned int newton_iterations_last_stage = 0;
    unsigned int linear_solves = 0, linear_iterations = 0;
    double       final_residual = 0;
    /// Round-off floor of |R|/|F| (roundoff_floor() in
    /// nonlinear_solver.cc) of the last solve, at its final state (0 if
    /// that state's matrix was not assembled). Checked before every step:
    /// a solve whose residual reaches it (within a factor 2) is converged,
    /// wherever it lies.
    double roundoff_floor = 0;
    /// The worst case of that rounding and of the residual's evaluation
    /// (u ||(sum_j |K_ij U_j|)_i|| / ||F||): a residual that stops falling
    /// below it is at the floor too.
    double roundoff_bound = 0;
    /// Why the last solve counts as converged: "tolerance", "round-off
    /// floor" (|R|/|F| within 2 x roundoff_floor), "stagnation within the
    /// round-off bound: ..." (it stopped falling below roundoff_bound); ""
    /// when it did not converge.
    std::string  convergence_test;
    unsigned int ic_clamped_points = 0;

    unsigned int continuation_stages = 0; ///< epsilon stages, all meshes
    /// "direct" (a factorization per solve) or "AMG CG".
    std::string  linear_solver = "AMG CG";
    unsigned int amg_setups    = 0;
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

    /// Where the solver's rheology queries fell, summed over the ranks
    /// (tracked only by a law with a bounded domain: a table).
    coupling::QueryCoverage coverage;

    std::vector<ProfilePoint>  profile;
    std::vector<NonlinearStep> history;
    /// (n_dofs, reference_l2_error) per adaptive cycle.
    std::vector<std::pair<std::size_t, std::optional<double>>> cycles;

    /// The summary as JSON (without the profile, history and coverage).
    std::string
    to_json() const;
    /// A few readable lines, the coverage's last when it is tracked.
    std::string
    to_text() const;
  };
  /// FlowSummary::material of @p law: its table's material, "not recorded
  /// in the table" for a table that predates the record, "" for a closed
  /// form.
  std::string
  inherited_material(const coupling::Rheology &law);
} // namespace cohflow::continuum
