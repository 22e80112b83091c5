// The deal.II solver behind continuum/shear_flow.h (the only heavy
// translation unit of the library). Tutorial shape (step-15/step-57):
// run() -> make_grid, setup_system, nonlinear_solve {assemble_system,
// solve}, process_solution, output_results, refine_mesh.
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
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
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_index_access.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

#include <continuum/shear_flow.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_analytic.h>

#include <Epetra_MultiVector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace cohflow::continuum
{
  using namespace dealii;
  constexpr int dim = 2;
  using MPIVector   = TrilinosWrappers::MPI::Vector;

  namespace
  {
    constexpr double pi = 3.14159265358979323846;

    // What distinguishes the scenes: domain, walls, pressure, body force.
    // The profile coordinate s is always component 1 of a point.
    struct ScenePhysics
    {
      ScenePhysics(const FlowGeometry &g, double rho_s, double floor_fraction)
        : geometry(g)
        , rho_b(g.packing_fraction * rho_s)
      {
        const double theta = g.angle * pi / 180;
        const bool   chute = g.scene == Scene::vertical_chute;
        body_force =
          chute ? rho_b * g.gravity : rho_b * g.gravity * std::sin(theta);
        lithostatic = chute ? 0 : rho_b * g.gravity * std::cos(theta);
        p_max       = chute ? g.confining_pressure : lithostatic * g.depth;
        p_min       = floor_fraction * p_max;
      }

      double
      pressure(const Point<dim> &x) const
      {
        const double p = geometry.scene == Scene::vertical_chute ?
                           geometry.confining_pressure :
                           lithostatic * (geometry.depth - x[1]);
        return std::max(p, p_min);
      }

      // Profile range in s and the lateral extent of the mesh.
      double
      s_min() const
      {
        return geometry.scene == Scene::vertical_chute ? -geometry.half_width :
                                                         0;
      }
      double
      s_max() const
      {
        return geometry.scene == Scene::vertical_chute ? geometry.half_width :
                                                         geometry.depth;
      }
      bool
      is_strip() const
      {
        return geometry.scene != Scene::inclined_channel;
      }

      // Boundary ids of GridGenerator's colorized rectangle: 0 x_min,
      // 1 x_max, 2 y_min, 3 y_max.
      std::vector<types::boundary_id>
      walls() const
      {
        switch (geometry.scene)
          {
            case Scene::inclined_plane:
              return {2};
            case Scene::vertical_chute:
              return {2, 3};
            case Scene::inclined_channel:
              return {0, 1, 2};
          }
        return {};
      }

      const FlowGeometry geometry;
      const double       rho_b;
      double             body_force = 0, lithostatic = 0;
      double             p_max = 0, p_min = 0;
    };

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
    class FlowPostprocessor : public DataPostprocessor<dim>
    {
    public:
      FlowPostprocessor(const coupling::Rheology &law,
                        const ScenePhysics       &scene,
                        double                    epsilon)
        : law(law)
        , scene(scene)
        , epsilon(epsilon)
      {}

      void
      evaluate_scalar_field(const DataPostprocessorInputs::Scalar<dim> &in,
                            std::vector<Vector<double>> &out) const override
      {
        for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
          {
            const double gd = in.solution_gradients[q].norm();
            const double p  = scene.pressure(in.evaluation_points[q]);
            const auto   v  = law.viscosity(gd, p, epsilon);
            out[q](0)       = gd;
            out[q](1)       = p;
            out[q](2)       = law.inertial_number(gd, p);
            out[q](3)       = v.viscosity;
            out[q](4)       = v.viscosity * gd;
          }
      }

      std::vector<std::string>
      get_names() const override
      {
        return {"shear_rate",
                "pressure",
                "inertial_number",
                "viscosity",
                "shear_stress"};
      }

      UpdateFlags
      get_needed_update_flags() const override
      {
        return update_gradients | update_quadrature_points;
      }

    private:
      const coupling::Rheology &law;
      const ScenePhysics       &scene;
      const double              epsilon;
    };

    // A residual or tolerance for a diagnosis (std::to_string prints 1e-7
    // as 0.000000).
    std::string
    format_number(const double x)
    {
      std::ostringstream o;
      o << std::setprecision(3) << x;
      return o.str();
    }

    // Process CPU time [s]: on a shared machine the honest cost.
    double
    cpu_seconds()
    {
      return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
    }

    double
    seconds_since(std::chrono::steady_clock::time_point start)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                           start)
        .count();
    }
  } // namespace

  class ShearFlow::Implementation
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
      reference_name     = name;
      reference_velocity = std::move(f);
    }

  private:
    enum class Linearization
    {
      picard,
      newton
    };

    void
    make_grid();
    unsigned int
    strip_columns() const
    {
      return problem.discretization.periodic_strip ? 2 : 1;
    }
    void
    setup_system();
    /// With @p update (ghosted): u is the trial u0 + lambda update, and the
    /// primal-dual direction iterate is advanced to it (into dual_trial).
    double
    assemble_system(const MPIVector &u,
                    Linearization    mode,
                    bool             with_matrix,
                    const MPIVector *update = nullptr,
                    double           lambda = 0);
    double
    residual(const MPIVector &u);
    double
    roundoff_floor() const;
    TrilinosWrappers::PreconditionAMG::AdditionalData
    amg_data() const;
    void
    initialize_amg(TrilinosWrappers::PreconditionAMG &preconditioner) const;
    unsigned int
    solve(double relative_tolerance);
    bool
    line_search(double        r,
                Linearization next_mode,
                double       &lambda,
                double       &r_trial);
    bool
    nonlinear_solve(unsigned int picard_steps,
                    double       tolerance,
                    unsigned int max_newton_steps);
    bool
    solve_with_continuation(unsigned int picard_steps, double tolerance);
    void
    measure_one_linear_solve();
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
    void
    output_results(unsigned int cycle);
    void
    write_profile_files() const;
    void
    default_reference();
    std::string
    pre_check();
    void
    first_decreasing_rates();
    double
    first_decreasing_rate(double p) const;

    MPI_Comm                     comm;
    const FlowProblem            problem;
    const coupling::Rheology    &law;
    const ScenePhysics           scene;
    ConditionalOStream           pcout;
    std::unique_ptr<TimerOutput> timer;
    OutputSettings               output;

    parallel::distributed::Triangulation<dim> triangulation;
    FE_Q<dim>                                 fe;
    DoFHandler<dim>                           dof_handler;
    IndexSet                                  locally_owned, locally_relevant;
    AffineConstraints<double>                 constraints;
    TrilinosWrappers::SparseMatrix            system_matrix;
    MPIVector                                 solution; ///< ghosted
    MPIVector current, newton_update, system_rhs, evaluation_point;
    MPIVector ghosted_update; ///< newton_update with ghosts (line search)
    /// Primal-dual Newton: the direction iterate w at each quadrature point
    /// of the accepted state (index active_cell_index * n_q + q), and the
    /// one of the last line-search trial. dual_reset: the next assembly
    /// sets w = grad u / |grad u|_reg (a plain Newton step).
    std::vector<Tensor<1, dim>> dual, dual_trial;
    bool                        dual_reset = true;
    /// AMG kept across Newton steps (reuse_preconditioner); reset with the
    /// mesh. amg_rate: CG iterations per decade on a fresh hierarchy.
    std::unique_ptr<TrilinosWrappers::PreconditionAMG> amg;
    double                                             amg_rate  = 0;
    bool                                               amg_stale = false;
    /// The linearization of the assembled matrix and the one the AMG
    /// hierarchy was built for.
    Linearization matrix_mode = Linearization::picard,
                  amg_mode    = Linearization::picard;
    double amg_setup_time = 0, cg_step_time = 0; ///< last measured [s]
    /// system_matrix/system_rhs hold the linearization `matrix_mode` at
    /// `solution` (assembled in the same pass as the accepted residual).
    bool         system_ready       = false;
    unsigned int system_safeguarded = 0;
    double       load_norm          = 1;
    /// The last nonlinear_solve stopped because neither a Newton nor a
    /// Picard direction reduced ||R|| (rather than at its step budget).
    bool stagnated = false;
    /// ... or because |R|/|F| fell below roundoff_floor().
    bool at_roundoff_floor = false;
    /// Where the regularized flow curve starts to decrease, on a log grid
    /// of the scene's pressures (first_decreasing_rates(); infinity where it
    /// increases at every rate), and the points of the last trial assembly
    /// whose path from the accepted state reached such a rate (there the
    /// potential may not be convex along the line).
    std::vector<double> decreasing_rate;
    double              decreasing_rate_p0 = 0, decreasing_rate_epsilon = 0;
    unsigned int        nonconvex_points   = 0;
    bool                track_convexity    = false; ///< count them at all
    double              epsilon            = 0;
    unsigned int        safeguarded_points = 0, clamped_points = 0;

    std::string                                 reference_name;
    std::function<double(double)>               reference_velocity;
    coupling::ReferenceProfile                  reference_profile;
    FlowSummary                                 summary;
    std::vector<std::pair<double, std::string>> pvd_records;
  };

  ShearFlow::Implementation::Implementation(const FlowProblem        &problem,
                                            const coupling::Rheology &law,
                                            MPI_Comm communicator)
    : comm(communicator)
    , problem(problem)
    , law(law)
    , scene(problem.geometry,
            law.grains().density,
            problem.solver.pressure_floor)
    , pcout(std::cout, false)
    , triangulation(communicator)
    , fe(problem.discretization.degree)
    , dof_handler(triangulation)
    , epsilon(problem.solver.regularization)
  {
    default_reference();
  }

  // Closed forms where they exist (no cohesion), otherwise the
  // semi-analytic profile; the channel cross-section has none.
  void
  ShearFlow::Implementation::default_reference()
  {
    const FlowGeometry &g = problem.geometry;
    if (g.scene == Scene::inclined_channel)
      return;
    const bool chute  = g.scene == Scene::vertical_chute;
    const auto layer  = chute ?
                          coupling::vertical_chute_layer(g.half_width,
                                                        g.confining_pressure,
                                                        scene.rho_b,
                                                        g.gravity) :
                          coupling::inclined_plane_layer(g.depth,
                                                        g.angle * pi / 180,
                                                        scene.rho_b,
                                                        g.gravity);
    reference_profile = coupling::semi_analytic_profile(
      law, layer, 8000, problem.solver.pressure_floor);
    const auto &c = law.coefficients();
    const auto &d = law.grains();
    if (!law.cohesive() && !chute)
      set_reference("Bagnold closed form", [=](double z) {
        return coupling::bagnold_velocity(
          c, d, g.depth, g.angle * pi / 180, g.packing_fraction, g.gravity, z);
      });
    else if (!law.cohesive() && chute)
      set_reference("vertical chute closed form", [=](double x) {
        return coupling::vertical_chute_velocity(
          c, d, g.half_width, g.confining_pressure, scene.rho_b, g.gravity, x);
      });
    else
      {
        const auto   profile = reference_profile;
        const double W       = g.half_width;
        set_reference("semi-analytic (root bracketing + quadrature)",
                      [profile, chute, W](double s) {
                        return profile.velocity(chute ? W - std::abs(s) : s);
                      });
      }
  }

  void
  ShearFlow::Implementation::make_grid()
  {
    const FlowGeometry &g = problem.geometry;
    const unsigned int  n = problem.discretization.coarse_cells;
    const double        L = scene.s_max() - scene.s_min();
    if (scene.is_strip())
      {
        // One column of square cells (two if periodic: p4est does not
        // connect a tree to itself). With zero flux through the sides, or
        // periodic sides, the solution is exactly the 1D depth (or
        // cross-channel) profile.
        const unsigned int columns = strip_columns();
        GridGenerator::subdivided_hyper_rectangle(triangulation,
                                                  {columns, n},
                                                  Point<dim>(0, scene.s_min()),
                                                  Point<dim>(columns * L / n,
                                                             scene.s_max()),
                                                  true);
        if (problem.discretization.periodic_strip)
          {
            std::vector<GridTools::PeriodicFacePair<
              parallel::distributed::Triangulation<dim>::cell_iterator>>
              pairs;
            GridTools::collect_periodic_faces(triangulation, 0, 1, 0, pairs);
            triangulation.add_periodicity(pairs);
          }
      }
    else
      {
        // Even number of columns so that y = 0 is a mesh line.
        const unsigned int half = std::max(1u,
                                           static_cast<unsigned int>(std::round(
                                             g.half_width / g.depth * n)));
        GridGenerator::subdivided_hyper_rectangle(triangulation,
                                                  {2 * half, n},
                                                  Point<dim>(-g.half_width, 0),
                                                  Point<dim>(g.half_width,
                                                             g.depth),
                                                  true);
      }
    // Grid sequencing: the first solve is on a coarser mesh (run()).
    triangulation.refine_global(problem.discretization.global_refinements -
                                n_coarse_levels());
  }

  void
  ShearFlow::Implementation::setup_system()
  {
    TimerOutput::Scope t(*timer, "setup");
    dof_handler.distribute_dofs(fe);
    locally_owned = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);

    constraints.clear();
    constraints.reinit(locally_relevant);
    DoFTools::make_hanging_node_constraints(dof_handler, constraints);
    if (scene.is_strip() && problem.discretization.periodic_strip)
      DoFTools::make_periodicity_constraints(dof_handler, 0, 1, 0, constraints);
    for (const auto id : scene.walls())
      VectorTools::interpolate_boundary_values(dof_handler,
                                               id,
                                               Functions::ZeroFunction<dim>(),
                                               constraints);
    constraints.close();

    DynamicSparsityPattern dsp(locally_relevant);
    DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    SparsityTools::distribute_sparsity_pattern(dsp,
                                               locally_owned,
                                               comm,
                                               locally_relevant);
    system_matrix.reinit(locally_owned, locally_owned, dsp, comm);
    solution.reinit(locally_owned, locally_relevant, comm);
    evaluation_point.reinit(locally_owned, locally_relevant, comm);
    ghosted_update.reinit(locally_owned, locally_relevant, comm);
    dual.clear();
    dual_trial.clear();
    dual_reset = true;
    current.reinit(locally_owned, comm);
    newton_update.reinit(locally_owned, comm);
    system_rhs.reinit(locally_owned, comm);
    amg.reset();
    system_ready = false;

    // ||F||: the residual at u = 0 is minus the load vector.
    MPIVector zero(locally_owned, locally_relevant, comm);
    load_norm = assemble_system(zero, Linearization::picard, false);
    if (!(load_norm > 0))
      load_norm = 1;
  }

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
  double
  ShearFlow::Implementation::assemble_system(const MPIVector &u,
                                             Linearization    mode,
                                             bool             with_matrix,
                                             const MPIVector *update,
                                             const double     lambda)
  {
    // degree + 2 points per direction. degree + 1 (as step-15) was tried:
    // 6-22 % fewer instructions, the same nonlinear / linear ratio, but the
    // periodic strip at 263 425 DoFs then stagnated at 1.1x its round-off
    // floor instead of below it (docs/performance.md).
    const QGauss<dim>      quadrature(fe.degree + 2);
    FEValues<dim>          fe_values(fe,
                            quadrature,
                            update_values | update_gradients |
                              update_quadrature_points | update_JxW_values);
    const unsigned int     dofs_per_cell = fe.n_dofs_per_cell();
    const unsigned int     n_q           = quadrature.size();
    FullMatrix<double>     cell_matrix(dofs_per_cell, dofs_per_cell);
    dealii::Vector<double> cell_rhs(dofs_per_cell);
    // Shape gradients by component (gx, gy) and their images under the
    // point's 2x2 tangent (tx, ty): plain arrays the compiler vectorizes.
    std::vector<double>    gx(dofs_per_cell), gy(dofs_per_cell);
    std::vector<double>    tx(dofs_per_cell), ty(dofs_per_cell);
    dealii::Vector<double> u_local(dofs_per_cell), du_local(dofs_per_cell);
    std::vector<types::global_dof_index> dofs(dofs_per_cell);
    const double                         safety = problem.solver.tangent_safety;
    const double                         f      = scene.body_force;
    const bool         primal_dual = problem.solver.primal_dual_newton;
    const std::size_t  n_points    = triangulation.n_active_cells() * n_q;
    TimerOutput::Scope t(*timer, "assembly");
    system_ready = false;
    if (primal_dual && dual.size() != n_points)
      {
        dual.assign(n_points, Tensor<1, dim>());
        dual_reset = true;
      }
    if (primal_dual && update)
      dual_trial.resize(n_points);

    if (with_matrix)
      {
        system_matrix = 0;
        matrix_mode   = mode;
      }
    system_rhs         = 0;
    safeguarded_points = 0;
    clamped_points     = 0;
    nonconvex_points   = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          // The gradients at each point are summed from these below, with
          // the shape gradients the tangent uses (FEValues::
          // get_function_gradients() allocates a vector per call).
          cell->get_dof_values(u, u_local);
          if (update)
            cell->get_dof_values(*update, du_local);
          cell_matrix = 0;
          cell_rhs    = 0;
          for (unsigned int q = 0; q < n_q; ++q)
            {
              Tensor<1, dim> grad_u, grad_du;
              for (unsigned int j = 0; j < dofs_per_cell; ++j)
                {
                  const Tensor<1, dim> &g = fe_values.shape_grad(j, q);
                  gx[j]                   = g[0];
                  gy[j]                   = g[1];
                  grad_u += u_local[j] * g;
                  if (update)
                    grad_du += du_local[j] * g;
                }
              const double gd = grad_u.norm();
              const double p  = scene.pressure(fe_values.quadrature_point(q));
              const auto   v  = law.viscosity(gd, p, epsilon);
              const double gr = v.regularized_rate;
              clamped_points += v.stress.ic_clamped;
              // A trial u0 + lambda du: the accepted state's gradient.
              const Tensor<1, dim> grad0 =
                update ? grad_u - lambda * grad_du : grad_u;
              // |grad u| along the segment from the accepted state is
              // convex in lambda: its largest value is at an end.
              if (update && track_convexity &&
                  (v.dstress_drate < 0 ||
                   std::max(gd, grad0.norm()) >= first_decreasing_rate(p)))
                ++nonconvex_points;
              const Tensor<1, dim> m = grad_u / gr;
              Tensor<1, dim>       w = m;
              if (primal_dual)
                {
                  const std::size_t index = cell->active_cell_index() * n_q + q;
                  if (update)
                    {
                      // Linearized w gr = grad u about the accepted state
                      // u0 = u - lambda du, w0, projected into the unit
                      // ball.
                      const double gr0 =
                        std::sqrt(grad0.norm_square() + epsilon * epsilon);
                      const Tensor<1, dim> m0 = grad0 / gr0;
                      const Tensor<1, dim> w0 = dual[index];
                      const Tensor<1, dim> dw =
                        (m0 - w0) + (grad_du - w0 * (m0 * grad_du)) / gr0;
                      // (u, w) move together along their joint Newton
                      // direction, with the step length of the line search,
                      // unless the step was cut below 0.1 (four halvings
                      // or more): then the linearization about (u0, w0)
                      // failed and its prediction of w is dropped too; w
                      // restarts at m (a plain tangent next). Measured
                      // (Newton steps on the final mesh, bench channel
                      // r3-r6 / channel scene per mesh / default scene):
                      // 10 9 10 9 / 11 8 13 9 10 10 / 24, 11 like this;
                      // without the restart 10 9 10 9 / 30 8 13 9 10 10 /
                      // 36, 12; restarting after any damped step 10 11 10
                      // 18 / 11 7 10 10 9 9 / 24, 12; with the full dw
                      // whatever the step 10 9 9 9 / 27 6 10 9 9 8 (40-54
                      // steps in all); plain Newton 11 12 11 11 (r6 only
                      // through the epsilon ladder) / 7 8 10 10 10 36 / 26,
                      // 11.
                      w                 = lambda < 0.1 ? m : w0 + lambda * dw;
                      const double norm = w.norm();
                      if (norm > 1)
                        w /= norm;
                      dual_trial[index] = w;
                    }
                  else if (dual_reset)
                    dual[index] = m;
                  else
                    w = dual[index];
                }
              // c = 1 - d ln tau / d ln gr (plain tangent eta (I - c m (x) m),
              // deta/dgd = -c eta gd / gr^2). The rank-two term's extreme
              // eigenvalues are (w.m -+ |w||m|)/2: the smallest eigenvalue
              // of the tangent is kept >= safety eta.
              double c =
                gd > 0 ? -v.dviscosity_drate * gr * gr / (gd * v.viscosity) : 0;
              if (mode == Linearization::picard)
                c = 0;
              else if (c > 0)
                {
                  const double top = 0.5 * (w * m + w.norm() * m.norm());
                  if (1 - c * top < safety)
                    {
                      c = (1 - safety) / top;
                      ++safeguarded_points;
                    }
                }
              static_assert(dim == 2, "the 2x2 point tangent below");
              // The point's contribution is grad phi_i . A grad phi_j with
              // the symmetric A = JxW (eta I - ce (w (x) m + m (x) w)): A is
              // applied to each shape gradient once (tx, ty), so each entry
              // of the lower triangle costs two multiply-adds per point.
              const double JxW  = fe_values.JxW(q);
              const double ce   = 0.5 * c * v.viscosity;
              const double a_xx = JxW * (v.viscosity - 2 * ce * w[0] * m[0]);
              const double a_xy = -JxW * ce * (w[0] * m[1] + w[1] * m[0]);
              const double a_yy = JxW * (v.viscosity - 2 * ce * w[1] * m[1]);
              const double sx   = JxW * v.viscosity * grad_u[0];
              const double sy   = JxW * v.viscosity * grad_u[1];
              const double fJxW = f * JxW;
              for (unsigned int i = 0; i < dofs_per_cell; ++i)
                cell_rhs(i) += fJxW * fe_values.shape_value(i, q) -
                               (sx * gx[i] + sy * gy[i]);
              if (with_matrix)
                {
                  for (unsigned int j = 0; j < dofs_per_cell; ++j)
                    {
                      tx[j] = a_xx * gx[j] + a_xy * gy[j];
                      ty[j] = a_xy * gx[j] + a_yy * gy[j];
                    }
                  for (unsigned int i = 0; i < dofs_per_cell; ++i)
                    {
                      double *row = &cell_matrix(i, 0);
                      for (unsigned int j = 0; j <= i; ++j)
                        row[j] += gx[i] * tx[j] + gy[i] * ty[j];
                    }
                }
            }
          if (with_matrix)
            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              for (unsigned int j = i + 1; j < dofs_per_cell; ++j)
                cell_matrix(i, j) = cell_matrix(j, i);
          cell->get_dof_indices(dofs);
          if (with_matrix)
            constraints.distribute_local_to_global(
              cell_matrix, cell_rhs, dofs, system_matrix, system_rhs);
          else
            constraints.distribute_local_to_global(cell_rhs, dofs, system_rhs);
        }
    if (with_matrix)
      system_matrix.compress(VectorOperation::add);
    system_rhs.compress(VectorOperation::add);
    safeguarded_points = Utilities::MPI::sum(safeguarded_points, comm);
    clamped_points     = Utilities::MPI::sum(clamped_points, comm);
    nonconvex_points   = Utilities::MPI::sum(nonconvex_points, comm);
    return system_rhs.l2_norm();
  }

  double
  ShearFlow::Implementation::residual(const MPIVector &u)
  {
    return assemble_system(u, Linearization::picard, false) / load_norm;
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
  double
  ShearFlow::Implementation::roundoff_floor() const
  {
    const double unit = std::numeric_limits<double>::epsilon() / 2;
    // Epetra's local rows and columns (deal.II's row iterators copy a row
    // per entry: minutes on 2.6e5 DoFs).
    const Epetra_CrsMatrix &A = system_matrix.trilinos_matrix();
    std::vector<double>     u_column(A.NumMyCols());
    for (int c = 0; c < A.NumMyCols(); ++c)
      u_column[c] = solution(TrilinosWrappers::global_index(A.ColMap(), c));
    double sum = 0;
    for (int row = 0; row < A.NumMyRows(); ++row)
      {
        if (constraints.is_constrained(
              TrilinosWrappers::global_index(A.RowMap(), row)))
          continue;
        int     n       = 0;
        double *values  = nullptr;
        int    *columns = nullptr;
        A.ExtractMyRowView(row, n, values, columns);
        for (int k = 0; k < n; ++k)
          {
            const double e = values[k] * u_column[columns[k]];
            sum += e * e;
          }
      }
    sum = Utilities::MPI::sum(sum, comm);
    return unit * std::sqrt(sum / 3) / load_norm;
  }

  TrilinosWrappers::PreconditionAMG::AdditionalData
  ShearFlow::Implementation::amg_data() const
  {
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.higher_order_elements = fe.degree > 1;
    data.smoother_sweeps       = 2;
    data.aggregation_threshold = 0.02;
    return data;
  }

  // ML checks every key of its parameter list against the full list of
  // valid ones at each setup (7 % of the default scene's nonlinear solve,
  // callgrind); the keys here are deal.II's own, so the check is skipped
  // (a key added here by hand is not checked: spell it as ML does).
  void
  ShearFlow::Implementation::initialize_amg(
    TrilinosWrappers::PreconditionAMG &preconditioner) const
  {
    Teuchos::ParameterList              parameters;
    std::unique_ptr<Epetra_MultiVector> constant_modes;
    amg_data().set_parameters(parameters, constant_modes, system_matrix);
    parameters.set("ML validate parameter list", false);
    preconditioner.initialize(system_matrix, parameters);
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
  ShearFlow::Implementation::solve(const double relative_tolerance)
  {
    TimerOutput::Scope t(*timer, "linear solve");
    const auto         start    = std::chrono::steady_clock::now();
    const double       rhs_norm = system_rhs.l2_norm();
    const double       decades = std::max(1.0, -std::log10(relative_tolerance));
    const bool         inexact = problem.solver.inexact_newton;
    const auto         build   = [&] {
      TimerOutput::Scope t(*timer, "AMG setup");
      const auto         t0 = std::chrono::steady_clock::now();
      amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      initialize_amg(*amg);
      amg_stale = false;
      amg_mode  = matrix_mode;
      // Decisions below depend on timings: the same on every rank.
      amg_setup_time = Utilities::MPI::max(seconds_since(t0), comm);
      ++summary.amg_setups;
    };
    double     last_residual = 0;
    const auto cg =
      [&](unsigned int max_steps, unsigned int &steps, bool from_zero) {
        SolverControl control(max_steps,
                              relative_tolerance * rhs_norm,
                              false,
                              false);
        if (from_zero)
          newton_update = 0;
        const auto t0 = std::chrono::steady_clock::now();
        bool       ok = true;
        try
          {
            SolverCG<MPIVector> solver(control);
            solver.solve(system_matrix, newton_update, system_rhs, *amg);
          }
        catch (const SolverControl::NoConvergence &)
          {
            ok = false;
          }
        steps += control.last_step();
        last_residual = control.last_value();
        if (control.last_step() > 0)
          cg_step_time =
            Utilities::MPI::max(seconds_since(t0), comm) / control.last_step();
        return ok;
      };
    // A new hierarchy costs about as much as this many CG steps (measured:
    // 20-60 on 2D Q2 meshes of 1e3-1e5 DoFs); a constant, not a timing, so
    // that runs are reproducible and all ranks decide alike.
    const auto setup_in_steps = [] { return 20.0; };
    const auto budget         = [&] {
      return static_cast<unsigned int>(
        std::ceil(std::max(10.0, 2 * amg_rate * decades)));
    };

    // A hierarchy is reused only for the linearization it was built for: the
    // Newton tangent is a different operator from the Picard secant (soft
    // along the stress direction where the secant is stiff); the first Newton
    // step on the Picard hierarchy took 62 CG iterations at tolerance 0.1 on
    // the default scene's final mesh.
    bool reused = amg && !amg_stale && amg_mode == matrix_mode &&
                  problem.solver.reuse_preconditioner;
    if (!reused)
      build();
    unsigned int iterations = 0;
    bool         converged  = false;
    if (reused)
      {
        converged =
          cg(static_cast<unsigned int>(budget() + std::ceil(setup_in_steps())),
             iterations,
             true);
        if (converged && iterations > amg_rate * decades + setup_in_steps())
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
            ++summary.truncated_linear_solves;
          }
        else
          converged = cg(5000, iterations, false);
      }
    if (!converged)
      {
        SolverControl                  direct_control;
        TrilinosWrappers::SolverDirect direct(direct_control);
        newton_update = 0;
        direct.solve(system_matrix, newton_update, system_rhs);
        summary.diagnosis += "CG stalled once; a direct solve was used. ";
      }
    constraints.distribute(newton_update);
    ++summary.linear_solves;
    summary.linear_iterations += iterations;
    summary.linear_solve_time += seconds_since(start);
    return iterations;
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
  ShearFlow::Implementation::line_search(double        r,
                                         Linearization next_mode,
                                         double       &lambda,
                                         double       &r_trial)
  {
    lambda         = 1;
    ghosted_update = newton_update;
    // system_rhs = -R(solution) still (the solve does not change it).
    const double slope0 = -(system_rhs * newton_update);
    bool         energy = problem.solver.line_search_on_energy && slope0 < 0 &&
                  r >= 100 * problem.solver.tolerance;
    const auto trial = [&](double step, bool with_matrix) {
      current = solution;
      current.add(step, newton_update);
      evaluation_point = current;
      r_trial          = assemble_system(evaluation_point,
                                next_mode,
                                with_matrix,
                                &ghosted_update,
                                step) /
                load_norm;
      return std::isfinite(r_trial);
    };
    const auto accept = [&](bool with_matrix) {
      system_ready       = with_matrix;
      system_safeguarded = safeguarded_points;
      if (problem.solver.primal_dual_newton)
        dual.swap(dual_trial);
      return true;
    };
    // Bracket of the root of phi': lo (phi' <= 0), hi (phi' > 0). Halving
    // from hi while lo = 0, bisection once lo > 0: at a plug edge phi' is
    // step-like (it jumps from ~ phi'(0) to ~ +100 |phi'(0)| where the
    // points cross grad u = 0), which defeats secant steps.
    double lo = 0, hi = 1;
    for (unsigned int k = 0; k < 10; ++k)
      {
        track_convexity   = energy;
        const bool finite = trial(lambda, k == 0);
        // The path to this trial reached a decreasing part of the flow
        // curve somewhere: no convexity bound, back to ||R||.
        if (energy && nonconvex_points > 0)
          {
            energy = false;
            ++summary.energy_fallbacks;
          }
        if (finite && (k == 0 || !energy) && r_trial <= (1 - 1e-4 * lambda) * r)
          return accept(k == 0);
        if (!energy)
          {
            if (k < 9)
              lambda *= 0.5;
            continue;
          }
        const double slope = finite ? -(system_rhs * newton_update) :
                                      std::numeric_limits<double>::infinity();
        if (slope <= 0)
          {
            // Near the minimizer: the slope has fallen to half, or the
            // bracket is within 20 % of its upper end.
            if (k == 0 || slope >= 0.5 * slope0 || hi - lambda <= 0.2 * hi)
              {
                summary.energy_steps += k > 0;
                return accept(k == 0);
              }
            lo = lambda;
          }
        else
          hi = lambda;
        lambda = lo > 0 ? 0.5 * (lo + hi) : 0.5 * hi;
      }
    track_convexity = false;
    if (energy && lo > 0 && trial(lo, false))
      {
        lambda = lo; // phi'(lo) < 0: a decrease of Phi
        ++summary.energy_steps;
        return accept(false);
      }
    return false;
  }

  // Picard steps (one also when the start is worse than u = 0), then Newton
  // with a backtracking line search on ||R||.
  // Inexact Newton: the CG tolerance follows Eisenstat and Walker's choice
  // 2, eta_k = 0.9 (r_k / r_{k-1})^2 (safeguarded, at most 0.1), so that
  // the linear solves are only as accurate as the linearization is; it
  // never asks for more than a tenth of what the nonlinear tolerance needs.
  bool
  ShearFlow::Implementation::nonlinear_solve(unsigned int picard_steps,
                                             double       tolerance,
                                             unsigned int max_newton_steps)
  {
    TimerOutput::Scope t(*timer, "nonlinear solve");
    const auto        &settings = problem.solver;
    first_decreasing_rates(); // at this epsilon
    const auto mode_of = [&](unsigned int k) {
      return k < picard_steps ? Linearization::picard : Linearization::newton;
    };
    // One pass: the residual and the first step's matrix (a plain Newton
    // tangent: the direction iterate starts from the state).
    dual_reset            = true;
    const auto first_mode = mode_of(0);
    double     r = assemble_system(solution, first_mode, true) / load_norm;
    dual_reset   = false;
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
    system_ready                 = true;
    system_safeguarded           = safeguarded_points;
    const unsigned int max_steps = picard_steps + max_newton_steps;
    constexpr double   eta_max = 0.1, gamma = 0.9;
    double             eta = eta_max, r_previous = r, last_lambda = 1;
    unsigned int       newton = 0;
    stagnated                 = false;
    at_roundoff_floor         = false;
    summary.roundoff_floor    = 0; // of this mesh and stage only
    for (unsigned int k = 0; k < max_steps && r > tolerance; ++k)
      {
        const auto    mode = mode_of(k);
        NonlinearStep step;
        step.kind    = mode == Linearization::picard ? "picard" : "newton";
        step.epsilon = epsilon;
        if (!system_ready || matrix_mode != mode)
          {
            assemble_system(solution, mode, true);
            system_safeguarded = safeguarded_points;
          }
        step.safeguarded = system_safeguarded;
        // Near the tolerance: is it attainable at all? (cheap: one pass
        // over the matrix).
        if (r < 100 * tolerance)
          {
            summary.roundoff_floor = roundoff_floor();
            if (r <= summary.roundoff_floor)
              {
                pcout << "    |R|/|F| = " << r
                      << " is below the round-off floor "
                      << summary.roundoff_floor << ": converged" << std::endl;
                at_roundoff_floor = true;
                break;
              }
          }

        double forcing = settings.linear_tolerance;
        if (settings.inexact_newton)
          {
            if (mode == Linearization::newton && newton > 0)
              {
                const double safeguard = gamma * eta * eta;
                eta                    = gamma * std::pow(r / r_previous, 2);
                if (safeguard > 0.1)
                  eta = std::max(eta, safeguard);
                eta = std::min(eta, eta_max);
              }
            forcing =
              std::max(settings.linear_tolerance,
                       std::min(eta_max, std::max(eta, 0.1 * tolerance / r)));
          }
        // After a damped step the tangent has changed where points crossed
        // between plug and sheared branch: a reused hierarchy then missed
        // its budget every time (measured on the default scene: the same
        // AMG setups, 374 -> 304 CG iterations when it is rebuilt at once).
        if (last_lambda < 1)
          amg_stale = true;
        step.linear_iterations = solve(forcing);

        double lambda = 1, r_trial = r;
        if (!line_search(r, mode_of(k + 1), lambda, r_trial) &&
            mode == Linearization::newton)
          {
            // Not a descent direction (decreasing flow curve, or far from
            // the solution): take a Picard step instead.
            step.kind = "newton->picard";
            assemble_system(solution, Linearization::picard, true);
            step.linear_iterations += solve(forcing);
            if (!line_search(r, mode_of(k + 1), lambda, r_trial))
              {
                // No direction reduces ||R||: round-off level of this
                // discretization (or a genuinely stuck iteration).
                pcout << "    stagnated at |R|/|F| = " << r << std::endl;
                stagnated = true;
                break;
              }
          }
        if (!std::isfinite(r_trial))
          {
            summary.diagnosis += "the nonlinear iteration produced a "
                                 "non-finite residual and was stopped. ";
            return false;
          }
        solution         = evaluation_point;
        r_previous       = r;
        r                = r_trial;
        step.step_length = lambda;
        last_lambda      = lambda;
        step.residual    = r;
        summary.history.push_back(step);
        (mode == Linearization::picard ? summary.picard_iterations :
                                         summary.newton_iterations)++;
        newton += mode == Linearization::newton;
        pcout << "    " << step.kind << " eps=" << epsilon << "  |R|/|F|=" << r
              << "  step=" << lambda << "  CG tol=" << forcing
              << " its=" << step.linear_iterations
              << (step.safeguarded ?
                    "  safeguarded points=" + std::to_string(step.safeguarded) :
                    "")
              << std::endl;
      }
    // Reported at the final state when its matrix is at hand.
    if (system_ready && !at_roundoff_floor)
      summary.roundoff_floor = roundoff_floor();
    summary.newton_iterations_last_stage = newton;
    summary.final_residual               = r;
    ++summary.continuation_stages;
    return r <= tolerance || at_roundoff_floor;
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
  ShearFlow::Implementation::solve_with_continuation(unsigned int picard_steps,
                                                     double       tolerance)
  {
    const auto  &s      = problem.solver;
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
        if (stagnated && summary.final_residual <= std::max(tolerance, 1e-6))
          {
            pcout << "    stagnated at eps=" << target
                  << " below the ladder's tolerance: no continuation"
                  << std::endl;
            summary.diagnosis +=
              "Newton stagnated at |R|/|F| = " +
              format_number(summary.final_residual) +
              " below the continuation's stage tolerance, where no Newton or "
              "Picard direction reduces it (a floor of this discretization, "
              "not a divergence). ";
            return false;
          }
        pcout << "    no convergence at eps=" << target
              << ": continuation in epsilon from the start state" << std::endl;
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

  // The yardstick for the nonlinear solve (design section 9): one linear
  // solve of the same size done from scratch, i.e. assemble the Newton
  // tangent at the solution, build a fresh AMG, CG from zero to
  // `Linear tolerance`. Nothing of it is kept.
  void
  ShearFlow::Implementation::measure_one_linear_solve()
  {
    const auto   start = std::chrono::steady_clock::now();
    const double cpu0  = cpu_seconds();
    dual_reset         = true; // the plain tangent at the solution
    assemble_system(solution, Linearization::newton, true);
    TrilinosWrappers::PreconditionAMG fresh;
    initialize_amg(fresh);
    SolverControl control(5000,
                          problem.solver.linear_tolerance *
                            system_rhs.l2_norm(),
                          false,
                          false);
    newton_update = 0;
    try
      {
        SolverCG<MPIVector> cg(control);
        cg.solve(system_matrix, newton_update, system_rhs, fresh);
      }
    catch (const SolverControl::NoConvergence &)
      {}
    summary.one_linear_solve_time       = seconds_since(start);
    summary.one_linear_solve_cpu_time   = cpu_seconds() - cpu0;
    summary.one_linear_solve_iterations = control.last_step();
    system_ready                        = false;
  }

  void
  ShearFlow::Implementation::refine_mesh(const bool everywhere)
  {
    if (everywhere)
      for (const auto &cell : triangulation.active_cell_iterators())
        if (cell->is_locally_owned())
          cell->set_refine_flag();
    if (!everywhere)
      {
        dealii::Vector<float> indicators(triangulation.n_active_cells());
        KellyErrorEstimator<dim>::estimate(dof_handler,
                                           QGauss<dim - 1>(fe.degree + 1),
                                           {},
                                           solution,
                                           indicators);
        parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(
          triangulation,
          indicators,
          problem.discretization.refine_fraction,
          problem.discretization.coarsen_fraction);
      }
    parallel::distributed::SolutionTransfer<dim, MPIVector> transfer(
      dof_handler);
    triangulation.prepare_coarsening_and_refinement();
    transfer.prepare_for_coarsening_and_refinement(solution);
    triangulation.execute_coarsening_and_refinement();
    setup_system();
    MPIVector transferred(locally_owned, comm);
    transfer.interpolate(transferred);
    constraints.distribute(transferred);
    solution = transferred;
  }

  // Samples the solution along the line x = 0 (the strip's edge, the
  // channel's centre line) at Gauss-Lobatto points of each cell face there.
  void
  ShearFlow::Implementation::sample_profile()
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
    const double                L = scene.s_max() - scene.s_min();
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
              pt.pressure    = scene.pressure(x);
              pt.shear_rate  = grad_u[q].norm();
              pt.I           = law.inertial_number(pt.shear_rate, pt.pressure);
              pt.viscosity =
                law.viscosity(pt.shear_rate, pt.pressure, epsilon).viscosity;
              pt.stress       = pt.viscosity * pt.shear_rate;
              pt.yield_stress = law.yield_stress(pt.pressure);
              pt.u_reference =
                reference_velocity ? reference_velocity(pt.s) : 0;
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

  // The step-57 process_solution: flux, surface velocity, plug thickness
  // and the error against the reference profile.
  void
  ShearFlow::Implementation::process_solution()
  {
    TimerOutput::Scope t(*timer, "process solution");
    sample_profile();
    const auto &prof = summary.profile;

    // Plug: walk from the stress-free end (surface, or centre of the chute)
    // towards the wall while the stress stays below the yield stress. The
    // end point itself (zero stress) is skipped.
    const bool   chute = problem.geometry.scene == Scene::vertical_chute;
    const double s_end = chute ? 0 : scene.s_max();
    std::vector<const ProfilePoint *> walk;
    for (auto it = prof.rbegin(); it != prof.rend(); ++it)
      if (!chute || it->s >= 0)
        walk.push_back(&*it);
    if (chute)
      std::reverse(walk.begin(), walk.end()); // centre first
    summary.plug_thickness = 0;
    bool all_unyielded     = walk.size() > 1;
    for (std::size_t i = 1; i < walk.size(); ++i)
      {
        const double g = walk[i]->stress - walk[i]->yield_stress;
        if (g >= 0)
          {
            all_unyielded = false;
            if (i > 1)
              {
                const double g0 =
                  walk[i - 1]->stress - walk[i - 1]->yield_stress;
                const double t = g0 / (g0 - g);
                const double s =
                  walk[i - 1]->s + t * (walk[i]->s - walk[i - 1]->s);
                summary.plug_thickness = std::abs(s - s_end);
              }
            break;
          }
      }
    if (all_unyielded)
      summary.plug_thickness =
        chute ? problem.geometry.half_width : problem.geometry.depth;
    summary.flowing = !all_unyielded;

    double surface = 0;
    for (const auto &pt : prof)
      surface = std::max(surface, pt.u);
    summary.surface_velocity = surface;

    // Flux: integral of u over the domain (per unit width on a strip).
    const QGauss<dim> quadrature(fe.degree + 2);
    FEValues<dim> fe_values(fe, quadrature, update_values | update_JxW_values);
    std::vector<double> u(quadrature.size());
    double              flux = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values.get_function_values(solution, u);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            flux += u[q] * fe_values.JxW(q);
        }
    flux = Utilities::MPI::sum(flux, comm);
    if (scene.is_strip())
      flux /= strip_columns() * (scene.s_max() - scene.s_min()) /
              problem.discretization.coarse_cells;
    summary.flux = flux;

    summary.n_cells = triangulation.n_global_active_cells();
    summary.n_dofs  = dof_handler.n_dofs();
    if (!reference_velocity)
      return;
    const ReferenceVelocity reference(reference_velocity);
    dealii::Vector<float>   cellwise(triangulation.n_active_cells());
    const QGauss<dim>       error_quadrature(fe.degree + 3);
    VectorTools::integrate_difference(dof_handler,
                                      solution,
                                      reference,
                                      cellwise,
                                      error_quadrature,
                                      VectorTools::L2_norm);
    const double error =
      VectorTools::compute_global_error(triangulation,
                                        cellwise,
                                        VectorTools::L2_norm);
    MPIVector zero(locally_owned, locally_relevant, comm);
    VectorTools::integrate_difference(dof_handler,
                                      zero,
                                      reference,
                                      cellwise,
                                      error_quadrature,
                                      VectorTools::L2_norm);
    const double norm = VectorTools::compute_global_error(triangulation,
                                                          cellwise,
                                                          VectorTools::L2_norm);
    summary.reference = reference_name;
    summary.reference_l2_error = norm > 0 ? error / norm : error;
    summary.reference_surface_velocity =
      reference_velocity(chute ? 0.0 : scene.s_max());
    if (!reference_profile.points.empty())
      {
        summary.reference_plug_thickness = reference_profile.plug_thickness;
        summary.reference_flux = reference_profile.flux() * (chute ? 2 : 1);
      }
  }

  void
  ShearFlow::Implementation::output_results(unsigned int cycle)
  {
    TimerOutput::Scope      t(*timer, "output");
    const FlowPostprocessor postprocessor(law, scene, epsilon);
    DataOut<dim>            data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(solution, "u");
    data_out.add_data_vector(solution, postprocessor);
    dealii::Vector<float> subdomain(triangulation.n_active_cells());
    subdomain = static_cast<float>(triangulation.locally_owned_subdomain());
    data_out.add_data_vector(subdomain, "subdomain");
    data_out.build_patches(fe.degree);

    const unsigned int rank    = Utilities::MPI::this_mpi_process(comm);
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
    auto               piece   = [&](unsigned int r) {
      return "solution_" + Utilities::int_to_string(cycle, 2) + "." +
             Utilities::int_to_string(r, 4) + ".vtu";
    };
    coupling::write_atomically(output.directory / piece(rank),
                               [&](const std::filesystem::path &tmp) {
                                 std::ofstream out(tmp);
                                 data_out.write_vtu(out);
                               });
    if (rank != 0)
      return;
    std::vector<std::string> pieces;
    for (unsigned int r = 0; r < n_ranks; ++r)
      pieces.push_back(piece(r));
    const std::string pvtu =
      "solution_" + Utilities::int_to_string(cycle, 2) + ".pvtu";
    coupling::write_atomically(output.directory / pvtu,
                               [&](const std::filesystem::path &tmp) {
                                 std::ofstream out(tmp);
                                 data_out.write_pvtu_record(out, pieces);
                               });
    pvd_records.emplace_back(cycle, pvtu);
    coupling::write_atomically(output.directory / "solution.pvd",
                               [&](const std::filesystem::path &tmp) {
                                 std::ofstream out(tmp);
                                 DataOutBase::write_pvd_record(out,
                                                               pvd_records);
                               });
  }

  // profile.csv, profile.png (gnuplot, pngcairo), summary.json/.txt.
  void
  ShearFlow::Implementation::write_profile_files() const
  {
    const auto        &dir   = output.directory;
    const bool         chute = problem.geometry.scene == Scene::vertical_chute;
    std::ostringstream csv;
    csv << std::setprecision(12) << (chute ? "x" : "z")
        << ",u,u_reference,p,I,eta_eff,shear_rate,stress,yield_stress\n";
    for (const auto &pt : summary.profile)
      csv << pt.s << ',' << pt.u << ',' << pt.u_reference << ',' << pt.pressure
          << ',' << pt.I << ',' << pt.viscosity << ',' << pt.shear_rate << ','
          << pt.stress << ',' << pt.yield_stress << '\n';
    coupling::write_text_atomically(dir / "profile.csv", csv.str());
    // The same table whitespace-separated (numdiff, awk, gnuplot).
    std::string dat = "# " + csv.str();
    std::replace(dat.begin(), dat.end(), ',', ' ');
    coupling::write_text_atomically(dir / "profile.dat", dat);
    coupling::write_text_atomically(dir / "summary.json", summary.to_json());
    coupling::write_text_atomically(dir / "summary.txt", summary.to_text());

    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'sans,12'\n"
       << "set output 'profile.png.tmp'\n"
       << "set datafile separator ','\n"
       << "set grid\n"
       << (chute ? "set key center center\n" : "set key left top\n")
       << "set title '" << scene_name(summary.scene) << ", " << summary.rheology
       << "' noenhanced\n"; // file names carry underscores
    const std::string fe_cols  = chute ? "1:2" : "2:1";
    const std::string ref_cols = chute ? "1:3" : "3:1";
    gp << (chute ? "set xlabel 'x [m]'\nset ylabel 'u [m/s]'\n" :
                   "set xlabel 'u [m/s]'\nset ylabel 'z [m]'\n")
       << "plot 'profile.csv' skip 1 using " << fe_cols
       << " with lines lw 3 lc rgb '#1f77b4' title 'finite elements'";
    if (!summary.reference.empty())
      gp << ", '' skip 1 using " << ref_cols
         << " with lines lw 2 dt 2 lc rgb '#d62728' title 'reference: "
         << summary.reference << "'";
    gp << "\n";
    coupling::write_text_atomically(dir / "profile.gp", gp.str());
    const std::string command = "cd '" + dir.string() +
                                "' && gnuplot profile.gp > /dev/null 2>&1 && "
                                "mv -f profile.png.tmp profile.png";
    if (std::system(command.c_str()) != 0)
      std::cerr << "cohflow: warning: gnuplot failed; no profile.png"
                << std::endl;
  }

  // Cases with no steady state or an ill-posed flow curve are reported
  // before any work; returns the diagnosis ("" when all is well).
  std::string
  ShearFlow::Implementation::pre_check()
  {
    std::string notes;
    if (reference_profile.no_steady_flow)
      return "no steady flow at this angle/width: the driving stress exceeds "
             "tau(I) for every I at some depth (tan(theta) >= mu2 or "
             "m W >= mu2).";
    // Flow curve tau(I) at fixed p along the layer: decreasing where the
    // material shears makes the problem ill-posed; inside a plug it only
    // matters if the plug starts to yield.
    const auto       &points = reference_profile.points;
    const std::size_t stride = std::max<std::size_t>(1, points.size() / 200);
    std::string       sheared, unsheared;
    for (std::size_t i = 0; i < points.size(); i += stride)
      {
        const auto &pt    = points[i];
        const auto  check = law.check_flow_curve(pt.pressure, 1e-5, 1.0, 100);
        if (check.monotone)
          continue;
        std::string &note = pt.plug ? unsheared : sheared;
        if (note.empty())
          note = check.message() + " (at p = " + std::to_string(pt.pressure) +
                 " Pa" + (pt.plug ? ", where the material is unsheared" : "") +
                 "). ";
      }
    notes = sheared + unsheared;
    if (reference_profile.multiple_roots)
      notes += "several inertial numbers balance the stress at some depth. ";
    return notes;
  }

  // The smallest rate with d tau_reg / d gammadot < 0 on a log grid of rates
  // (factor 1.1, from far inside a plug to I ~ 1e4 at the pressure floor)
  // at pressures p0 1.2^k over the scene's range.
  void
  ShearFlow::Implementation::first_decreasing_rates()
  {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double     eps = epsilon;
    if (!decreasing_rate.empty() && decreasing_rate_epsilon == eps)
      return;
    decreasing_rate_epsilon = eps;
    decreasing_rate.clear();
    if (!(eps > 0))
      return; // no table: first_decreasing_rate() = 0, no potential search
    // Not queries of the solve (a table law's coverage); a law that refuses
    // a rate (a table outside its range with the error policy) is taken
    // as decreasing there.
    const coupling::UncountedQueries diagnostic(law);
    const auto                       decreases = [&](double rate, double p) {
      try
        {
          return law.viscosity(rate, p, eps).dstress_drate < 0;
        }
      catch (const std::exception &)
        {
          return true;
        }
    };
    decreasing_rate_p0 = std::max(scene.p_min, 1e-9 * scene.p_max);
    for (double p = decreasing_rate_p0; p > 0 && p <= 1.2001 * scene.p_max;
         p *= 1.2)
      {
        double first = inf;
        for (double rate = std::max(1e-2 * eps, 1e-12);
             rate < 1e7 && first == inf;
             rate *= 1.1)
          if (decreases(rate, p))
            first = rate;
        decreasing_rate.push_back(first);
      }
  }

  // Conservative between grid pressures and rates: the smaller of the two
  // bracketing pressures' values, one rate step lower.
  double
  ShearFlow::Implementation::first_decreasing_rate(const double p) const
  {
    if (decreasing_rate.empty())
      return 0;
    const double x =
      std::log(std::max(p, decreasing_rate_p0) / decreasing_rate_p0) /
      std::log(1.2);
    const std::size_t k =
      std::min(static_cast<std::size_t>(x), decreasing_rate.size() - 1);
    const std::size_t k1 = std::min(k + 1, decreasing_rate.size() - 1);
    return std::min(decreasing_rate[k], decreasing_rate[k1]) / 1.1;
  }

  FlowSummary
  ShearFlow::Implementation::run(const OutputSettings &out)
  {
    const auto start = std::chrono::steady_clock::now();
    output           = out;
    const bool root  = Utilities::MPI::this_mpi_process(comm) == 0;
    pcout.set_condition(root && !output.quiet);
    timer             = std::make_unique<TimerOutput>(comm,
                                          pcout,
                                          TimerOutput::summary,
                                          TimerOutput::wall_times);
    summary           = FlowSummary();
    summary.scene     = problem.geometry.scene;
    summary.rheology  = law.name();
    summary.n_ranks   = Utilities::MPI::n_mpi_processes(comm);
    summary.epsilon   = problem.solver.regularization;
    summary.diagnosis = pre_check();

    make_grid();
    setup_system();
    pcout << scene_name(summary.scene) << " (" << law.name()
          << "): " << dof_handler.n_dofs() << " DoFs on " << summary.n_ranks
          << " rank(s)" << std::endl;
    if (reference_profile.no_steady_flow)
      {
        summary.converged = false;
        process_solution();
        summary.wall_time = seconds_since(start);
        if (root && output.write_files)
          write_profile_files();
        pcout << summary.to_text();
        return summary;
      }

    const auto &s      = problem.solver;
    const auto  solve0 = std::chrono::steady_clock::now();
    double      cpu0   = cpu_seconds();
    // Grid sequencing: Newton from a cold start needs many damped steps
    // where a plug stiffens (~log(1/epsilon) of them); on a mesh 4^k times
    // smaller they are cheap, and the interpolated solution is a start from
    // which the fine mesh needs a few full steps.
    const double coarse_tolerance = std::max(s.tolerance, 1e-3);
    summary.converged =
      solve_with_continuation(s.picard_iterations,
                              n_coarse_levels() > 0 ? coarse_tolerance :
                                                      s.tolerance);
    for (unsigned int level = 1; level <= n_coarse_levels(); ++level)
      {
        refine_mesh(true);
        pcout << "  finer mesh: " << dof_handler.n_dofs() << " DoFs"
              << std::endl;
        summary.converged = solve_with_continuation(
          0, level == n_coarse_levels() ? s.tolerance : coarse_tolerance);
      }
    summary.final_nonlinear_solve_time     = seconds_since(solve0);
    summary.final_nonlinear_solve_cpu_time = cpu_seconds() - cpu0;
    summary.nonlinear_solve_time           = summary.final_nonlinear_solve_time;
    process_solution();
    if (output.write_files)
      output_results(0);
    summary.cycles.emplace_back(summary.n_dofs, summary.reference_l2_error);

    for (unsigned int cycle = 1;
         cycle <= problem.discretization.adaptive_cycles;
         ++cycle)
      {
        refine_mesh();
        pcout << "  cycle " << cycle << ": " << dof_handler.n_dofs() << " DoFs"
              << std::endl;
        const auto cycle0 = std::chrono::steady_clock::now();
        cpu0              = cpu_seconds();
        summary.converged = solve_with_continuation(0, s.tolerance);
        summary.final_nonlinear_solve_time     = seconds_since(cycle0);
        summary.final_nonlinear_solve_cpu_time = cpu_seconds() - cpu0;
        summary.nonlinear_solve_time += summary.final_nonlinear_solve_time;
        process_solution();
        if (output.write_files)
          output_results(cycle);
        summary.cycles.emplace_back(summary.n_dofs, summary.reference_l2_error);
      }
    summary.ic_clamped_points = clamped_points;
    measure_one_linear_solve();
    if (!summary.converged)
      summary.diagnosis +=
        "Newton did not reach |R|/|F| <= " + format_number(s.tolerance) +
        " (reached " + format_number(summary.final_residual) + "). ";
    else if (summary.final_residual > s.tolerance)
      summary.diagnosis +=
        "converged to the round-off floor: |R|/|F| = " +
        format_number(summary.final_residual) + " is above the tolerance " +
        format_number(s.tolerance) +
        " but below the residual of the exact discrete solution rounded to "
        "doubles (" +
        format_number(summary.roundoff_floor) + "). ";
    if (!summary.flowing)
      summary.diagnosis += "no flow: the stress is below the yield stress "
                           "through the whole layer (plug thicker than the "
                           "layer; below the cohesive h_stop). ";
    if (clamped_points > 0)
      summary.diagnosis += "Ic was clamped below 1 at " +
                           std::to_string(clamped_points) +
                           " quadrature points. ";
    while (!summary.diagnosis.empty() && summary.diagnosis.back() == ' ')
      summary.diagnosis.pop_back();
    summary.wall_time = seconds_since(start);
    if (root && output.write_files)
      write_profile_files();
    pcout << summary.to_text();
    return summary;
  }

  ShearFlow::ShearFlow(const FlowProblem        &problem,
                       const coupling::Rheology &law,
                       MPI_Comm                  communicator)
    : impl(std::make_unique<Implementation>(problem, law, communicator))
  {}

  ShearFlow::~ShearFlow() = default;

  void
  ShearFlow::set_reference(const std::string            &name,
                           std::function<double(double)> velocity)
  {
    impl->set_reference(name, std::move(velocity));
  }

  FlowSummary
  ShearFlow::run(const OutputSettings &output)
  {
    return impl->run(output);
  }
} // namespace cohflow::continuum
