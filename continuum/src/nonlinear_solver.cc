// The nonlinear iteration (nonlinear_solver.h). The tangent and its
// safeguard are assembled by the problem (FlowSolver's assemble_system(),
// flow_solver.cc).
#include "nonlinear_solver.h"

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/trilinos_index_access.h>
#include <deal.II/lac/trilinos_solver.h>

#include <Epetra_MultiVector.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "reporting.h"

namespace cohflow::continuum
{
  using namespace dealii;

  namespace
  {
    // Eisenstat and Walker's choice 2 for the CG tolerance of inexact
    // Newton, eta_k = 0.9 (r_k / r_{k-1})^2 (safeguarded, at most 0.1), so
    // that the linear solves are only as accurate as the linearization is;
    // it never asks for more than a tenth of what the nonlinear tolerance
    // needs.
    class ForcingTerms
    {
    public:
      ForcingTerms(const NonlinearSolverSettings &settings, double tolerance)
        : settings(settings)
        , tolerance(tolerance)
      {}

      /// The relative CG tolerance of the next step at ||R|| = @p r; the
      /// sequence advances on Newton steps after the first.
      double
      next(bool advance, double r, double r_previous)
      {
        if (!settings.inexact_newton)
          return settings.linear_tolerance;
        if (advance)
          {
            const double safeguard = gamma * eta * eta;
            eta                    = gamma * std::pow(r / r_previous, 2);
            if (safeguard > 0.1)
              eta = std::max(eta, safeguard);
            eta = std::min(eta, eta_max);
          }
        return std::max(settings.linear_tolerance,
                        std::min(eta_max, std::max(eta, 0.1 * tolerance / r)));
      }

    private:
      static constexpr double        eta_max = 0.1, gamma = 0.9;
      const NonlinearSolverSettings &settings;
      const double                   tolerance;
      double                         eta = eta_max;
    };

    // Whether the last 10 steps of @p trail (|R|/|F| from the stage's
    // start on) reduced it by less than a factor 2: Newton near a solution
    // gains far more than that per step, iterates that wander at a
    // round-off floor do not. Used only with the round-off bound: far from
    // it, slow phases with such windows do converge (the default plane's
    // final mesh at epsilon = 1e-7: |R|/|F| 0.09 -> 3.3 over 10 steps, then
    // converged in 8 more; giving such attempts up for the continuation
    // ladder was tried and cost more steps than it saved).
    bool
    no_progress(const std::vector<double> &trail)
    {
      constexpr std::size_t window = 10;
      return trail.size() > window &&
             !(trail.back() <= 0.5 * trail[trail.size() - 1 - window]);
    }
  } // namespace

  NonlinearSolver::NonlinearSolver(const NonlinearSolverSettings &settings,
                                   NonlinearProblem              &problem,
                                   const IterationLog            &log)
    : settings(settings)
    , problem(problem)
    , system(problem.linear_system())
    , solution(problem.iterate())
    , log(log)
  {}

  void
  NonlinearSolver::reinit(const IndexSet &locally_owned,
                          const IndexSet &locally_relevant,
                          MPI_Comm        communicator)
  {
    comm = communicator;
    current.reinit(locally_owned, comm);
    evaluation_point.reinit(locally_owned, locally_relevant, comm);
    ghosted_update.reinit(locally_owned, locally_relevant, comm);
    amg.reset();
    matrix_ready = false;
  }

  double
  NonlinearSolver::assemble(const MPIVector &u, const AssemblyRequest &request)
  {
    matrix_ready = false;
    if (request.with_matrix)
      matrix_mode = request.mode;
    const AssemblyResult result = problem.assemble(u, request);
    counts                      = result.counts;
    return result.residual / problem.residual_scale();
  }

  // The target epsilon first (from the current solution, after Picard
  // steps); only if Newton fails there, back to that start (the last
  // converged state: the previous cycle's or the coarser mesh's solution,
  // interpolated) and through the continuation ladder epsilon * factor^k,
  // k = steps ... 0, each stage starting from the previous one. Returns
  // convergence at the target.
  //
  // The direct attempt gets the full `Max Newton iterations`, as the solver
  // before adaptive continuation had on every adaptive cycle: Kelly cycles
  // of the mu(I) channel need ~35 steps at the target epsilon (a slow phase
  // with safeguarded points at the free-surface corners, where p is at the
  // floor, I ~ 1e3 and mu(I) is flat), and from the same start the ladder
  // needs ~130 (measured, docs/performance.md). A cap of 25 turned them into
  // ladder runs.
  bool
  NonlinearSolver::solve_with_continuation(unsigned int picard_steps,
                                           double       tolerance)
  {
    const auto  &s      = settings;
    const double target = s.regularization;
    MPIVector    start  = solution;
    if (s.adaptive_continuation || s.continuation_steps == 0)
      {
        epsilon = target;
        if (nonlinear_solve(picard_steps, tolerance, s.max_newton_iterations))
          return true;
        if (s.continuation_steps == 0)
          return false;
        // Stagnation below the ladder's intermediate tolerance: the iterate
        // is closer to the target solution than any ladder stage would hand
        // on, and no direction reduces ||R|| any more. Measured on the
        // cohesive periodic strip at 263 425 DoFs: a floor at |R|/|F| ~
        // 1.4e-7, the same with CG to 1e-8 every step and at the end of the
        // ladder (round-off in the plug's stiff system, growing with the
        // DoFs, is the likely cause). Keep the state, report
        // non-convergence.
        if (stagnated &&
            log.summary.final_residual <= std::max(tolerance, 1e-6))
          {
            log.pcout << "    stagnated at eps=" << target
                      << " below the ladder's tolerance: no continuation"
                      << std::endl;
            log.summary.diagnosis +=
              "Newton stagnated at |R|/|F| = " +
              format_number(log.summary.final_residual) +
              " below the continuation's stage tolerance, where no Newton or "
              "Picard direction reduces it (a floor of this discretization, "
              "not a divergence). ";
            return false;
          }
        log.pcout << "    no convergence at eps=" << target
                  << ": continuation in epsilon from the start state"
                  << std::endl;
        solution = start;
      }
    bool ok = false;
    for (int k = s.continuation_steps; k >= 0; --k)
      {
        epsilon         = target * std::pow(s.continuation_factor, k);
        const bool last = k == 0;
        ok = nonlinear_solve(k == int(s.continuation_steps) ? picard_steps : 0,
                             last ? tolerance : std::max(tolerance, 1e-6),
                             s.max_newton_iterations);
      }
    return ok;
  }

  // Picard steps (one also when the start is worse than u = 0), then Newton
  // with a line search (line_search()) and inexact linear solves
  // (ForcingTerms), at the current epsilon.
  bool
  NonlinearSolver::nonlinear_solve(unsigned int picard_steps,
                                   double       tolerance,
                                   unsigned int max_newton_steps)
  {
    TimerOutput::Scope t(log.timer, "nonlinear solve");
    problem.set_regularization(epsilon);
    const auto mode_of = [&](unsigned int k) {
      return k < picard_steps ? Linearization::picard : Linearization::newton;
    };
    // One pass: the residual and the first step's matrix (a plain Newton
    // tangent: the direction iterate starts from the state).
    AssemblyRequest first;
    first.mode                    = mode_of(0);
    first.with_matrix             = true;
    first.restart_direction       = true;
    double     r                  = assemble(solution, first);
    const auto stop_if_not_finite = [&](double             residual,
                                        const std::string &where) {
      if (!std::isfinite(residual))
        throw NonFiniteResidual(
          "stopped: the residual |R|/|F| is " +
          std::string(std::isnan(residual) ? "NaN" : "infinite") + " " + where +
          " at regularization epsilon = " + format_number(epsilon) +
          " (Nonlinear solver/Regularization = " +
          format_number(settings.regularization) + ", " +
          std::to_string(solution.size()) +
          " DoFs): the viscosity or the law is not finite there. ");
    };
    stop_if_not_finite(r, "at the start of the nonlinear solve");
    // A start worse than u = 0 (||R|| > ||F||) gets one Picard step first
    // (its matrix is assembled again below). Grid sequencing hands over such
    // starts where the coarse mesh cannot place a plug edge or a corner
    // layer: the interpolated coarse solution has |R|/|F| = 2.3 and 3.2 on
    // the default scene's 585- and 2193-DoF meshes (the coarse Q2 solution
    // shears cells that are plug on the finer mesh), 1.5-3.2 on every mesh
    // of the mu(I) channel. From there a full Picard step (the secant
    // viscosity, stiff where the tangent is soft) gives 0.07 and 0.10, where
    // Newton took lambda = 1/16 and 1/32 (3.2 -> 2.3) first. Measured
    // (docs/performance.md): final-mesh Newton steps 11 -> 9 on the default
    // scene, 10 -> 7 on the channel at 7.4e4 DoFs.
    if (picard_steps == 0 && r > 1)
      picard_steps = 1;
    matrix_ready                 = true;
    matrix_safeguarded           = counts.safeguarded;
    const unsigned int max_steps = picard_steps + max_newton_steps;
    ForcingTerms       forcing_terms(settings, tolerance);
    double             r_previous = r, last_lambda = 1;
    unsigned int       newton = 0;
    stagnated                 = false;
    at_roundoff_floor         = false;
    floor_steps               = {};
    const bool final_stage    = tolerance <= settings.tolerance;
    floor                     = {}; // of this mesh and stage only
    std::vector<double> trail{r};   // |R|/|F| after each step of the stage
    for (unsigned int k = 0; k < max_steps && r > tolerance; ++k)
      {
        const auto    mode = mode_of(k);
        NonlinearStep step;
        step.kind    = mode == Linearization::picard ? "picard" : "newton";
        step.epsilon = epsilon;
        if (!matrix_ready || matrix_mode != mode)
          {
            assemble(solution, {mode, true});
            matrix_safeguarded = counts.safeguarded;
          }
        step.safeguarded = matrix_safeguarded;
        // At the floor ||R|| cannot tell the iterate from the discrete
        // solution; the Newton update can. Full Newton steps go on while
        // their update ||du||/||u|| falls (FloorSteps): once it stalls it
        // is rounding too. On the final stage only: the coarse meshes and
        // the epsilon ladder hand on their state at a looser tolerance
        // anyway. Measured: the periodic strip at 1.3e6 DoFs (floor
        // 1.1e-2) stopped at once on the coarse mesh's 1e-3 solution,
        // relative L2 4.75e-6 against the converged 8.93e-6; an epsilon
        // stage at floor 2.4e-3 stopped on the previous stage's plug creep.
        const bool at_floor = reached_roundoff_floor(r);
        if (at_floor && !(mode == Linearization::newton && final_stage &&
                          floor_steps.go_on()))
          break;
        floor_steps.this_step = at_floor;
        const double forcing =
          at_floor ?
            settings.linear_tolerance :
            forcing_terms.next(mode == Linearization::newton && newton > 0,
                               r,
                               r_previous);
        // After a damped step the tangent has changed where points crossed
        // between plug and sheared branch: a reused hierarchy then missed
        // its budget every time (measured on the default scene: the same
        // AMG setups, 374 -> 304 CG iterations when it is rebuilt at once).
        if (last_lambda < 1)
          amg_stale = true;
        const auto r_trial = take_step(mode, mode_of(k + 1), forcing, r, step);
        if (!r_trial)
          {
            if (stalled_within_roundoff_bound(
                  r, "no Newton or Picard direction reduces it"))
              stagnated = false;
            break;
          }
        stop_if_not_finite(*r_trial,
                           "after " + step.kind + " step " +
                             std::to_string(k + 1));
        solution      = evaluation_point;
        r_previous    = r;
        r             = *r_trial;
        last_lambda   = step.step_length;
        step.residual = r;
        log.summary.history.push_back(step);
        (mode == Linearization::picard ? log.summary.picard_iterations :
                                         log.summary.newton_iterations)++;
        newton += mode == Linearization::newton;
        log.pcout << "    " << step.kind << " eps=" << epsilon
                  << "  |R|/|F|=" << r << "  step=" << step.step_length
                  << "  CG tol=" << forcing << " its=" << step.linear_iterations
                  << (step.safeguarded ? "  safeguarded points=" +
                                           std::to_string(step.safeguarded) :
                                         "")
                  << std::endl;
        trail.push_back(r);
        if (floor_steps.this_step)
          {
            const double u_norm = solution.l2_norm();
            const double update =
              u_norm > 0 ? system.update.l2_norm() / u_norm : 0;
            floor_steps.record(update);
            log.pcout << "    at the floor: update |du|/|u| = " << update
                      << std::endl;
            continue;
          }
        if (r > tolerance && no_progress(trail) &&
            stalled_within_roundoff_bound(
              r, "it fell by less than a factor 2 in 10 steps"))
          break;
      }
    // Reported at the final state when its matrix is at hand.
    if (matrix_ready && !at_roundoff_floor)
      floor = roundoff_floor();
    log.summary.roundoff_floor               = floor.expected;
    log.summary.roundoff_bound               = floor.bound;
    log.summary.newton_iterations_last_stage = newton;
    log.summary.final_residual               = r;
    log.summary.converged_at_roundoff_floor  = at_roundoff_floor;
    if (r <= tolerance)
      log.summary.convergence_test = "tolerance";
    else if (!at_roundoff_floor)
      log.summary.convergence_test.clear();
    ++log.summary.continuation_stages;
    return r <= tolerance || at_roundoff_floor;
  }

  // Has ||R|| reached the round-off floor of the current iterate, where no
  // iteration can reduce it? Asked before every step, wherever the floor
  // lies: with a stiff plug (viscosity tau_y/epsilon) it can sit far above
  // the tolerance, 2.4e-5 on the default scene at epsilon = 1e-7 and
  // 1.5e-5 at epsilon = 1e-5 with 6 refinements, where a test only below
  // 100 tolerance let Newton wander at the floor for its 40 steps on every
  // continuation stage and report failure. Cheap: one pass over the
  // matrix's entries (no assembly, no rheology evaluation).
  //
  // roundoff_margin: the floor is the expected residual of the exact
  // discrete solution rounded to doubles; the iterates that reach it
  // scatter about it (measured: |R|/|F| between 0.78 and 1.04 times the
  // estimate over 40 steps at the floor, default scene at epsilon = 1e-7;
  // 1.05 in a case reported stalled), and the assembly's own rounding adds
  // to it. A factor 2 admits that scatter; a residual that Newton can still
  // reduce near the solution falls by far more than 2 in one step, so the
  // test stops the iteration at most one step early, at a residual of the
  // floor's size.
  bool
  NonlinearSolver::reached_roundoff_floor(const double r)
  {
    constexpr double roundoff_margin = 2;
    floor                            = roundoff_floor();
    if (!(r <= roundoff_margin * floor.expected))
      return false;
    log.pcout << "    |R|/|F| = " << r << " has reached the round-off floor "
              << floor.expected << ": converged" << std::endl;
    at_roundoff_floor            = true;
    log.summary.convergence_test = "round-off floor";
    return true;
  }

  // The second test, for a floor the expected value underestimates: the
  // residual has stopped falling (@p how) and lies within the worst case of
  // rounding, floor.bound. The expected floor is an RMS over independent
  // roundings of U; the evaluated residual also carries the assembly's own
  // rounding, whose terms are the same products K_ij U_j, summed with
  // cancellation (|R_i| << sum_j |K_ij U_j| at a solution). The bound, u
  // ||(sum_j |K_ij U_j|)_i|| / ||F||, is what a residual evaluation
  // conditioned like the tangent can be trusted to: below it the iterate's
  // residual is rounding whatever its value, and stagnation there is the
  // floor (measured: 2.1-9 times the expected floor for Q2 rows of 25
  // entries, sqrt(3 * 25) = 8.7 at most for uniform rounding). Stagnation
  // above the bound is not a round-off limit and stays a failure.
  bool
  NonlinearSolver::stalled_within_roundoff_bound(const double r,
                                                 const char  *how)
  {
    if (!(floor.bound > 0 && r <= floor.bound))
      return false;
    log.pcout << "    |R|/|F| = " << r << " stopped decreasing (" << how
              << ") within the round-off bound " << floor.bound
              << " (expected floor " << floor.expected << "): converged"
              << std::endl;
    at_roundoff_floor            = true;
    log.summary.convergence_test = std::string("stagnation within the "
                                               "round-off bound: ") +
                                   how;
    return true;
  }

  // The direction of @p mode and a line search along it; a Newton direction
  // that reduces nothing is replaced by a Picard one (not a descent
  // direction: a decreasing flow curve, or far from the solution). Returns
  // the trial's ||R|| / ||F|| (the trial state in evaluation_point), none if
  // no direction reduced ||R||: the round-off level of this discretization,
  // or a genuinely stuck iteration.
  std::optional<double>
  NonlinearSolver::take_step(const Linearization mode,
                             const Linearization next_mode,
                             const double        forcing,
                             const double        r,
                             NonlinearStep      &step)
  {
    step.linear_iterations = solve(forcing);
    double lambda = 1, r_trial = r;
    if (!line_search(r, next_mode, lambda, r_trial) &&
        mode == Linearization::newton)
      {
        step.kind = "newton->picard";
        assemble(solution, {Linearization::picard, true});
        step.linear_iterations += solve(forcing);
        if (!line_search(r, next_mode, lambda, r_trial))
          {
            log.pcout << "    stagnated at |R|/|F| = " << r << std::endl;
            stagnated = true;
            return std::nullopt;
          }
      }
    step.step_length = lambda;
    return r_trial;
  }

  // The full step u + du is tried first, assembled together with the next
  // step's matrix (one pass over the cells, one rheology evaluation per
  // quadrature point): accepted full steps are the rule, so the next step
  // assembles nothing. It is accepted if ||R|| decreases (Armijo-like,
  // c = 1e-4). Otherwise:
  // * on ||R|| (line_search_on_energy false, near the tolerance, or a path
  //   that reaches a decreasing part of the flow curve): halve lambda until
  //   ||R|| decreases;
  // * on the dissipation potential Phi(u) = int psi(|grad u|, p) - f u,
  //   whose gradient is R (p depends on x only) and which is convex along
  //   the path where tau_reg(gammadot) increases there: its slope along du
  //   is phi'(lambda) = R(u + lambda du) . du, free from each trial
  //   residual. Convexity gives Phi(lambda) <= Phi(0) + lambda phi'(lambda),
  //   so a step with phi'(lambda) <= 0 decreases Phi. The full step is taken
  //   if phi'(1) <= 0; else the root of phi' in (0, 1) is bracketed (halving
  //   from 1, then bisection) and the first trial with phi'(0) / 2 <=
  //   phi'(lambda) <= 0, or within 20 % of the bracket's upper end, is
  //   taken. Why: at a regularized plug edge the full Newton step carries
  //   quadrature points across grad u = 0 (docs/performance.md); ||R|| then
  //   grows for every lambda past the first crossing and halving stops
  //   short of it, while Phi, which is ~ tau_y |grad u| there, has its
  //   minimum along the line where the points sit in the plug. Near the
  //   tolerance (||R|| < 100 tol) the sign of phi' is round-off: ||R|| only,
  //   so that stagnation is still detected.
  // The trial state is left in evaluation_point; returns whether a step
  // was found.
  bool
  NonlinearSolver::line_search(double        r,
                               Linearization next_mode,
                               double       &lambda,
                               double       &r_trial)
  {
    lambda         = 1;
    ghosted_update = system.update;
    // system.rhs = -R(solution) still (the solve does not change it).
    const double slope0 = -(system.rhs * system.update);
    bool         energy = settings.line_search_on_energy && slope0 < 0 &&
                  r >= 100 * settings.tolerance;
    const auto trial = [&](double step, bool with_matrix, bool track) {
      current = solution;
      current.add(step, system.update);
      evaluation_point = current;
      const TrialStep along{ghosted_update, step};
      r_trial = assemble(evaluation_point,
                         {next_mode, with_matrix, false, &along, track});
      return std::isfinite(r_trial);
    };
    const auto accept = [&](bool with_matrix) {
      matrix_ready       = with_matrix;
      matrix_safeguarded = counts.safeguarded;
      problem.accept_trial();
      return true;
    };
    // Bracket of the root of phi': lo (phi' <= 0), hi (phi' > 0). Halving
    // from hi while lo = 0, bisection once lo > 0: at a plug edge phi' is
    // step-like (it jumps from ~ phi'(0) to ~ +100 |phi'(0)| where the
    // points cross grad u = 0), which defeats secant steps.
    double lo = 0, hi = 1;
    for (unsigned int k = 0; k < 10; ++k)
      {
        const bool finite = trial(lambda, k == 0, energy);
        // The path to this trial reached a decreasing part of the flow
        // curve somewhere: no convexity bound, back to ||R||.
        if (energy && counts.nonconvex > 0)
          {
            energy = false;
            ++log.summary.energy_fallbacks;
          }
        if (finite && (k == 0 || !energy) && r_trial <= (1 - 1e-4 * lambda) * r)
          return accept(k == 0);
        // At the round-off floor ||R|| is rounding: no test on it.
        if (finite && k == 0 && floor_steps.this_step)
          return accept(true);
        if (!energy)
          {
            if (k < 9)
              lambda *= 0.5;
            continue;
          }
        const double slope = finite ? -(system.rhs * system.update) :
                                      std::numeric_limits<double>::infinity();
        if (slope <= 0)
          {
            // Near the minimizer: the slope has fallen to half, or the
            // bracket is within 20 % of its upper end.
            if (k == 0 || slope >= 0.5 * slope0 || hi - lambda <= 0.2 * hi)
              {
                log.summary.energy_steps += k > 0;
                return accept(k == 0);
              }
            lo = lambda;
          }
        else
          hi = lambda;
        lambda = lo > 0 ? 0.5 * (lo + hi) : 0.5 * hi;
      }
    if (energy && lo > 0 && trial(lo, false, false))
      {
        lambda = lo; // phi'(lo) < 0: a decrease of Phi
        ++log.summary.energy_steps;
        return accept(false);
      }
    return false;
  }

  // ML checks every key of its parameter list against the full list of
  // valid ones at each setup (7 % of the default scene's nonlinear solve,
  // callgrind); the keys here are deal.II's own, so the check is skipped
  // (a key added here by hand is not checked: spell it as ML does).
  void
  NonlinearSolver::initialize_amg(
    TrilinosWrappers::PreconditionAMG &preconditioner) const
  {
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.higher_order_elements = system.higher_order_elements;
    data.smoother_sweeps       = 2;
    data.aggregation_threshold = 0.02;
    Teuchos::ParameterList              parameters;
    std::unique_ptr<Epetra_MultiVector> constant_modes;
    data.set_parameters(parameters, constant_modes, system.matrix);
    parameters.set("ML validate parameter list", false);
    preconditioner.initialize(system.matrix, parameters);
  }

  // CG + algebraic multigrid on the (symmetric positive definite) system to
  // @p relative_tolerance; a direct solve if CG stalls on a badly
  // conditioned plug. Cost control, measured as it goes (amg_rate: CG
  // iterations per decade with a fresh hierarchy; setup cost in CG
  // iterations):
  // * the hierarchy is reused across Newton steps while the extra CG
  //   iterations it costs stay below the price of a new setup; a reused one
  //   that misses its budget is rebuilt and the solve redone;
  // * inexact Newton: a solve that has not converged within twice the
  //   fresh rate is truncated if it reduced the linear residual by half
  //   (enough for a descent direction of ||R||; intermediate Newton
  //   tangents can be far worse conditioned than the final one).
  unsigned int
  NonlinearSolver::solve(const double relative_tolerance)
  {
    if (system.direct)
      return solve_directly();
    TimerOutput::Scope t(log.timer, "linear solve");
    const auto         start    = std::chrono::steady_clock::now();
    const double       rhs_norm = system.rhs.l2_norm();
    const double       decades = std::max(1.0, -std::log10(relative_tolerance));
    const bool         inexact = settings.inexact_newton;
    const auto         build   = [&] {
      TimerOutput::Scope t(log.timer, "AMG setup");
      amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      initialize_amg(*amg);
      amg_stale = false;
      amg_mode  = matrix_mode;
      ++log.summary.amg_setups;
    };
    double     last_residual = 0;
    const auto cg =
      [&](unsigned int max_steps, unsigned int &steps, bool from_zero) {
        SolverControl control(max_steps,
                              relative_tolerance * rhs_norm,
                              false,
                              false);
        if (from_zero)
          system.update = 0;
        bool ok = true;
        try
          {
            SolverCG<MPIVector> solver(control);
            solver.solve(system.matrix, system.update, system.rhs, *amg);
          }
        catch (const SolverControl::NoConvergence &)
          {
            ok = false;
          }
        steps += control.last_step();
        last_residual = control.last_value();
        return ok;
      };
    // A new hierarchy costs about as much as this many CG steps (measured:
    // 20-60 on 2D Q2 meshes of 1e3-1e5 DoFs); a constant, not a timing, so
    // that runs are reproducible and all ranks decide alike.
    constexpr double setup_in_steps = 20.0;
    const auto       budget         = [&] {
      return static_cast<unsigned int>(
        std::ceil(std::max(10.0, 2 * amg_rate * decades)));
    };

    // A hierarchy is reused only for the linearization it was built for: the
    // Newton tangent is a different operator from the Picard secant (soft
    // along the stress direction where the secant is stiff); the first Newton
    // step on the Picard hierarchy took 62 CG iterations at tolerance 0.1 on
    // the default scene's final mesh.
    bool reused = amg && !amg_stale && amg_mode == matrix_mode &&
                  settings.reuse_preconditioner;
    if (!reused)
      build();
    unsigned int iterations = 0;
    bool         converged  = false;
    if (reused)
      {
        converged =
          cg(static_cast<unsigned int>(budget() + std::ceil(setup_in_steps)),
             iterations,
             true);
        if (converged && iterations > amg_rate * decades + setup_in_steps)
          amg_stale = true;
        if (!converged)
          {
            build();
            reused = false;
          }
      }
    if (!converged)
      {
        const unsigned int before = iterations;
        converged =
          cg(inexact && amg_rate > 0 ? budget() : 5000, iterations, true);
        if (converged)
          amg_rate = (iterations - before) / decades;
        else if (inexact && amg_rate > 0 && last_residual <= 0.5 * rhs_norm)
          {
            converged = true;
            ++log.summary.truncated_linear_solves;
          }
        else
          converged = cg(5000, iterations, false);
      }
    if (!converged)
      {
        factorize_and_solve();
        log.summary.diagnosis += "CG stalled once; a direct solve was used. ";
      }
    system.constraints.distribute(system.update);
    ++log.summary.linear_solves;
    log.summary.linear_iterations += iterations;
    log.summary.linear_solve_time += seconds_since(start);
    return iterations;
  }

  void
  NonlinearSolver::factorize_and_solve()
  {
    SolverControl                  control;
    TrilinosWrappers::SolverDirect direct(control);
    system.update = 0;
    direct.solve(system.matrix, system.update, system.rhs);
  }

  // Exact to round-off: no iterations, nothing reused (the factorization of
  // a strip's banded matrix costs about as much as a few CG iterations).
  unsigned int
  NonlinearSolver::solve_directly()
  {
    TimerOutput::Scope t(log.timer, "linear solve");
    const auto         start = std::chrono::steady_clock::now();
    factorize_and_solve();
    system.constraints.distribute(system.update);
    ++log.summary.linear_solves;
    log.summary.linear_solve_time += seconds_since(start);
    return 0;
  }

  // The residual that the exact discrete solution U* would show once
  // rounded to doubles, relative to ||F||: no iteration can be expected to
  // get below it. Rounding changes U*_j by d_j, uniform in +-u |U*_j| (u =
  // 2^-53, variance u^2 U_j^2 / 3), so R changes by K d with K the tangent
  // at the solution and E||K d||^2 = (u^2/3) sum_ij K_ij^2 U_j^2. It is
  // large where a plug's viscosity tau_y/epsilon multiplies velocities of
  // O(u_s) on small cells: per DoF K_ij ~ eta while F_i ~ f h^2, so the
  // floor grows as 4 per global refinement. Evaluated with the system
  // matrix (the tangent at the current iterate) and the current iterate.
  RoundoffFloor
  NonlinearSolver::roundoff_floor() const
  {
    const double unit = std::numeric_limits<double>::epsilon() / 2;
    // Epetra's local rows and columns (deal.II's row iterators copy a row
    // per entry: minutes on 2.6e5 DoFs).
    const Epetra_CrsMatrix &A = system.matrix.trilinos_matrix();
    std::vector<double>     u_column(A.NumMyCols());
    for (int c = 0; c < A.NumMyCols(); ++c)
      u_column[c] = solution(TrilinosWrappers::global_index(A.ColMap(), c));
    double sum = 0, sum_bound = 0;
    for (int row = 0; row < A.NumMyRows(); ++row)
      {
        if (system.constraints.is_constrained(
              TrilinosWrappers::global_index(A.RowMap(), row)))
          continue;
        int     n       = 0;
        double *values  = nullptr;
        int    *columns = nullptr;
        A.ExtractMyRowView(row, n, values, columns);
        double row_sum = 0;
        for (int k = 0; k < n; ++k)
          {
            const double e = values[k] * u_column[columns[k]];
            sum += e * e;
            row_sum += std::abs(e);
          }
        sum_bound += row_sum * row_sum;
      }
    sum                = Utilities::MPI::sum(sum, comm);
    sum_bound          = Utilities::MPI::sum(sum_bound, comm);
    const double scale = unit / problem.residual_scale();
    return {scale * std::sqrt(sum / 3), scale * std::sqrt(sum_bound)};
  }

  // The yardstick for the nonlinear solve (design section 9): one linear
  // solve of the same size done from scratch, i.e. assemble the Newton
  // tangent at the solution, build a fresh AMG, CG from zero to
  // `Linear tolerance` (or factorize, LinearSystem::direct). Nothing of it
  // is kept.
  void
  NonlinearSolver::measure_one_linear_solve()
  {
    const auto      start = std::chrono::steady_clock::now();
    const double    cpu0  = cpu_seconds();
    AssemblyRequest tangent; // the plain tangent at the solution
    tangent.mode              = Linearization::newton;
    tangent.with_matrix       = true;
    tangent.restart_direction = true;
    assemble(solution, tangent);
    SolverControl control(5000,
                          settings.linear_tolerance * system.rhs.l2_norm(),
                          false,
                          false);
    if (system.direct)
      factorize_and_solve();
    else
      try
        {
          TrilinosWrappers::PreconditionAMG fresh;
          initialize_amg(fresh);
          system.update = 0;
          SolverCG<MPIVector> cg(control);
          cg.solve(system.matrix, system.update, system.rhs, fresh);
        }
      catch (const SolverControl::NoConvergence &)
        {}
    log.summary.one_linear_solve_time     = seconds_since(start);
    log.summary.one_linear_solve_cpu_time = cpu_seconds() - cpu0;
    log.summary.one_linear_solve_iterations =
      system.direct ? 0 : control.last_step();
    matrix_ready = false;
  }
} // namespace cohflow::continuum
