#pragma once

// The nonlinear iteration of the flow solver (design §5, ASPECT's
// approach): Picard steps, then Newton with a line search and a
// positive-definite safeguard on the tangent, continuation in the
// regularization epsilon when the target fails, and the linear solves (CG
// with a reused algebraic multigrid, inexact Newton). It works on a
// NonlinearProblem, which assembles; it knows nothing of meshes, scenes or
// output. deal.II (Trilinos vectors): included by the solver's two
// translation units only.

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/timer.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <continuum/flow_problem.h>
#include <continuum/flow_summary.h>

#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace cohflow::continuum
{
  using MPIVector = dealii::TrilinosWrappers::MPI::Vector;

  enum class Linearization
  {
    picard,
    newton
  };

  /// The linear system of one linearization: the problem assembles it,
  /// the iteration solves it.
  struct LinearSystem
  {
    dealii::AffineConstraints<double>      constraints;
    dealii::TrilinosWrappers::SparseMatrix matrix;
    MPIVector                              rhs;    ///< -R(u)
    MPIVector                              update; ///< the solved step
    /// Q_k with k > 1 (the AMG is told).
    bool higher_order_elements = false;
    /// Factorize instead of AMG-CG (LinearSolver::direct).
    bool direct = false;
  };

  /// A line-search trial u = u0 + lambda du (du ghosted): the accepted
  /// state's gradient follows, and the direction iterate is advanced to it.
  struct TrialStep
  {
    const MPIVector &update;
    double           lambda;
  };

  /// What one assembly pass is asked to compute.
  struct AssemblyRequest
  {
    Linearization mode        = Linearization::picard;
    bool          with_matrix = false;
    /// Primal-dual Newton: restart the direction iterate at grad u /
    /// |grad u|_reg (a plain Newton tangent).
    bool             restart_direction = false;
    const TrialStep *trial             = nullptr;
    /// Count the trial points whose path from the accepted state reaches a
    /// rate where the flow curve decreases (an energy line search).
    bool track_convexity = false;
  };

  /// What an assembly pass counted, summed over the ranks.
  struct AssemblyCounts
  {
    unsigned int safeguarded = 0; ///< tangent cut by the safeguard
    unsigned int clamped     = 0; ///< Ic clamped below 1
    /// Trial points whose path left the increasing flow curve.
    unsigned int nonconvex = 0;
  };

  struct AssemblyResult
  {
    double         residual = 0; ///< ||R|| over the unconstrained DoFs
    AssemblyCounts counts;
  };

  /// The discrete system R(u) = 0 as the iteration sees it.
  class NonlinearProblem
  {
  public:
    virtual ~NonlinearProblem() = default;

    /// The system assemble() fills.
    virtual LinearSystem &
    linear_system() = 0;

    /// The iterate u (ghosted), updated in place.
    virtual MPIVector &
    iterate() = 0;

    /// ||F||: residuals are reported relative to it.
    virtual double
    residual_scale() const = 0;

    /// The regularization epsilon of the assemblies that follow.
    virtual void
    set_regularization(double epsilon) = 0;

    /// -R(u) into linear_system().rhs and, if asked, the matrix.
    virtual AssemblyResult
    assemble(const MPIVector &u, const AssemblyRequest &request) = 0;

    /// The last trial's direction iterate becomes the accepted one.
    virtual void
    accept_trial() = 0;
  };

  /// Where the iteration reports.
  struct IterationLog
  {
    FlowSummary                &summary;
    dealii::ConditionalOStream &pcout;
    dealii::TimerOutput        &timer;
  };

  /// The residual became NaN or infinite: the solve stops at once (every
  /// rank: the norm is global); the message says where.
  class NonFiniteResidual : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// The residual |R|/|F| below which rounding, not the iteration, sets
  /// the residual (NonlinearSolver::roundoff_floor()).
  struct RoundoffFloor
  {
    /// The expected residual of the exact discrete solution rounded to
    /// doubles: (u/sqrt 3) ||K diag(U)||_F / ||F||.
    double expected = 0;
    /// The worst case of the same rounding, and of the residual's own
    /// evaluation, which sums K_ij U_j: u ||(sum_j |K_ij U_j|)_i|| / ||F||
    /// (at most sqrt(3 n) times expected for rows of n entries).
    double bound = 0;
  };

  class NonlinearSolver
  {
  public:
    NonlinearSolver(const NonlinearSolverSettings &settings,
                    NonlinearProblem              &problem,
                    const IterationLog            &log);

    /// Lays the work vectors out on a new mesh and drops the AMG hierarchy.
    void
    reinit(const dealii::IndexSet &locally_owned,
           const dealii::IndexSet &locally_relevant,
           MPI_Comm                comm);

    /// The target epsilon first; the continuation ladder only if that
    /// fails. Returns convergence at the target.
    bool
    solve_with_continuation(unsigned int picard_steps, double tolerance);

    /// One linear solve of the final size from scratch, timed (the
    /// yardstick of the nonlinear solve's cost).
    void
    measure_one_linear_solve();

  private:
    bool
    nonlinear_solve(unsigned int picard_steps,
                    double       tolerance,
                    unsigned int max_newton_steps);
    bool
    reached_roundoff_floor(double r);
    bool
    stalled_within_roundoff_bound(double r, const char *how);
    std::optional<double>
    take_step(Linearization  mode,
              Linearization  next_mode,
              double         forcing,
              double         r,
              NonlinearStep &step);
    bool
    line_search(double        r,
                Linearization next_mode,
                double       &lambda,
                double       &r_trial);
    /// Assembles (the residual relative to ||F||), tracking what the
    /// matrix holds.
    double
    assemble(const MPIVector &u, const AssemblyRequest &request);
    unsigned int
    solve(double relative_tolerance);
    RoundoffFloor
    roundoff_floor() const;
    void
    initialize_amg(dealii::TrilinosWrappers::PreconditionAMG &amg) const;
    /// system.update = the matrix's factorization applied to the rhs.
    void
    factorize_and_solve();
    unsigned int
    solve_directly();

    const NonlinearSolverSettings &settings;
    NonlinearProblem              &problem;
    LinearSystem                  &system;
    MPIVector                     &solution;
    const IterationLog             log;
    MPI_Comm                       comm = MPI_COMM_WORLD;

    MPIVector current, evaluation_point;
    MPIVector ghosted_update; ///< system.update with ghosts

    /// The AMG hierarchy kept across Newton steps
    /// (reuse_preconditioner), dropped with the mesh; rate: CG iterations
    /// per decade on a fresh hierarchy.
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    /// Full Newton steps at the round-off floor (nonlinear_solve()): taken
    /// whatever ||R|| does (line_search()), while their updates fall.
    struct FloorSteps
    {
      bool         this_step   = false; ///< the current step is one
      unsigned int taken       = 0;
      double       last_update = std::numeric_limits<double>::infinity();
      bool         falling     = true;

      /// Another one: at most 10, while ||du||/||u|| halves and exceeds
      /// 1e-12 (no digit the summary reports).
      bool
      go_on() const
      {
        return taken < 10 && falling;
      }

      void
      record(double update)
      {
        falling     = update > 1e-12 && !(update > 0.5 * last_update);
        last_update = update;
        ++taken;
      }
    } floor_steps;
    double amg_rate  = 0;
    bool   amg_stale = false;
    /// The linearization the hierarchy was built for, and the matrix's.
    Linearization amg_mode = Linearization::picard, matrix_mode = amg_mode;
    /// The matrix and rhs hold matrix_mode at the accepted solution
    /// (assembled in the same pass as its residual), cut at this many
    /// points by the safeguard.
    bool         matrix_ready       = false;
    unsigned int matrix_safeguarded = 0;
    /// Counts of the last assembly.
    AssemblyCounts counts;
    double         epsilon = 0;
    /// The last nonlinear_solve() stopped because neither a Newton nor a
    /// Picard direction reduced ||R||, or at the round-off floor.
    bool stagnated = false, at_roundoff_floor = false;
    /// The floor at the current iterate (with the matrix at hand).
    RoundoffFloor floor;
  };
} // namespace cohflow::continuum
