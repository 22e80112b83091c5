#pragma once

// FlowSolver's insides (deal.II), shared by its two translation units as
// ASPECT's Simulator is: flow_solver.cc holds the tutorial steps (run,
// make_grid, setup_system, assemble_system, refine_mesh,
// process_solution, output_results), nonlinear_solver.cc the nonlinear
// iteration (Picard, Newton with line search and the positive-definite
// safeguard, continuation in epsilon) and its linear solves. Included by
// those two files only.

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/tensor.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <continuum/flow_scene.h>
#include <continuum/flow_solver.h>

#include <chrono>
#include <ctime>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "flow_curve.h"

namespace cohflow::continuum
{
  constexpr int dim = 2;
  using MPIVector   = dealii::TrilinosWrappers::MPI::Vector;

  enum class Linearization
  {
    picard,
    newton
  };

  /// The linear system of one linearization, assembled in the same pass as
  /// the residual it belongs to.
  struct LinearSystem
  {
    dealii::AffineConstraints<double>      constraints;
    dealii::TrilinosWrappers::SparseMatrix matrix;
    MPIVector                              rhs;    ///< -R(u)
    MPIVector                              update; ///< the solved step
    /// The linearization the matrix holds.
    Linearization mode = Linearization::picard;
    /// matrix and rhs hold `mode` at the accepted solution.
    bool ready = false;
    /// Points where that matrix's tangent was cut (the safeguard).
    unsigned int safeguarded = 0;
  };

  /// The AMG hierarchy kept across Newton steps (reuse_preconditioner);
  /// reset with the mesh.
  struct PreconditionerCache
  {
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    /// CG iterations per decade on a fresh hierarchy.
    double rate  = 0;
    bool   stale = false;
    /// The linearization the hierarchy was built for.
    Linearization mode = Linearization::picard;
  };

  /// Primal-dual Newton: the direction iterate w at each quadrature point
  /// (index active_cell_index * n_q + q) of the accepted state, and the one
  /// of the last line-search trial.
  struct DirectionField
  {
    std::vector<dealii::Tensor<1, dim>> accepted, trial;
    /// The next assembly sets w = grad u / |grad u|_reg (a plain Newton
    /// step).
    bool reset = true;
  };

  /// What the last assembly counted, summed over the ranks.
  struct AssemblyCounts
  {
    unsigned int safeguarded = 0; ///< tangent cut by the safeguard
    unsigned int clamped     = 0; ///< Ic clamped below 1
    /// Trial points whose path from the accepted state reached a rate
    /// where the flow curve decreases (no convexity of the potential).
    unsigned int nonconvex = 0;
  };

  /// A line-search trial u = u0 + lambda du (du ghosted): the accepted
  /// state's gradient follows, and the direction iterate is advanced to it.
  struct TrialStep
  {
    const MPIVector &update;
    double           lambda;
  };

  /// Why the last nonlinear_solve() stopped short of its step budget.
  struct StopReason
  {
    /// Neither a Newton nor a Picard direction reduced ||R||.
    bool stagnated = false;
    /// |R|/|F| fell below roundoff_floor().
    bool at_roundoff_floor = false;
  };

  /// A residual or tolerance for a diagnosis (std::to_string prints 1e-7
  /// as 0.000000).
  inline std::string
  format_number(const double x)
  {
    std::ostringstream o;
    o << std::setprecision(3) << x;
    return o.str();
  }

  /// Process CPU time [s]: on a shared machine the honest cost.
  inline double
  cpu_seconds()
  {
    return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  }

  inline double
  seconds_since(std::chrono::steady_clock::time_point start)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         start)
      .count();
  }

  class FlowSolver::Implementation
  {
  public:
    Implementation(const FlowProblem        &problem,
                   const coupling::Rheology &law,
                   MPI_Comm                  communicator);

    FlowSummary
    run(const OutputSettings &output);

    void
    set_reference(const std::string &name, std::function<double(double)> f)
    {
      reference.name     = name;
      reference.velocity = std::move(f);
    }

  private:
    // flow_solver.cc: the tutorial steps.
    void
    start_run(const OutputSettings &output);
    void
    make_grid();
    void
    setup_system();
    /// The pressure the law sees: the scene's, floored.
    double
    pressure(const dealii::Point<dim> &x) const;
    /// Assembles the residual R(u) (rhs = -R) and, with @p with_matrix,
    /// the matrix of @p mode; returns ||R|| over the unconstrained DoFs.
    double
    assemble_system(const MPIVector &u,
                    Linearization    mode,
                    bool             with_matrix,
                    const TrialStep *trial = nullptr);
    class CellAssembly;
    struct PointState;
    void
    prepare_direction_field(unsigned int n_q, bool is_trial);
    void
    assemble_cell(CellAssembly &a);
    PointState
    point_state(CellAssembly &a, unsigned int q);
    dealii::Tensor<1, dim>
    direction(const CellAssembly &a, unsigned int q, const PointState &s);
    double
    tangent_coefficient(Linearization                 mode,
                        const PointState             &s,
                        const dealii::Tensor<1, dim> &w);
    void
    add_point(CellAssembly                 &a,
              unsigned int                  q,
              const PointState             &s,
              const dealii::Tensor<1, dim> &w,
              double                        c) const;
    double
    residual(const MPIVector &u);
    void
    solve_with_grid_sequencing();
    void
    solve_adaptive_cycle(unsigned int cycle);
    /// Kelly-flagged cells, or @p everywhere (grid sequencing); the
    /// solution is interpolated to the new mesh.
    void
    refine_mesh(bool everywhere = false);
    unsigned int
    n_coarse_levels() const
    {
      return std::min(problem.solver.coarse_mesh_levels,
                      problem.discretization.global_refinements);
    }
    void
    process_solution();
    void
    sample_profile();
    double
    flux() const;
    void
    compare_with_reference();
    void
    output_results(unsigned int cycle);
    void
    diagnose_result();
    FlowSummary
    finish_run(std::chrono::steady_clock::time_point start);

    // nonlinear_solver.cc: the nonlinear iteration and its linear solves.
    bool
    solve_with_continuation(unsigned int picard_steps, double tolerance);
    bool
    nonlinear_solve(unsigned int picard_steps,
                    double       tolerance,
                    unsigned int max_newton_steps);
    bool
    below_roundoff_floor(double r, double tolerance);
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
    unsigned int
    solve(double relative_tolerance);
    double
    roundoff_floor() const;
    void
    initialize_amg(dealii::TrilinosWrappers::PreconditionAMG &amg) const;
    void
    measure_one_linear_solve();

    MPI_Comm                         comm;
    const FlowProblem                problem;
    const coupling::Rheology        &law;
    const std::unique_ptr<FlowScene> scene;
    const FlowDomain                 domain;
    /// The pressure floor: a fraction of the scene's largest pressure.
    const double                         p_max, p_min;
    dealii::ConditionalOStream           pcout;
    std::unique_ptr<dealii::TimerOutput> timer;
    OutputSettings                       output;

    dealii::parallel::distributed::Triangulation<dim> triangulation;
    dealii::FE_Q<dim>                                 fe;
    dealii::DoFHandler<dim>                           dof_handler;
    dealii::IndexSet    locally_owned, locally_relevant;
    LinearSystem        system;
    MPIVector           solution; ///< ghosted
    MPIVector           current, evaluation_point;
    MPIVector           ghosted_update; ///< system.update with ghosts
    double              load_norm = 1;  ///< ||F||
    DirectionField      dual;
    PreconditionerCache amg;
    AssemblyCounts      counts;
    /// Count AssemblyCounts::nonconvex at all (an energy line search).
    bool            track_convexity = false;
    DecreasingRates decreasing_rates;
    double          epsilon = 0;
    StopReason      stop;

    SceneReference                              reference;
    FlowSummary                                 summary;
    std::vector<std::pair<double, std::string>> pvd_records;
  };
} // namespace cohflow::continuum
