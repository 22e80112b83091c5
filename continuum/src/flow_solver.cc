// The deal.II solver behind continuum/flow_solver.h: the tutorial steps
// (step-15/step-57): run() -> make_grid, setup_system, the nonlinear solve
// {assemble_system, solve} (NonlinearSolver, nonlinear_solver.h),
// process_solution, output_results, refine_mesh. What is particular to a
// scene comes from its FlowScene (flow_scene.h).
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/tensor.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/grid_refinement.h>
#include <deal.II/distributed/solution_transfer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

#include <continuum/collective.h>
#include <continuum/flow_scene.h>
#include <continuum/flow_solver.h>
#include <coupling/output_directory.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "flow_curve.h"
#include "flow_mesh.h"
#include "flow_postprocessor.h"
#include "nonlinear_solver.h"
#include "profile_files.h"
#include "reporting.h"
#include "strip_profile.h"

namespace cohflow::continuum
{
  constexpr int dim = 2;

  /// Primal-dual Newton: the direction iterate w at each quadrature point
  /// (index active_cell_index * n_q + q) of the accepted state, and the one
  /// of the last line-search trial.
  struct DirectionField
  {
    std::vector<dealii::Tensor<1, dim>> accepted, trial;
  };

  // The tutorial steps' state: mesh, finite elements, the linear system,
  // the scene and its reference, the summary. It is the NonlinearProblem the
  // nonlinear iteration works on (assemble_system() and the direction field
  // of primal-dual Newton).
  class FlowSolver::Implementation : private NonlinearProblem
  {
  public:
    Implementation(const FlowProblem        &problem,
                   const coupling::Rheology &law,
                   MPI_Comm                  communicator);

    FlowSummary
    run(const OutputSettings &output);

    std::size_t
    assemble_tangent_at_solution()
    {
      AssemblyRequest tangent;
      tangent.mode        = Linearization::newton;
      tangent.with_matrix = true;
      assemble_system(solution, tangent);
      return triangulation->n_locally_owned_active_cells();
    }

  private:
    void
    start_run(const OutputSettings &output);
    /// Lowers epsilon for the Accuracy target (1D flows).
    void
    choose_regularization();
    void
    make_grid();
    void
    setup_system();
    /// The pressure the law sees: the scene's, floored.
    double
    pressure(const dealii::Point<dim> &x) const;

    /// Assembles the residual R(u) (rhs = -R) and, if asked, the matrix
    /// of the request's linearization.
    AssemblyResult
    assemble_system(const MPIVector &u, const AssemblyRequest &request);
    class CellAssembly;
    struct PointState;
    /// Sizes the direction field for the mesh; whether it restarted it.
    bool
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

    void
    solve_with_grid_sequencing();
    void
    solve_adaptive_cycle(unsigned int cycle);
    /// Kelly-flagged cells, or @p everywhere (grid sequencing); the
    /// solution is interpolated to the new mesh.
    void
    refine_mesh(bool everywhere = false);
    void
    double_strip_rows();
    /// u on the first mesh from NonlinearSolverSettings::initial_profile.
    void
    start_from_initial_profile();
    unsigned int
    n_coarse_levels() const
    {
      // An initial profile is the start the coarse meshes would make.
      if (!problem.solver.initial_profile.empty())
        return 0;
      return std::min(problem.solver.coarse_mesh_levels,
                      problem.discretization.global_refinements);
    }
    void
    process_solution();
    void
    estimate_regularization_error();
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
    void
    diagnose_regularization();
    FlowSummary
    finish_run(std::chrono::steady_clock::time_point start);

    // NonlinearProblem
    LinearSystem &
    linear_system() override
    {
      return system;
    }
    MPIVector &
    iterate() override
    {
      return solution;
    }
    double
    residual_scale() const override
    {
      return load_norm;
    }
    void
    set_regularization(double epsilon) override;
    AssemblyResult
    assemble(const MPIVector &u, const AssemblyRequest &request) override
    {
      return assemble_system(u, request);
    }
    void
    accept_trial() override;

    MPI_Comm    comm;
    FlowProblem problem; ///< its epsilon lowered for an Accuracy target
    const coupling::Rheology        &law;
    const std::unique_ptr<FlowScene> scene;
    const FlowDomain                 domain;
    /// The pressure floor: a fraction of the scene's largest pressure.
    const double                         p_max, p_min;
    dealii::ConditionalOStream           pcout;
    std::unique_ptr<dealii::TimerOutput> timer;
    OutputSettings                       output;

    using Mesh = dealii::parallel::distributed::Triangulation<dim>;
    std::unique_ptr<Mesh> triangulation; ///< replaced on a strip (make_grid())
    dealii::FE_Q<dim>     fe;
    dealii::DoFHandler<dim> dof_handler;
    /// Global refinements of the current mesh (a strip's rows: cells_s
    /// times 2^level).
    unsigned int                     mesh_level = 0;
    dealii::IndexSet                 locally_owned, locally_relevant;
    LinearSystem                     system;
    MPIVector                        solution;      ///< ghosted
    double                           load_norm = 1; ///< ||F||
    DirectionField                   dual;
    AssemblyCounts                   counts; ///< of the last assembly
    DecreasingRates                  decreasing_rates;
    double                           epsilon = 0;
    std::unique_ptr<NonlinearSolver> nonlinear;

    SceneReference                              reference;
    std::optional<RegularizationError>          regularization;
    FlowSummary                                 summary;
    std::vector<std::pair<double, std::string>> pvd_records;
  };

  using namespace dealii;

  namespace
  {
    /// A file made by @p write into memory, then written atomically with
    /// the system's reason on failure (a stream's failure says nothing).
    void
    write_checked(const std::filesystem::path               &file,
                  const std::function<void(std::ostream &)> &write)
    {
      std::ostringstream out;
      write(out);
      coupling::write_text_atomically(file, out.str());
    }

    class ReferenceVelocity : public Function<dim>
    {
    public:
      explicit ReferenceVelocity(std::function<double(double)> f)
        : velocity(std::move(f))
      {}
      double
      value(const Point<dim> &x, const unsigned int) const override
      {
        return velocity(x[1]);
      }

    private:
      std::function<double(double)> velocity;
    };

    // Derived fields for ParaView: shear rate, p, I, eta_eff, stress.
    // The coverage of every rank: counts add up, ranges widen.
    coupling::QueryCoverage
    over_all_ranks(coupling::QueryCoverage c, const MPI_Comm comm)
    {
      using namespace Utilities::MPI;
      for (auto *n : {&c.n_queries,
                      &c.n_inside,
                      &c.n_below_I,
                      &c.n_above_I,
                      &c.n_below_eta,
                      &c.n_above_eta,
                      &c.n_flagged,
                      &c.n_with_error})
        *n = sum(*n, comm);
      c.sum_relative_error = sum(c.sum_relative_error, comm);
      c.min_I              = min(c.min_I, comm);
      c.min_eta            = min(c.min_eta, comm);
      c.max_I              = max(c.max_I, comm);
      c.max_eta            = max(c.max_eta, comm);
      c.max_relative_error = max(c.max_relative_error, comm);
      return c;
    }
  } // namespace

  FlowSolver::Implementation::Implementation(const FlowProblem        &problem,
                                             const coupling::Rheology &law,
                                             MPI_Comm communicator)
    : comm(communicator)
    , problem(problem)
    , law(law)
    , scene(create_scene(problem.geometry, law.grains()))
    , domain(scene->domain(problem.discretization))
    , p_max(scene->max_pressure())
    , p_min(problem.solver.pressure_floor * p_max)
    , pcout(std::cout, false)
    , triangulation(std::make_unique<Mesh>(communicator))
    , fe(problem.discretization.degree)
    , dof_handler(*triangulation)
    , epsilon(problem.solver.regularization)
    , reference(scene->reference(law, problem.solver.pressure_floor))
  {}

  double
  FlowSolver::Implementation::pressure(const Point<dim> &x) const
  {
    return std::max(scene->pressure(x[0], x[1]), p_min);
  }


  // The mesh of global refinement mesh_level: the coarse rectangle refined
  // mesh_level times, or a strip's rows multiplied by 2^mesh_level (its
  // finest cells square, strip_domain()).
  void
  FlowSolver::Implementation::make_grid()
  {
    Mesh              &mesh   = *triangulation;
    const bool         graded = domain.grading > 1;
    const unsigned int rows =
      domain.refine_rows_only ? domain.cells_s << mesh_level : domain.cells_s;
    GridGenerator::subdivided_hyper_rectangle(
      mesh,
      {domain.cells_x, rows},
      graded ? Point<dim>(-1, 0) : Point<dim>(domain.x_min, domain.s_min),
      graded ? Point<dim>(1, 1) : Point<dim>(domain.x_max, domain.s_max),
      true);
    if (graded)
      {
        const GradedRectangle chart(domain);
        GridTools::transform(
          [&](const Point<dim> &p) { return chart.push_forward(p); }, mesh);
        mesh.set_all_manifold_ids(1);
        mesh.set_manifold(1, chart);
      }
    if (domain.periodic_x)
      {
        std::vector<GridTools::PeriodicFacePair<Mesh::cell_iterator>> pairs;
        GridTools::collect_periodic_faces(mesh, 0, 1, 0, pairs);
        mesh.add_periodicity(pairs);
      }
    if (!domain.refine_rows_only)
      mesh.refine_global(mesh_level);
  }

  void
  FlowSolver::Implementation::start_from_initial_profile()
  {
    const auto &profile = problem.solver.initial_profile;
    if (profile.empty())
      return;
    const auto u = [&profile](const double s) {
      const auto above =
        std::lower_bound(profile.begin(),
                         profile.end(),
                         s,
                         [](const auto &p, double v) { return p.first < v; });
      if (above == profile.begin())
        return above->second;
      if (above == profile.end())
        return profile.back().second;
      const auto &[s1, u1] = *above;
      const auto &[s0, u0] = *std::prev(above);
      const double t       = (s - s0) / (s1 - s0);
      return u0 + t * (u1 - u0);
    };
    MPIVector start(locally_owned, comm);
    VectorTools::interpolate(dof_handler,
                             ScalarFunctionFromFunctionObject<dim>(
                               [&u](const Point<dim> &x) { return u(x[1]); }),
                             start);
    system.constraints.distribute(start);
    solution = start;
  }

  // A strip's next global refinement: a new mesh with twice the rows, the
  // profile carried over exactly (StripProfile); the old mesh goes once the
  // DoFHandler has left it.
  void
  FlowSolver::Implementation::double_strip_rows()
  {
    const StripProfile profile(dof_handler, solution, comm);
    auto old = std::exchange(triangulation, std::make_unique<Mesh>(comm));
    ++mesh_level;
    make_grid();
    dof_handler.reinit(*triangulation);
    old.reset();
    setup_system();
    MPIVector transferred(locally_owned, comm);
    VectorTools::interpolate(dof_handler, profile, transferred);
    system.constraints.distribute(transferred);
    solution = transferred;
  }

  void
  FlowSolver::Implementation::setup_system()
  {
    TimerOutput::Scope t(*timer, "setup");
    dof_handler.distribute_dofs(fe);
    locally_owned = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);

    auto &constraints = system.constraints;
    constraints.clear();
    constraints.reinit(locally_relevant);
    DoFTools::make_hanging_node_constraints(dof_handler, constraints);
    if (domain.periodic_x)
      DoFTools::make_periodicity_constraints(dof_handler, 0, 1, 0, constraints);
    for (const Side wall : domain.walls)
      VectorTools::interpolate_boundary_values(dof_handler,
                                               static_cast<types::boundary_id>(
                                                 wall),
                                               Functions::ZeroFunction<dim>(),
                                               constraints);
    constraints.close();

    DynamicSparsityPattern dsp(locally_relevant);
    DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    SparsityTools::distribute_sparsity_pattern(dsp,
                                               locally_owned,
                                               comm,
                                               locally_relevant);
    system.matrix.reinit(locally_owned, locally_owned, dsp, comm);
    solution.reinit(locally_owned, locally_relevant, comm);
    dual = DirectionField();
    system.update.reinit(locally_owned, comm);
    system.rhs.reinit(locally_owned, comm);
    system.higher_order_elements = fe.degree > 1;
    const auto solver            = problem.solver.linear_solver;
    system.direct =
      solver == LinearSolver::direct ||
      (solver == LinearSolver::automatic && domain.refine_rows_only);
    summary.linear_solver = system.direct ? "direct" : "AMG CG";
    nonlinear->reinit(locally_owned, locally_relevant, comm);

    // ||F||: the residual at u = 0 is minus the load vector.
    MPIVector       zero(locally_owned, locally_relevant, comm);
    AssemblyRequest load;
    load.restart_direction = true;
    load_norm              = assemble_system(zero, load).residual;
    if (!(load_norm > 0))
      load_norm = 1;
  }

  // One pass of assemble_system(): what it computes, and the scratch space
  // reused from cell to cell.
  class FlowSolver::Implementation::CellAssembly
  {
  public:
    CellAssembly(const FE_Q<dim>       &fe,
                 const MPIVector       &u,
                 const AssemblyRequest &request,
                 const double           body_force)
      // degree + 2 points per direction. degree + 1 (as step-15) was
      // tried: 6-22 % fewer instructions, the same nonlinear / linear
      // ratio, but the periodic strip at 263 425 DoFs then stagnated at
      // 1.1x its round-off floor instead of below it (docs/performance.md).
      : quadrature(fe.degree + 2)
      , fe_values(fe,
                  quadrature,
                  update_values | update_gradients | update_quadrature_points |
                    update_JxW_values)
      , dofs_per_cell(fe.n_dofs_per_cell())
      , n_q(quadrature.size())
      , u(u)
      , mode(request.mode)
      , with_matrix(request.with_matrix)
      , trial(request.trial)
      , track_convexity(request.track_convexity)
      , body_force(body_force)
      , matrix(dofs_per_cell, dofs_per_cell)
      , rhs(dofs_per_cell)
      , gx(dofs_per_cell)
      , gy(dofs_per_cell)
      , tx(dofs_per_cell)
      , ty(dofs_per_cell)
      , u_local(dofs_per_cell)
      , du_local(dofs_per_cell)
      , dofs(dofs_per_cell)
    {}

    const QGauss<dim>  quadrature;
    FEValues<dim>      fe_values;
    const unsigned int dofs_per_cell, n_q;

    const MPIVector    &u;
    const Linearization mode;
    const bool          with_matrix;
    const TrialStep    *trial;
    const bool          track_convexity;
    const double        body_force;
    /// Restart the direction iterate at m (a plain Newton tangent).
    bool restart_direction = false;


    DoFHandler<dim>::active_cell_iterator cell;
    FullMatrix<double>                    matrix;
    Vector<double>                        rhs;
    // Shape gradients by component (gx, gy) and their images under the
    // point's 2x2 tangent (tx, ty): plain arrays the compiler vectorizes.
    std::vector<double>                  gx, gy, tx, ty;
    Vector<double>                       u_local, du_local;
    std::vector<types::global_dof_index> dofs;
  };

  // The state at one quadrature point.
  struct FlowSolver::Implementation::PointState
  {
    Tensor<1, dim> grad_u, grad_du;
    /// The accepted state's gradient (that of a trial u0 + lambda du).
    Tensor<1, dim>           grad0;
    double                   gd = 0, p = 0;
    coupling::ViscosityState v;
    Tensor<1, dim>           m; ///< grad u / |grad u|_reg
  };

  // Assembles the residual R(u) (rhs = -R) and, with @p with_matrix, the
  // Picard matrix (eta_eff) or the Newton tangent with the safeguard.
  // Returns ||R|| over the unconstrained DoFs.
  //
  // Newton tangent, with m = grad u / gr (gr = |grad u|_reg) and
  // c = 1 - d ln tau / d ln gr:
  //   plain        eta (I - c m (x) m)
  //   primal-dual  eta (I - c (w (x) m + m (x) w) / 2)
  // (Chan, Golub & Mulet 1999 for total variation; the stress-velocity
  // Newton of viscoplastic and ice-sheet solvers). w is a second unknown
  // at each quadrature point with the constitutive relation written as
  // w gr = grad u; linearizing it about (u0, w0) gives
  //   dw = (m0 - w0) + (grad du - w0 (m0 . grad du)) / gr0,
  // and eliminating dw from the linearized momentum balance gives the
  // tangent above (symmetrized) with the ordinary residual on the right:
  // the same solution, w -> m at convergence. Why: where the stress
  // saturates (mu(I) at I >> I0, the free-surface corners of the channel,
  // c -> 1) the plain tangent's stiffness along m is eta (1 - c) ~ 1e-4
  // eta, and Newton throws |grad u| there to 1e7 1/s (measured on the
  // channel's third Kelly cycle); w is kept in the unit ball (|m| < 1), so
  // the rank-two term cannot cancel the stiffness along a gradient that has
  // jumped away from the direction the stress had.
  AssemblyResult
  FlowSolver::Implementation::assemble_system(const MPIVector       &u,
                                              const AssemblyRequest &request)
  {
    CellAssembly       a(fe, u, request, scene->body_force());
    TimerOutput::Scope t(*timer, "assembly");
    a.restart_direction =
      prepare_direction_field(a.n_q, request.trial != nullptr) ||
      request.restart_direction;
    if (request.with_matrix)
      system.matrix = 0;
    system.rhs = 0;
    counts     = AssemblyCounts();
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          a.cell = cell;
          assemble_cell(a);
        }
    if (request.with_matrix)
      system.matrix.compress(VectorOperation::add);
    system.rhs.compress(VectorOperation::add);
    counts.safeguarded = Utilities::MPI::sum(counts.safeguarded, comm);
    counts.clamped     = Utilities::MPI::sum(counts.clamped, comm);
    counts.nonconvex   = Utilities::MPI::sum(counts.nonconvex, comm);
    return {system.rhs.l2_norm(), counts};
  }

  // One w per quadrature point of the mesh (restarted when the mesh
  // changed), and room for a trial's.
  bool
  FlowSolver::Implementation::prepare_direction_field(const unsigned int n_q,
                                                      const bool is_trial)
  {
    if (!problem.solver.primal_dual_newton)
      return false;
    const std::size_t n_points = triangulation->n_active_cells() * n_q;
    const bool        restart  = dual.accepted.size() != n_points;
    if (restart)
      dual.accepted.assign(n_points, Tensor<1, dim>());
    if (is_trial)
      dual.trial.resize(n_points);
    return restart;
  }

  void
  FlowSolver::Implementation::assemble_cell(CellAssembly &a)
  {
    a.fe_values.reinit(a.cell);
    // The gradients at each point are summed from these (point_state()),
    // with the shape gradients the tangent uses (FEValues::
    // get_function_gradients() allocates a vector per call).
    a.cell->get_dof_values(a.u, a.u_local);
    if (a.trial)
      a.cell->get_dof_values(a.trial->update, a.du_local);
    a.matrix = 0;
    a.rhs    = 0;
    for (unsigned int q = 0; q < a.n_q; ++q)
      {
        const PointState     s = point_state(a, q);
        const Tensor<1, dim> w = direction(a, q, s);
        add_point(a, q, s, w, tangent_coefficient(a.mode, s, w));
      }
    if (a.with_matrix)
      for (unsigned int i = 0; i < a.dofs_per_cell; ++i)
        for (unsigned int j = i + 1; j < a.dofs_per_cell; ++j)
          a.matrix(i, j) = a.matrix(j, i);
    a.cell->get_dof_indices(a.dofs);
    if (a.with_matrix)
      system.constraints.distribute_local_to_global(
        a.matrix, a.rhs, a.dofs, system.matrix, system.rhs);
    else
      system.constraints.distribute_local_to_global(a.rhs, a.dofs, system.rhs);
  }

  // Gradients, pressure and the law at point q (the shape gradients by
  // component into a.gx, a.gy); counts clamped points and trial points
  // whose path leaves the increasing flow curve.
  FlowSolver::Implementation::PointState
  FlowSolver::Implementation::point_state(CellAssembly &a, const unsigned int q)
  {
    PointState s;
    for (unsigned int j = 0; j < a.dofs_per_cell; ++j)
      {
        const Tensor<1, dim> &g = a.fe_values.shape_grad(j, q);
        a.gx[j]                 = g[0];
        a.gy[j]                 = g[1];
        s.grad_u += a.u_local[j] * g;
        if (a.trial)
          s.grad_du += a.du_local[j] * g;
      }
    s.gd = s.grad_u.norm();
    s.p  = pressure(a.fe_values.quadrature_point(q));
    s.v  = law.viscosity(s.gd, s.p, epsilon);
    counts.clamped += s.v.stress.ic_clamped;
    s.grad0 = a.trial ? s.grad_u - a.trial->lambda * s.grad_du : s.grad_u;
    // |grad u| along the segment from the accepted state is convex in
    // lambda: its largest value is at an end.
    if (a.trial && a.track_convexity &&
        (s.v.dstress_drate < 0 ||
         std::max(s.gd, s.grad0.norm()) >= decreasing_rates.at(s.p)))
      ++counts.nonconvex;
    s.m = s.grad_u / s.v.regularized_rate;
    return s;
  }

  // The direction w of the tangent's rank-two term: m for plain Newton,
  // the primal-dual iterate otherwise (stored, or advanced to a trial).
  Tensor<1, dim>
  FlowSolver::Implementation::direction(const CellAssembly &a,
                                        const unsigned int  q,
                                        const PointState   &s)
  {
    if (!problem.solver.primal_dual_newton)
      return s.m;
    const std::size_t index = a.cell->active_cell_index() * a.n_q + q;
    if (!a.trial)
      {
        if (a.restart_direction)
          dual.accepted[index] = s.m;
        return dual.accepted[index];
      }
    // Linearized w gr = grad u about the accepted state u0 = u - lambda du,
    // w0, projected into the unit ball.
    const double lambda = a.trial->lambda;
    const double gr0    = std::sqrt(s.grad0.norm_square() + epsilon * epsilon);
    const Tensor<1, dim> m0 = s.grad0 / gr0;
    const Tensor<1, dim> w0 = dual.accepted[index];
    const Tensor<1, dim> dw =
      (m0 - w0) + (s.grad_du - w0 * (m0 * s.grad_du)) / gr0;
    // (u, w) move together along their joint Newton direction, with the
    // step length of the line search, unless the step was cut below 0.1
    // (four halvings or more): then the linearization about (u0, w0) failed
    // and its prediction of w is dropped too; w restarts at m (a plain
    // tangent next). Measured (Newton steps on the final mesh, bench
    // channel r3-r6 / channel scene per mesh / default scene): 10 9 10 9 /
    // 11 8 13 9 10 10 / 24, 11 like this; without the restart 10 9 10 9 /
    // 30 8 13 9 10 10 / 36, 12; restarting after any damped step 10 11 10
    // 18 / 11 7 10 10 9 9 / 24, 12; with the full dw whatever the step 10 9
    // 9 9 / 27 6 10 9 9 8 (40-54 steps in all); plain Newton 11 12 11 11
    // (r6 only through the epsilon ladder) / 7 8 10 10 10 36 / 26, 11.
    Tensor<1, dim> w    = lambda < 0.1 ? s.m : w0 + lambda * dw;
    const double   norm = w.norm();
    if (norm > 1)
      w /= norm;
    dual.trial[index] = w;
    return w;
  }

  // c = 1 - d ln tau / d ln gr (plain tangent eta (I - c m (x) m),
  // deta/dgd = -c eta gd / gr^2), 0 for Picard. The rank-two term's extreme
  // eigenvalues are (w.m -+ |w||m|)/2: the smallest eigenvalue of the
  // tangent is kept >= safety eta.
  double
  FlowSolver::Implementation::tangent_coefficient(const Linearization   mode,
                                                  const PointState     &s,
                                                  const Tensor<1, dim> &w)
  {
    const auto  &v  = s.v;
    const double gr = v.regularized_rate;
    double       c =
      s.gd > 0 ? -v.dviscosity_drate * gr * gr / (s.gd * v.viscosity) : 0;
    if (mode == Linearization::picard)
      return 0;
    if (c > 0)
      {
        const double safety = problem.solver.tangent_safety;
        const double top    = 0.5 * (w * s.m + w.norm() * s.m.norm());
        if (1 - c * top < safety)
          {
            c = (1 - safety) / top;
            ++counts.safeguarded;
          }
      }
    return c;
  }

  // The point's contribution is grad phi_i . A grad phi_j with the
  // symmetric A = JxW (eta I - ce (w (x) m + m (x) w)): A is applied to
  // each shape gradient once (tx, ty), so each entry of the lower triangle
  // costs two multiply-adds per point.
  void
  FlowSolver::Implementation::add_point(CellAssembly         &a,
                                        const unsigned int    q,
                                        const PointState     &s,
                                        const Tensor<1, dim> &w,
                                        const double          c) const
  {
    static_assert(dim == 2, "the 2x2 point tangent below");
    const double eta  = s.v.viscosity;
    const auto  &m    = s.m;
    const double JxW  = a.fe_values.JxW(q);
    const double ce   = 0.5 * c * eta;
    const double a_xx = JxW * (eta - 2 * ce * w[0] * m[0]);
    const double a_xy = -JxW * ce * (w[0] * m[1] + w[1] * m[0]);
    const double a_yy = JxW * (eta - 2 * ce * w[1] * m[1]);
    const double sx   = JxW * eta * s.grad_u[0];
    const double sy   = JxW * eta * s.grad_u[1];
    const double fJxW = a.body_force * JxW;
    for (unsigned int i = 0; i < a.dofs_per_cell; ++i)
      a.rhs(i) +=
        fJxW * a.fe_values.shape_value(i, q) - (sx * a.gx[i] + sy * a.gy[i]);
    if (!a.with_matrix)
      return;
    for (unsigned int j = 0; j < a.dofs_per_cell; ++j)
      {
        a.tx[j] = a_xx * a.gx[j] + a_xy * a.gy[j];
        a.ty[j] = a_xy * a.gx[j] + a_yy * a.gy[j];
      }
    for (unsigned int i = 0; i < a.dofs_per_cell; ++i)
      {
        double *row = &a.matrix(i, 0);
        for (unsigned int j = 0; j <= i; ++j)
          row[j] += a.gx[i] * a.tx[j] + a.gy[i] * a.ty[j];
      }
  }

  void
  FlowSolver::Implementation::set_regularization(const double eps)
  {
    epsilon = eps;
    decreasing_rates.tabulate(law, epsilon, p_min, p_max);
  }

  void
  FlowSolver::Implementation::accept_trial()
  {
    if (problem.solver.primal_dual_newton)
      dual.accepted.swap(dual.trial);
  }

  void
  FlowSolver::Implementation::refine_mesh(const bool everywhere)
  {
    if (everywhere && domain.refine_rows_only)
      return double_strip_rows();
    if (everywhere)
      for (const auto &cell : triangulation->active_cell_iterators())
        if (cell->is_locally_owned())
          cell->set_refine_flag();
    if (!everywhere)
      {
        Vector<float> indicators(triangulation->n_active_cells());
        KellyErrorEstimator<dim>::estimate(dof_handler,
                                           QGauss<dim - 1>(fe.degree + 1),
                                           {},
                                           solution,
                                           indicators);
        parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(
          *triangulation,
          indicators,
          problem.discretization.refine_fraction,
          problem.discretization.coarsen_fraction);
      }
    parallel::distributed::SolutionTransfer<dim, MPIVector> transfer(
      dof_handler);
    triangulation->prepare_coarsening_and_refinement();
    transfer.prepare_for_coarsening_and_refinement(solution);
    triangulation->execute_coarsening_and_refinement();
    setup_system();
    MPIVector transferred(locally_owned, comm);
    transfer.interpolate(transferred);
    system.constraints.distribute(transferred);
    solution = transferred;
  }

  // Samples the solution along the line x = 0 (the strip's edge, the
  // channel's centre line) at Gauss-Lobatto points of each cell face there.
  void
  FlowSolver::Implementation::sample_profile()
  {
    const QGaussLobatto<1>  line(fe.degree + 3);
    std::vector<Point<dim>> points;
    for (const auto &x : line.get_points())
      points.emplace_back(0, x[0]);
    const Quadrature<dim> on_face(points,
                                  std::vector<double>(points.size(), 1.0));
    FEValues<dim>         fe_values(
      fe, on_face, update_values | update_gradients | update_quadrature_points);
    std::vector<double>         u(points.size());
    std::vector<Tensor<1, dim>> grad_u(points.size());
    const double                L = domain.s_max - domain.s_min;
    std::vector<ProfilePoint>   local;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() &&
          std::abs(cell->face(0)->center()[0]) < 1e-10 * L)
        {
          fe_values.reinit(cell);
          fe_values.get_function_values(solution, u);
          fe_values.get_function_gradients(solution, grad_u);
          for (unsigned int q = 0; q < points.size(); ++q)
            {
              ProfilePoint pt;
              const auto  &x = fe_values.quadrature_point(q);
              pt.s           = x[1];
              pt.u           = u[q];
              pt.pressure    = pressure(x);
              pt.shear_rate  = grad_u[q].norm();
              pt.I           = law.inertial_number(pt.shear_rate, pt.pressure);
              pt.viscosity =
                law.viscosity(pt.shear_rate, pt.pressure, epsilon).viscosity;
              pt.stress       = pt.viscosity * pt.shear_rate;
              pt.yield_stress = law.yield_stress(pt.pressure);
              pt.u_reference =
                reference.velocity ? reference.velocity(pt.s) : 0;
              local.push_back(pt);
            }
        }
    // Gathered as plain doubles (ProfilePoint has no serialize()).
    constexpr unsigned int n_fields = sizeof(ProfilePoint) / sizeof(double);
    static_assert(n_fields * sizeof(double) == sizeof(ProfilePoint));
    std::vector<double> flat(local.size() * n_fields);
    std::memcpy(flat.data(), local.data(), flat.size() * sizeof(double));
    std::vector<ProfilePoint> all;
    for (const auto &part : Utilities::MPI::all_gather(comm, flat))
      {
        const std::size_t n = part.size() / n_fields;
        all.resize(all.size() + n);
        std::memcpy(&all[all.size() - n],
                    part.data(),
                    n * sizeof(ProfilePoint));
      }
    std::sort(all.begin(), all.end(), [](const auto &a, const auto &b) {
      return a.s < b.s;
    });
    summary.profile.clear();
    for (const auto &pt : all)
      if (summary.profile.empty() ||
          pt.s - summary.profile.back().s > 1e-12 * L)
        summary.profile.push_back(pt);
  }

  // The integral of u over the domain, per unit width on a strip.
  double
  FlowSolver::Implementation::flux() const
  {
    const QGauss<dim> quadrature(fe.degree + 2);
    FEValues<dim> fe_values(fe, quadrature, update_values | update_JxW_values);
    std::vector<double> u(quadrature.size());
    double              integral = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values.get_function_values(solution, u);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            integral += u[q] * fe_values.JxW(q);
        }
    integral = Utilities::MPI::sum(integral, comm);
    if (domain.flux_per_unit_width)
      integral /= domain.x_max - domain.x_min;
    return integral;
  }

  // ||u - u_ref|| / ||u_ref|| in L2 over the domain.
  void
  FlowSolver::Implementation::compare_with_reference()
  {
    const ReferenceVelocity velocity(reference.velocity);
    Vector<float>           cellwise(triangulation->n_active_cells());
    const QGauss<dim>       error_quadrature(fe.degree + 3);
    VectorTools::integrate_difference(dof_handler,
                                      solution,
                                      velocity,
                                      cellwise,
                                      error_quadrature,
                                      VectorTools::L2_norm);
    const double error =
      VectorTools::compute_global_error(*triangulation,
                                        cellwise,
                                        VectorTools::L2_norm);
    MPIVector zero(locally_owned, locally_relevant, comm);
    VectorTools::integrate_difference(dof_handler,
                                      zero,
                                      velocity,
                                      cellwise,
                                      error_quadrature,
                                      VectorTools::L2_norm);
    const double norm = VectorTools::compute_global_error(*triangulation,
                                                          cellwise,
                                                          VectorTools::L2_norm);
    summary.reference = reference.name;
    // A reference that does not flow (u_ref = 0) has no relative error, and
    // one without a steady state is no solution to compare with.
    summary.reference_l2_error.reset();
    if (norm > 0 && !reference.profile.no_steady_flow)
      summary.reference_l2_error = error / norm;
  }

  // The step-57 process_solution: the profile, flux, surface velocity, the
  // error against the reference, and the scene's own quantities (plug,
  // reference values).
  void
  FlowSolver::Implementation::process_solution()
  {
    TimerOutput::Scope t(*timer, "process solution");
    sample_profile();
    double surface = 0;
    for (const auto &pt : summary.profile)
      surface = std::max(surface, pt.u);
    summary.surface_velocity = surface;
    summary.flux             = flux();
    summary.n_cells          = triangulation->n_global_active_cells();
    summary.n_dofs           = dof_handler.n_dofs();
    if (reference.velocity)
      compare_with_reference();
    scene->summarize(reference, summary);
    estimate_regularization_error();
  }

  // Once per run where the flow is 1D (it depends on the law, the
  // equilibrium and epsilon only); after each solve in the channel, from its
  // plug estimate.
  void
  FlowSolver::Implementation::estimate_regularization_error()
  {
    summary.regularization_error.reset();
    if (!summary.flowing || reference.profile.no_steady_flow)
      return;
    if (!reference.profile.points.empty())
      {
        if (!regularization)
          regularization = regularization_error(law,
                                                reference.profile,
                                                problem.solver.regularization);
        summary.regularization_error = regularization->l2;
        summary.regularization_error_method =
          "the regularized law's exact 1D profile against the "
          "unregularized one, relative L2";
      }
    else if (summary.surface_velocity > 0)
      {
        summary.regularization_error = problem.solver.regularization *
                                       summary.plug_thickness /
                                       summary.surface_velocity;
        summary.regularization_error_method =
          "plug creep, at most epsilon x plug thickness, over the surface "
          "velocity";
      }
  }

  void
  FlowSolver::Implementation::output_results(unsigned int cycle)
  {
    TimerOutput::Scope      t(*timer, "output");
    const FlowPostprocessor postprocessor(
      law, [this](const Point<dim> &x) { return pressure(x); }, epsilon, p_min);
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(solution, "u");
    data_out.add_data_vector(solution, postprocessor);
    Vector<float> subdomain(triangulation->n_active_cells());
    subdomain = static_cast<float>(triangulation->locally_owned_subdomain());
    data_out.add_data_vector(subdomain, "subdomain");
    data_out.build_patches(fe.degree);

    const unsigned int rank    = Utilities::MPI::this_mpi_process(comm);
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
    auto               piece   = [&](unsigned int r) {
      return "solution_" + Utilities::int_to_string(cycle, 2) + "." +
             Utilities::int_to_string(r, 4) + ".vtu";
    };
    // Every rank writes its piece and rank 0 the records: a failed write
    // on one rank must stop all, not leave the others in the next solve's
    // collectives.
    all_ranks_or_none(
      [&] {
        write_checked(output.directory / piece(rank),
                      [&](std::ostream &out) { data_out.write_vtu(out); });
        if (rank != 0)
          return;
        std::vector<std::string> pieces;
        for (unsigned int r = 0; r < n_ranks; ++r)
          pieces.push_back(piece(r));
        const std::string pvtu =
          "solution_" + Utilities::int_to_string(cycle, 2) + ".pvtu";
        write_checked(output.directory / pvtu, [&](std::ostream &out) {
          data_out.write_pvtu_record(out, pieces);
        });
        pvd_records.emplace_back(cycle, pvtu);
        write_checked(output.directory / "solution.pvd",
                      [&](std::ostream &out) {
                        DataOutBase::write_pvd_record(out, pvd_records);
                      });
      },
      comm);
  }

  void
  FlowSolver::Implementation::start_run(const OutputSettings &out)
  {
    output          = out;
    const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
    pcout.set_condition(root && !output.quiet);
    timer             = std::make_unique<TimerOutput>(comm,
                                          pcout,
                                          TimerOutput::summary,
                                          TimerOutput::wall_times);
    summary           = FlowSummary();
    summary.scene     = scene->name();
    summary.rheology  = law.name();
    summary.material  = inherited_material(law);
    summary.names     = scene->summary_names();
    summary.n_ranks   = Utilities::MPI::n_mpi_processes(comm);
    summary.diagnosis = diagnose_before_solving(law, reference.profile);
    choose_regularization();
    summary.epsilon            = problem.solver.regularization;
    NonlinearProblem &discrete = *this;
    nonlinear =
      std::make_unique<NonlinearSolver>(problem.solver,
                                        discrete,
                                        IterationLog{summary, pcout, *timer});
  }

  // Grid sequencing: Newton from a cold start needs many damped steps
  // where a plug stiffens (~log(1/epsilon) of them); on a mesh 4^k times
  // smaller they are cheap, and the interpolated solution is a start from
  // which the fine mesh needs a few full steps.
  void
  FlowSolver::Implementation::solve_with_grid_sequencing()
  {
    const auto  &s                = problem.solver;
    const auto   solve0           = std::chrono::steady_clock::now();
    const double cpu0             = cpu_seconds();
    const double coarse_tolerance = std::max(s.tolerance, 1e-3);
    // Picard steps make a start from u = 0; from an initial profile Newton
    // starts at once (one Picard step still follows a start worse than 0).
    const unsigned int picard =
      s.initial_profile.empty() ? s.picard_iterations : 0;
    summary.converged = nonlinear->solve_with_continuation(
      picard, n_coarse_levels() > 0 ? coarse_tolerance : s.tolerance);
    for (unsigned int level = 1; level <= n_coarse_levels(); ++level)
      {
        refine_mesh(true);
        pcout << "  finer mesh: " << dof_handler.n_dofs() << " DoFs"
              << std::endl;
        summary.converged = nonlinear->solve_with_continuation(
          0, level == n_coarse_levels() ? s.tolerance : coarse_tolerance);
      }
    summary.final_nonlinear_solve_time     = seconds_since(solve0);
    summary.final_nonlinear_solve_cpu_time = cpu_seconds() - cpu0;
    summary.nonlinear_solve_time           = summary.final_nonlinear_solve_time;
    process_solution();
    if (output.write_files)
      output_results(0);
    summary.cycles.emplace_back(summary.n_dofs, summary.reference_l2_error);
  }

  void
  FlowSolver::Implementation::solve_adaptive_cycle(const unsigned int cycle)
  {
    // A graded mesh is graded by its global refinements; a locally refined
    // cell's new vertices go to the midpoints again, where the hanging
    // nodes' constraints (and MappingQ1 on the coarser neighbour) put
    // them: a face vertex placed by the chart would not lie there and
    // leave the mesh nonconforming.
    triangulation->set_all_manifold_ids(numbers::flat_manifold_id);
    refine_mesh();
    pcout << "  cycle " << cycle << ": " << dof_handler.n_dofs() << " DoFs"
          << std::endl;
    const auto   cycle0 = std::chrono::steady_clock::now();
    const double cpu0   = cpu_seconds();
    summary.converged =
      nonlinear->solve_with_continuation(0, problem.solver.tolerance);
    summary.final_nonlinear_solve_time     = seconds_since(cycle0);
    summary.final_nonlinear_solve_cpu_time = cpu_seconds() - cpu0;
    summary.nonlinear_solve_time += summary.final_nonlinear_solve_time;
    process_solution();
    if (output.write_files)
      output_results(cycle);
    summary.cycles.emplace_back(summary.n_dofs, summary.reference_l2_error);
  }

  // Sentences about the result: convergence, flow, clamped points.
  void
  FlowSolver::Implementation::diagnose_result()
  {
    const double      tolerance = problem.solver.tolerance;
    const std::string r         = format_number(summary.final_residual);
    const std::string floor     = format_number(summary.roundoff_floor);
    if (!summary.converged)
      {
        summary.diagnosis +=
          "Newton did not reach |R|/|F| <= " + format_number(tolerance) +
          " (reached " + r;
        if (summary.roundoff_floor > 0)
          summary.diagnosis +=
            ", " +
            format_number(summary.final_residual / summary.roundoff_floor) +
            " times its round-off floor " + floor +
            (summary.final_residual > summary.roundoff_bound ?
               " and above the floor's worst case " +
                 format_number(summary.roundoff_bound) +
                 ": not a round-off limit" :
               ", within its worst case " +
                 format_number(summary.roundoff_bound) +
                 " but still falling when the steps ran out");
        summary.diagnosis += "). ";
      }
    else if (summary.convergence_test == "round-off floor")
      summary.diagnosis +=
        "converged to the round-off floor (" + floor + "): |R|/|F| = " + r +
        " is above the tolerance " + format_number(tolerance) +
        " but within a factor 2 of the residual that the exact discrete "
        "solution has once rounded to doubles, which no iteration can "
        "reduce. ";
    else if (summary.converged_at_roundoff_floor)
      summary.diagnosis +=
        "converged to the round-off floor (" + floor + ", worst case " +
        format_number(summary.roundoff_bound) + "): |R|/|F| = " + r +
        " is above the tolerance " + format_number(tolerance) +
        " and stopped decreasing (" +
        summary.convergence_test.substr(summary.convergence_test.find(": ") +
                                        2) +
        ") below the worst-case rounding of the residual's own evaluation, "
        "where no iteration can reduce it. ";
    diagnose_regularization();
    if (!summary.flowing)
      summary.diagnosis += "no flow: the stress is below the yield stress "
                           "through the whole layer (plug thicker than the "
                           "layer; below the cohesive h_stop). ";
    if (counts.clamped > 0)
      summary.diagnosis += "Ic was clamped below 1 at " +
                           std::to_string(counts.clamped) +
                           " quadrature points. ";
  }

  // The Accuracy target where the flow is 1D: the largest epsilon, from
  // the given one down by factors of 10, whose own error (the regularized
  // law's exact profile against the unregularized one) is at most half the
  // target. Cheap (1D quadratures of the reference profile), before any
  // solve; the Newton continuation then starts from the given epsilon.
  void
  FlowSolver::Implementation::choose_regularization()
  {
    auto        &s      = problem.solver;
    const double target = s.accuracy;
    if (!(target > 0) || reference.profile.points.empty() ||
        reference.profile.no_steady_flow)
      return; // the channel: checked after the solve
    summary.accuracy      = target;
    constexpr int decades = 6;
    const double  given   = s.regularization;
    double        e       = 0;
    for (int k = 0; k <= decades; ++k)
      {
        const double eps = given / std::pow(10.0, k);
        e                = regularization_error(law, reference.profile, eps).l2;
        s.regularization = eps;
        if (e <= 0.5 * target)
          break;
      }
    epsilon = s.regularization;
    regularization.reset();
    s.continuation_steps = std::max<unsigned int>(
      s.continuation_steps,
      unsigned(std::lround(std::log10(given / s.regularization))));
    if (e > 0.5 * target)
      summary.diagnosis +=
        "warning: the accuracy target " + format_number(target) +
        " is out of reach of the regularization: at epsilon = " +
        format_number(s.regularization) + " (" + std::to_string(decades) +
        " decades below Regularization) its own error is still " +
        format_number(e) + ". ";
  }

  // Where the regularization, not the mesh or the iteration, sets the
  // accuracy: above a stated accuracy of 1e-3 (a tenth of a percent of the
  // profile: what a user reading u_s to three digits trusts), or most of
  // the measured error against the reference. The error falls linearly
  // with epsilon (docs/flow.md, "epsilon -> 0").
  void
  FlowSolver::Implementation::diagnose_regularization()
  {
    const double accuracy =
      problem.solver.accuracy > 0 ? 0.5 * problem.solver.accuracy : 1e-3;
    if (!summary.regularization_error)
      return;
    const double      e    = *summary.regularization_error;
    const std::string what = "the regularization (epsilon = " +
                             format_number(problem.solver.regularization) +
                             ") alone changes the profile by " +
                             format_number(e) + " (" +
                             summary.regularization_error_method + ")";
    if (e > accuracy)
      summary.diagnosis += "warning: " + what + ", above the accuracy " +
                           format_number(accuracy) +
                           " no mesh can improve on: lower Nonlinear "
                           "solver/Regularization (the error falls linearly "
                           "with it). ";
    else if (summary.reference_l2_error &&
             e >= 0.5 * *summary.reference_l2_error)
      summary.diagnosis += what +
                           ", most of the error against the reference (" +
                           format_number(*summary.reference_l2_error) +
                           "): a finer mesh will not reduce it, a lower "
                           "Regularization will. ";
  }

  // The coverage of the law's queries (all ranks), the files, the summary
  // on the screen.
  FlowSummary
  FlowSolver::Implementation::finish_run(
    const std::chrono::steady_clock::time_point start)
  {
    while (!summary.diagnosis.empty() && summary.diagnosis.back() == ' ')
      summary.diagnosis.pop_back();
    summary.coverage  = over_all_ranks(law.coverage(), comm);
    summary.wall_time = seconds_since(start);
    if (output.write_files)
      all_ranks_or_none(
        [&] {
          if (Utilities::MPI::this_mpi_process(comm) == 0)
            write_profile_files(output.directory,
                                summary,
                                scene->profile_axis());
        },
        comm);
    pcout << summary.to_text();
    return summary;
  }

  FlowSummary
  FlowSolver::Implementation::run(const OutputSettings &out)
  {
    const auto start = std::chrono::steady_clock::now();
    start_run(out);
    // Grid sequencing: the first solve is on a coarser mesh.
    mesh_level = problem.discretization.global_refinements - n_coarse_levels();
    make_grid();
    setup_system();
    start_from_initial_profile();
    pcout << summary.scene << " (" << law.name()
          << "): " << dof_handler.n_dofs() << " DoFs on " << summary.n_ranks
          << " rank(s)" << std::endl;
    if (reference.profile.no_steady_flow)
      {
        summary.converged = false;
        process_solution();
        return finish_run(start);
      }
    try
      {
        solve_with_grid_sequencing();
        for (unsigned int cycle = 1;
             cycle <= problem.discretization.adaptive_cycles;
             ++cycle)
          solve_adaptive_cycle(cycle);
      }
    catch (const NonFiniteResidual &e)
      {
        // No further mesh or cycle: the run reports where the NaN appeared
        // and the last finite state, not a diagnosis of that state's flow.
        summary.converged = false;
        summary.diagnosis += e.what();
        summary.ic_clamped_points = counts.clamped;
        process_solution();
        return finish_run(start);
      }
    summary.ic_clamped_points = counts.clamped;
    nonlinear->measure_one_linear_solve();
    diagnose_result();
    return finish_run(start);
  }

  FlowSolver::FlowSolver(const FlowProblem        &problem,
                         const coupling::Rheology &law,
                         MPI_Comm                  communicator)
    : impl(std::make_unique<Implementation>(problem, law, communicator))
  {}

  FlowSolver::~FlowSolver() = default;

  FlowSummary
  FlowSolver::run(const OutputSettings &output)
  {
    return impl->run(output);
  }

  std::size_t
  FlowSolver::assemble_tangent_at_solution()
  {
    return impl->assemble_tangent_at_solution();
  }
} // namespace cohflow::continuum
