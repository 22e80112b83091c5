#include "flow_parameters.h"

#include <deal.II/base/mpi.h>

#include <continuum/flow_scene.h>
#include <coupling/rheology_tabulated.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "calibrate_parameters.h"
#include "parameter_file.h"

namespace cohflow::apps
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  namespace
  {
    std::string
    str(double x)
    {
      std::ostringstream out;
      out << x;
      return out.str();
    }
  } // namespace

  void
  SceneParameters::declare_parameters(ParameterHandler &prm)
  {
    const continuum::FlowGeometry d;
    prm.enter_subsection("Scene");
    std::string doc = "The flow, by registered name:";
    for (const auto &name : continuum::scene_names())
      doc += " '" + name + "': " + continuum::scene_description(name) + ";";
    prm.declare_entry("Scene",
                      d.scene,
                      Patterns::Selection(continuum::scene_name_list()),
                      doc);
    prm.declare_entry("Depth",
                      str(d.depth),
                      positive,
                      "Layer depth h [m] (inclined plane and channel).");
    prm.declare_entry("Angle",
                      str(d.angle),
                      Patterns::Double(0, 90),
                      "Inclination theta [degrees] (inclined plane and "
                      "channel); tan(theta) must lie in (mu1, mu2).");
    prm.declare_entry("Half width",
                      str(d.half_width),
                      positive,
                      "Half width W [m] (vertical chute, inclined channel).");
    prm.declare_entry(
      "Confining pressure",
      str(d.confining_pressure),
      positive,
      "Uniform normal stress P [Pa] across the vertical chute.");
    prm.declare_entry("Packing fraction",
                      str(d.packing_fraction),
                      Patterns::Double(0.01, 0.91),
                      "nu: bulk density rho_b = nu rho_s (uniform).");
    prm.declare_entry("Gravity", str(d.gravity), positive, "g [m/s^2].");
    prm.leave_subsection();
  }

  void
  SceneParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Scene");
    geometry.scene              = prm.get("Scene");
    geometry.depth              = prm.get_double("Depth");
    geometry.angle              = prm.get_double("Angle");
    geometry.half_width         = prm.get_double("Half width");
    geometry.confining_pressure = prm.get_double("Confining pressure");
    geometry.packing_fraction   = prm.get_double("Packing fraction");
    geometry.gravity            = prm.get_double("Gravity");
    prm.leave_subsection();
  }

  void
  GrainParameters::declare_parameters(ParameterHandler &prm)
  {
    const coupling::GrainProperties d;
    prm.enter_subsection("Grains");
    prm.declare_entry("Diameter",
                      str(d.diameter),
                      positive,
                      "Mean grain diameter d [m].");
    prm.declare_entry("Density",
                      str(d.density),
                      positive,
                      "Grain density rho_s [kg/m^3].");
    prm.declare_entry(
      "Adhesion force",
      str(d.adhesion_force),
      Patterns::Double(0),
      "Grain adhesion force fc (2D calibration: force per unit length, "
      "N/m); the local adhesion index is eta = fc/(p d). 0: no adhesion, and "
      "the cohesive terms are not evaluated.");
    prm.leave_subsection();
  }

  void
  GrainParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Grains");
    grains.diameter       = prm.get_double("Diameter");
    grains.density        = prm.get_double("Density");
    grains.adhesion_force = prm.get_double("Adhesion force");
    prm.leave_subsection();
  }

  void
  RheologyChoice::declare_parameters(ParameterHandler &prm)
  {
    const coupling::RheologyCoefficients d;
    prm.enter_subsection("Rheology");
    std::string doc = "The constitutive law, by registered name:";
    for (const auto &name : coupling::rheology_names())
      doc += " '" + name + "': " + coupling::rheology_description(name) + ";";
    prm.declare_entry("Model",
                      "cohesive mu(I)",
                      Patterns::Selection(coupling::rheology_name_list()),
                      doc);
    prm.declare_entry("mu1", str(d.mu1), Patterns::Double(0, 1), "eq. 6");
    prm.declare_entry(
      "mu2",
      str(d.mu2),
      Patterns::Double(0, 1),
      "eq. 6; must exceed mu1 and stay below 1 (it is sin(phi')).");
    prm.declare_entry("I0", str(d.I0), positive, "eq. 6");
    prm.declare_entry(
      "Cohesion",
      str(d.cohesion),
      Patterns::Double(0),
      "c [Pa] of the 'constant cohesion' law (tau = mu p + c).");
    prm.declare_entry("k0",
                      str(d.k0),
                      Patterns::Double(0),
                      "eq. 8: c/(p eta) at I -> 0.");
    prm.declare_entry("beta", str(d.beta), Patterns::Double(0), "eq. 8");
    prm.declare_entry("alpha", str(d.alpha), Patterns::Double(0), "eq. 7");
    prm.declare_entry("Max cohesive inertial number",
                      str(d.max_cohesive_inertial_number),
                      Patterns::Double(0.5, 1),
                      "Ic is clamped to this value (< 1): eq. 8 diverges at "
                      "Ic = 1. Clamped points are counted in the summary.");
    prm.declare_entry(
      "Table file",
      "",
      Patterns::Anything(),
      "Model = DEM table or DEM table fit: the cohflow rheology table (HDF5, "
      "docs/rheology_table.md), relative to the working "
      "directory.");
    prm.declare_entry(
      "Out of range",
      coupling::to_string(coupling::TableLawSettings().out_of_range),
      Patterns::Selection("error|clamp|closed form"),
      "Model = DEM table, a query outside the table's I or eta range: "
      "error (stop, naming the query), clamp (the value at the nearest "
      "covered point, dtau/dI = 0 beyond the I range), closed form (the "
      "table's fitted cohesive mu(I) law). Every such query is counted in "
      "the summary. The I = 0 yield stress and a free surface (eta -> "
      "infinity) are always outside: error suits checks, not flows.");
    prm.leave_subsection();
  }

  void
  RheologyChoice::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Rheology");
    model                 = prm.get("Model");
    coefficients.mu1      = prm.get_double("mu1");
    coefficients.mu2      = prm.get_double("mu2");
    coefficients.I0       = prm.get_double("I0");
    coefficients.cohesion = prm.get_double("Cohesion");
    coefficients.k0       = prm.get_double("k0");
    coefficients.beta     = prm.get_double("beta");
    coefficients.alpha    = prm.get_double("alpha");
    coefficients.max_cohesive_inertial_number =
      prm.get_double("Max cohesive inertial number");
    table.file = prm.get("Table file");
    table.out_of_range =
      coupling::out_of_range_policy_from_name(prm.get("Out of range"));
    table.unrecorded_material = table_material;
    prm.leave_subsection();
    if (coefficients.mu2 <= coefficients.mu1)
      throw ParameterError({"Rheology"},
                           "mu2",
                           "mu2 = " + str(coefficients.mu2) +
                             " must exceed mu1 = " + str(coefficients.mu1));
    if (coefficients.max_cohesive_inertial_number >= 1)
      throw ParameterError({"Rheology"},
                           "Max cohesive inertial number",
                           "must be < 1 (eq. 8 diverges at Ic = 1)");
  }

  void
  DiscretizationParameters::declare_parameters(ParameterHandler &prm)
  {
    const continuum::Discretization d;
    prm.enter_subsection("Discretization");
    prm.declare_entry("Degree",
                      std::to_string(d.degree),
                      Patterns::Integer(1, 4),
                      "Polynomial degree of the Q_k elements.");
    prm.declare_entry("Coarse cells",
                      std::to_string(d.coarse_cells),
                      Patterns::Integer(1, 4096),
                      "Cells across the profile direction before refinement.");
    prm.declare_entry("Global refinements",
                      std::to_string(d.global_refinements),
                      Patterns::Integer(0, 12),
                      "");
    prm.declare_entry("Periodic strip",
                      d.periodic_strip ? "true" : "false",
                      Patterns::Bool(),
                      "Inclined plane and vertical chute: periodic sides "
                      "(two columns of cells) instead of zero-flux sides; the "
                      "same 1D solution either way.");
    prm.declare_entry(
      "Adaptive cycles",
      std::to_string(d.adaptive_cycles),
      Patterns::Integer(0, 20),
      "Kelly-indicator refinement cycles after the first solve.");
    prm.declare_entry("Refine fraction",
                      str(d.refine_fraction),
                      Patterns::Double(0, 1),
                      "");
    prm.declare_entry(
      "Grading",
      str(d.grading),
      Patterns::Double(1, 4),
      "Inclined channel: cells graded toward the side walls and the free "
      "surface, whose corners limit the flux's convergence; the cell size "
      "near them goes as (distance)^grading at every refinement. 1: "
      "uniform.");
    prm.declare_entry("Coarsen fraction",
                      str(d.coarsen_fraction),
                      Patterns::Double(0, 1),
                      "");
    prm.leave_subsection();
  }

  void
  DiscretizationParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Discretization");
    discretization.degree             = prm.get_integer("Degree");
    discretization.coarse_cells       = prm.get_integer("Coarse cells");
    discretization.global_refinements = prm.get_integer("Global refinements");
    discretization.adaptive_cycles    = prm.get_integer("Adaptive cycles");
    discretization.periodic_strip     = prm.get_bool("Periodic strip");
    discretization.refine_fraction    = prm.get_double("Refine fraction");
    discretization.coarsen_fraction   = prm.get_double("Coarsen fraction");
    discretization.grading            = prm.get_double("Grading");
    prm.leave_subsection();
    if (discretization.refine_fraction + discretization.coarsen_fraction > 1)
      throw ParameterError({"Discretization"},
                           "Coarsen fraction",
                           "refine + coarsen fractions must not exceed 1");
  }

  namespace
  {
    /// The (s, u) columns of a flow's profile.csv, s ascending; every
    /// problem is a ParameterError naming the file and its line.
    std::vector<std::pair<double, double>>
    read_initial_profile(const std::string &file)
    {
      const auto refuse = [&](const std::string &what) {
        return ParameterError({"Nonlinear solver"},
                              "Initial guess",
                              "'" + file + "': " + what);
      };
      std::ifstream in(file);
      if (!in)
        throw refuse("cannot be read");
      std::string header;
      std::getline(in, header);
      std::vector<std::string> columns;
      for (std::stringstream h(header); std::getline(h, header, ',');)
        columns.push_back(header);
      const auto u = std::find(columns.begin(), columns.end(), "u");
      if (columns.empty() || (columns[0] != "z" && columns[0] != "x") ||
          u == columns.end())
        throw refuse("line 1: not a profile.csv of cohflow flow (its "
                     "columns start with z or x and include u)");
      const std::size_t                      u_column = u - columns.begin();
      std::vector<std::pair<double, double>> profile;
      std::string                            line;
      for (unsigned int number = 2; std::getline(in, line); ++number)
        {
          std::vector<double> values;
          std::stringstream   row(line);
          for (std::string cell; std::getline(row, cell, ',');)
            {
              char  *end   = nullptr;
              double value = std::strtod(cell.c_str(), &end);
              if (cell.empty() || *end != '\0' || !std::isfinite(value))
                throw refuse("line " + std::to_string(number) + ": '" + cell +
                             "' is not a finite number");
              values.push_back(value);
            }
          if (values.size() <= u_column)
            throw refuse("line " + std::to_string(number) + ": no u value");
          if (!profile.empty() && !(values[0] > profile.back().first))
            throw refuse("line " + std::to_string(number) + ": " + columns[0] +
                         " does not increase");
          profile.emplace_back(values[0], values[u_column]);
        }
      if (profile.size() < 2)
        throw refuse("fewer than two profile points");
      return profile;
    }
  } // namespace

  void
  NonlinearSolverParameters::declare_parameters(ParameterHandler &prm)
  {
    const continuum::NonlinearSolverSettings d;
    prm.enter_subsection("Nonlinear solver");
    prm.declare_entry("Regularization",
                      str(d.regularization),
                      positive,
                      "epsilon [1/s] in gammadot_reg = sqrt(gammadot^2 + "
                      "epsilon^2); eta_eff = tau(gammadot_reg)/gammadot_reg.");
    prm.declare_entry(
      "Accuracy",
      str(d.accuracy),
      Patterns::Double(0, 0.1),
      "> 0: a target for the relative L2 error the regularization alone "
      "makes. On the plane and in the chute epsilon is lowered from "
      "Regularization by factors of 10 (at most 6) until that error is at "
      "most half the target (the summary says the epsilon it chose, or that "
      "the target is out of reach); the channel's estimate is checked after "
      "the solve. 0: epsilon is Regularization.");
    prm.declare_entry("Continuation steps",
                      std::to_string(d.continuation_steps),
                      Patterns::Integer(0, 10),
                      "Solve first with epsilon * factor^k, k = steps..0.");
    prm.declare_entry("Continuation factor",
                      str(d.continuation_factor),
                      Patterns::Double(1, 1000),
                      "");
    prm.declare_entry("Pressure floor",
                      str(d.pressure_floor),
                      Patterns::Double(1e-14, 0.1),
                      "p is clamped to this fraction of the largest pressure "
                      "(p -> 0 at a free surface).");
    prm.declare_entry("Picard iterations",
                      std::to_string(d.picard_iterations),
                      Patterns::Integer(0, 100),
                      "Before Newton, first stage only.");
    prm.declare_entry("Max Newton iterations",
                      std::to_string(d.max_newton_iterations),
                      Patterns::Integer(1, 500),
                      "Per stage.");
    prm.declare_entry("Tolerance",
                      str(d.tolerance),
                      Patterns::Double(1e-14, 1e-2),
                      "On ||R|| / ||F||.");
    prm.declare_entry("Linear tolerance",
                      str(d.linear_tolerance),
                      Patterns::Double(1e-14, 1e-1),
                      "Relative, CG + AMG.");
    prm.declare_entry(
      "Linear solver",
      "automatic",
      Patterns::Selection("automatic|AMG CG|direct"),
      "How each linearized system is solved: AMG-preconditioned CG, or a "
      "sparse direct factorization (Trilinos Amesos KLU). automatic: direct "
      "on the plane's and the chute's strips (a banded matrix, O(N) per "
      "solve), AMG CG on the channel's cross-section.");
    prm.declare_entry(
      "Initial guess",
      "",
      Patterns::Anything(),
      "Empty: the solve starts from u = 0. Else the profile.csv of an "
      "earlier plane or chute run (its first column, z or x, and its u "
      "column), which must span this scene's profile: the solve starts from "
      "it, interpolated linearly, on the final mesh (the coarser meshes "
      "that would make a start otherwise are skipped).");
    prm.declare_entry("Tangent safety",
                      str(d.tangent_safety),
                      Patterns::Double(1e-12, 1),
                      "The Newton tangent keeps at least this fraction of "
                      "eta_eff (positive-definite safeguard).");
    prm.leave_subsection();
  }

  void
  NonlinearSolverParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Nonlinear solver");
    solver.regularization        = prm.get_double("Regularization");
    solver.accuracy              = prm.get_double("Accuracy");
    solver.continuation_steps    = prm.get_integer("Continuation steps");
    solver.continuation_factor   = prm.get_double("Continuation factor");
    solver.pressure_floor        = prm.get_double("Pressure floor");
    solver.picard_iterations     = prm.get_integer("Picard iterations");
    solver.max_newton_iterations = prm.get_integer("Max Newton iterations");
    solver.tolerance             = prm.get_double("Tolerance");
    solver.linear_tolerance      = prm.get_double("Linear tolerance");
    solver.tangent_safety        = prm.get_double("Tangent safety");
    if (const std::string guess = prm.get("Initial guess"); !guess.empty())
      solver.initial_profile = read_initial_profile(guess);
    const std::string linear = prm.get("Linear solver");
    solver.linear_solver =
      linear == "direct" ? continuum::LinearSolver::direct :
      linear == "AMG CG" ? continuum::LinearSolver::amg_cg :
                           continuum::LinearSolver::automatic;
    prm.leave_subsection();
  }

  void
  FlowParameters::declare_parameters(ParameterHandler &prm)
  {
    SceneParameters::declare_parameters(prm);
    GrainParameters::declare_parameters(prm);
    RheologyChoice::declare_parameters(prm);
    DiscretizationParameters::declare_parameters(prm);
    NonlinearSolverParameters::declare_parameters(prm);
    OnTheFlyParameters::declare_parameters(prm);
  }

  void
  FlowParameters::parse_parameters(ParameterHandler &prm)
  {
    scene.parse_parameters(prm);
    grains.parse_parameters(prm);
    rheology.parse_parameters(prm);
    discretization.parse_parameters(prm);
    nonlinear.parse_parameters(prm);
    on_the_fly.parse_parameters(prm);

    refuse_ignored_adhesion();
    refuse_initial_guess_off_the_profile();
    law = build_law();
    refuse_what_cannot_flow();
    refuse_meshes_beyond_memory();
  }

  namespace
  {
    /// Bytes of the machines the run's ranks are on: this host's physical
    /// memory times the number of hosts (ranks over ranks on this host, as
    /// Open MPI or MPICH tell it; all on this host when neither does).
    double
    memory_of_the_ranks_hosts()
    {
      const double host =
        double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
      const double ranks =
        dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
      for (const char *name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"})
        if (const char *here = std::getenv(name); here && std::atoi(here) > 0)
          return host * std::max(1.0, ranks / std::atoi(here));
      return host;
    }
  } // namespace

  // Global refinements = 12 is in the Pattern, and ran silently until
  // std::bad_alloc: the mesh's memory is estimated from the coarse cells,
  // the refinements (each 4 times the cells, 2 on a strip) and the adaptive
  // cycles (each at most 1 + 3 x Refine fraction times), and a run that cannot
  // fit into the machines' memory is refused before anything is written.
  void
  FlowParameters::refuse_meshes_beyond_memory() const
  {
    const auto &d = discretization.discretization;
    const auto  domain =
      continuum::create_scene(scene.geometry, grains.grains)->domain(d);
    const double per_refinement = domain.refine_rows_only ? 2 : 4;
    const double cells          = double(domain.cells_x) * domain.cells_s *
                         std::pow(per_refinement, d.global_refinements) *
                         std::pow(1 + 3 * d.refine_fraction, d.adaptive_cycles);
    const double dofs = cells * d.degree * d.degree;
    // Measured with `cohflow flow` (inclined channel, Q2, one rank): 335 MB
    // at 1.3e5 DoFs and 787 MB at 5.3e5, i.e. 1.15 kB per DoF above 180 MB.
    // The matrix row of a DoF of Q_k couples (2k+1)^2 DoFs (25 for Q2).
    const double per_dof =
      1200 * std::max(1.0, (2. * d.degree + 1) * (2 * d.degree + 1) / 25);
    const double bytes     = 200e6 + per_dof * dofs;
    const double available = memory_of_the_ranks_hosts();
    if (bytes <= available)
      return;
    std::ostringstream what;
    what.precision(3);
    what << "the mesh would have about " << cells << " cells and " << dofs
         << " DoFs (Q" << d.degree << "), about " << bytes / 1e9
         << " GB of memory, more than the " << available / 1e9
         << " GB of the machines the run is on; use fewer global refinements "
            "(or coarse cells, or adaptive cycles)";
    throw ParameterError({"Discretization"}, "Global refinements", what.str());
  }

  // The laws without an adhesion index (mu(I); constant cohesion, whose c
  // is the Cohesion entry) never read fc: a nonzero Adhesion force would be
  // ignored without a word, and the run would not be the cohesive flow the
  // file describes.
  void
  FlowParameters::refuse_ignored_adhesion() const
  {
    const std::string &model = rheology.model;
    if (!(grains.grains.adhesion_force > 0) ||
        (model != "mu(I)" && model != "constant cohesion"))
      return;
    throw ParameterError(
      {"Rheology"},
      "Model",
      "Model = " + model +
        " does not use the grains' adhesion force, but Grains/Adhesion "
        "force = " +
        str(grains.grains.adhesion_force) +
        " N/m is set: use a cohesive model (cohesive mu(I), DEM table fit, "
        "DEM table) or set Grains/Adhesion force = 0" +
        (model == "constant cohesion" ?
           " (this law's cohesion is Rheology/Cohesion)" :
           ""));
  }

  // A guess is a 1D profile: a strip's, spanning this scene's (a profile of
  // another depth or width would start the solve from a foreign flow).
  void
  FlowParameters::refuse_initial_guess_off_the_profile() const
  {
    const auto &profile = nonlinear.solver.initial_profile;
    if (profile.empty())
      return;
    const auto domain = continuum::create_scene(scene.geometry, grains.grains)
                          ->domain(discretization.discretization);
    if (!domain.refine_rows_only)
      throw ParameterError({"Nonlinear solver"},
                           "Initial guess",
                           "a guess is a plane's or a chute's profile: the " +
                             scene.geometry.scene +
                             "'s profile.csv holds its centre line only");
    const double span = domain.s_max - domain.s_min;
    if (std::abs(profile.front().first - domain.s_min) > 1e-6 * span ||
        std::abs(profile.back().first - domain.s_max) > 1e-6 * span)
      throw ParameterError({"Nonlinear solver"},
                           "Initial guess",
                           "the profile spans [" + str(profile.front().first) +
                             ", " + str(profile.back().first) +
                             "], this scene's profile [" + str(domain.s_min) +
                             ", " + str(domain.s_max) + "] m");
  }

  // The law's values are checked first: the scene's check needs the law.
  std::shared_ptr<const coupling::Rheology>
  FlowParameters::build_law() const
  {
    try
      {
        coupling::validate(grains.grains, rheology.coefficients);
      }
    catch (const std::invalid_argument &e)
      {
        throw ParameterError({"Rheology"}, "Model", e.what());
      }
    try
      {
        return coupling::create_rheology(rheology.model, rheology_parameters());
      }
    catch (const coupling::TableError &e)
      {
        throw ParameterError({"Rheology"}, "Table file", e.what());
      }
  }

  // A steady flow is asked for: refuse what cannot have one, with the mu(I)
  // part of the law (a table's fitted one; none for a table without fits).
  void
  FlowParameters::refuse_what_cannot_flow() const
  {
    if (const auto *t =
          dynamic_cast<const coupling::TabulatedRheology *>(law.get());
        t && !t->has_fitted_law())
      return;
    const auto flow = continuum::create_scene(scene.geometry, grains.grains);
    if (const auto refusal = flow->refuse_steady_flow(law->coefficients()))
      throw ParameterError({"Scene"}, refusal->parameter, refusal->message);
  }

  continuum::FlowProblem
  FlowParameters::problem() const
  {
    return {scene.geometry, discretization.discretization, nonlinear.solver};
  }

  coupling::RheologyParameters
  FlowParameters::rheology_parameters() const
  {
    return {grains.grains, rheology.coefficients, rheology.table};
  }
} // namespace cohflow::apps
