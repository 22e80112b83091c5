#include "dem_flow_parameters.h"

#include <sstream>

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
      out.precision(10);
      out << x;
      return out.str();
    }
  } // namespace

  void
  FlowSceneParameters::declare_parameters(ParameterHandler &prm, bool loading)
  {
    const dem::GravityFlowParameters d;
    prm.enter_subsection("Scene");
    if (loading)
      declare_loading(prm);
    prm.declare_entry("Base roughness",
                      str(d.base_roughness),
                      Patterns::Double(0, 100),
                      "Inclined plane: after settling, grains centred less "
                      "than this (in d) above the flat base are frozen into "
                      "it, a random rough base of the flow's own grains; "
                      "z = 0 is that level. 0: the flat base of mean-size "
                      "disks only (the layer slips on it).");
    prm.declare_entry("Top wall mass",
                      str(d.top_wall_mass),
                      positive,
                      "Vertical chute: the top wall's mass in rho L d.");
    prm.declare_entry(
      "Initial shear rate",
      str(d.initial_shear_rate),
      Patterns::Double(0, 10),
      "0: the flow starts from the settled packing at rest. > 0: the grains "
      "start sheared at this rate (1/t0) along the flow, u = rate z above "
      "the base (plane) or rate min(z, gap - z) (chute): a flowing start, "
      "to see whether a layer that flows keeps flowing where one at rest "
      "does not start.");
    prm.leave_subsection();
  }

  void
  FlowSceneParameters::declare_loading(ParameterHandler &prm)
  {
    const dem::GravityFlowParameters d;
    prm.declare_entry(
      "Scene",
      dem::name_of(d.geometry),
      Patterns::Selection(dem::names_of<dem::GravityFlowGeometry>("|")),
      "inclined plane: a layer on a rough fixed base, free surface, "
      "gravity at the Angle; vertical chute: two rough walls, gravity along "
      "them, the top wall pressed by the Confining stress.");
    prm.declare_entry("Angle",
                      str(d.angle),
                      Patterns::Double(0.01, 89.99),
                      "Inclined plane: slope theta in degrees.");
    prm.declare_entry("Confining stress",
                      str(d.confining_stress),
                      positive,
                      "Vertical chute: sigma_c on the top wall, in rho g d.");
    prm.declare_entry(
      "Bond number",
      str(d.bond_number),
      Patterns::Double(0, 1e6),
      "Bo = f_c / (rho g d^2) for two disks of the mean diameter (f_c = 2 "
      "Bo sqrt(Ri Rj)); the continuum's Grains/Adhesion force is Bo rho g "
      "d^2, and the local eta = f_c / (p d) grows towards a free surface. "
      "0 switches adhesion off.");
  }

  void
  FlowSceneParameters::parse_parameters(ParameterHandler           &prm,
                                        dem::GravityFlowParameters &cell)
  {
    prm.enter_subsection("Scene");
    cell.geometry =
      dem::value_named<dem::GravityFlowGeometry>(prm.get("Scene"));
    cell.angle              = prm.get_double("Angle");
    cell.confining_stress   = prm.get_double("Confining stress");
    cell.top_wall_mass      = prm.get_double("Top wall mass");
    cell.base_roughness     = prm.get_double("Base roughness");
    cell.initial_shear_rate = prm.get_double("Initial shear rate");
    cell.bond_number        = prm.get_double("Bond number");
    prm.leave_subsection();
  }

  void
  SettlingParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::GravityFlowParameters d;
    prm.enter_subsection("Settling");
    prm.declare_entry("Time step",
                      str(d.settling_time_step),
                      Patterns::Double(1e-7, 0.1),
                      "h in t0 while the sample settles.");
    prm.declare_entry("Tolerance",
                      str(d.settling_tolerance),
                      Patterns::Double(1e-12, 0.1),
                      "NLGS tolerance while settling.");
    prm.declare_entry("Max sweeps",
                      std::to_string(d.settling_max_sweeps),
                      Patterns::Integer(1),
                      "NLGS budget per settling step.");
    prm.declare_entry("Max speed",
                      str(d.settling_max_speed),
                      positive,
                      "Cap on the grains' (plane) or the top wall's (chute) "
                      "falling speed, in sqrt(g d): a preparation device.");
    prm.declare_entry("Calm speed",
                      str(d.settling_speed),
                      positive,
                      "Settled when the fastest grain (plane) or the top "
                      "wall (chute) has been slower than this for one t0 ...");
    prm.declare_entry("Max time",
                      str(d.settling_max_time),
                      positive,
                      "... or after this time (t0).");
    prm.leave_subsection();
  }

  void
  SettlingParameters::parse_parameters(ParameterHandler           &prm,
                                       dem::GravityFlowParameters &cell)
  {
    prm.enter_subsection("Settling");
    cell.settling_time_step  = prm.get_double("Time step");
    cell.settling_tolerance  = prm.get_double("Tolerance");
    cell.settling_max_sweeps = prm.get_integer("Max sweeps");
    cell.settling_max_speed  = prm.get_double("Max speed");
    cell.settling_speed      = prm.get_double("Calm speed");
    cell.settling_max_time   = prm.get_double("Max time");
    prm.leave_subsection();
    if (cell.settling_max_speed <= cell.settling_speed)
      throw ParameterError({"Settling"},
                           "Max speed",
                           "must exceed the Calm speed (" +
                             str(cell.settling_speed) + ")");
  }

  void
  FlowRunParameters::declare_parameters(ParameterHandler &prm)
  {
    const coupling::GravityFlowRunSettings d;
    prm.enter_subsection("Run");
    prm.declare_entry("Record interval",
                      str(d.record_interval),
                      positive,
                      "t0 between two records (mean velocity, kinetic "
                      "energy) and two coarse-grained snapshots.");
    prm.declare_entry("Steady window",
                      str(d.steady_window),
                      positive,
                      "Steady when the means of the mean velocity and of "
                      "the kinetic energy over the last two windows of this "
                      "length (t0) differ by less than the Steady tolerance "
                      "of the later one.");
    prm.declare_entry("Steady tolerance",
                      str(d.steady_tolerance),
                      Patterns::Double(1e-6, 1),
                      "Relative tolerance of the steady-state rule.");
    prm.declare_entry("Averaging time",
                      str(d.averaging_time),
                      positive,
                      "t0 of time averaging once steady.");
    prm.declare_entry("Maximum flow time",
                      str(d.max_flow_time),
                      positive,
                      "Not steady by then (t0): the run stops and says so.");
    prm.declare_entry("Checkpoint interval",
                      str(d.checkpoint_interval),
                      Patterns::Double(0),
                      "t0 between two checkpoints (--resume continues from "
                      "the last one); 0: none.");
    prm.leave_subsection();
  }

  void
  FlowRunParameters::parse_parameters(ParameterHandler                 &prm,
                                      coupling::GravityFlowRunSettings &run)
  {
    prm.enter_subsection("Run");
    run.record_interval     = prm.get_double("Record interval");
    run.steady_window       = prm.get_double("Steady window");
    run.steady_tolerance    = prm.get_double("Steady tolerance");
    run.averaging_time      = prm.get_double("Averaging time");
    run.max_flow_time       = prm.get_double("Maximum flow time");
    run.checkpoint_interval = prm.get_double("Checkpoint interval");
    prm.leave_subsection();
    if (run.steady_window < 2 * run.record_interval)
      throw ParameterError({"Run"},
                           "Steady window",
                           "must hold at least two records (Record interval " +
                             str(run.record_interval) + ")");
    if (run.max_flow_time < 2 * run.steady_window)
      throw ParameterError({"Run"},
                           "Maximum flow time",
                           "must hold two Steady windows (" +
                             str(2 * run.steady_window) + " t0)");
    if (run.averaging_time < run.record_interval)
      throw ParameterError({"Run"},
                           "Averaging time",
                           "must hold at least one record");
  }

  void
  CoarseGrainingParameters::declare_parameters(ParameterHandler &prm)
  {
    const coupling::GravityFlowRunSettings d;
    prm.enter_subsection("Coarse graining");
    prm.declare_entry(
      "Kernel",
      dem::name_of(d.coarse_graining.kernel),
      Patterns::Selection(dem::names_of<coupling::CoarseGrainingKernel>("|")),
      "The 1D kernel of the profiles across the flow (docs/coarse_graining.md).");
    prm.declare_entry("Width",
                      str(d.coarse_graining.width),
                      positive,
                      "Gaussian: standard deviation; Lucy: support radius; "
                      "in d.");
    prm.declare_entry("Point spacing",
                      str(d.point_spacing),
                      positive,
                      "Distance between two profile points, in d.");
    prm.declare_entry("Snapshots per block",
                      std::to_string(d.coarse_graining.snapshots_per_block),
                      Patterns::Integer(1),
                      "Records per block of the blocked time series that "
                      "gives each point's standard error; a block should be "
                      "longer than the flow's correlation time.");
    prm.leave_subsection();
  }

  void
  CoarseGrainingParameters::parse_parameters(
    ParameterHandler                 &prm,
    coupling::GravityFlowRunSettings &run)
  {
    prm.enter_subsection("Coarse graining");
    run.coarse_graining.kernel =
      dem::value_named<coupling::CoarseGrainingKernel>(prm.get("Kernel"));
    run.coarse_graining.width = prm.get_double("Width");
    run.point_spacing         = prm.get_double("Point spacing");
    run.coarse_graining.snapshots_per_block =
      prm.get_integer("Snapshots per block");
    prm.leave_subsection();
  }

  void
  FlowOutputParameters::declare_parameters(ParameterHandler &prm)
  {
    const FlowOutputParameters d;
    prm.enter_subsection("Output");
    prm.declare_entry("Snapshot interval",
                      str(d.snapshot_interval),
                      Patterns::Double(0),
                      "t0 between two VTU/VTP snapshots (particles, contact "
                      "network) for ParaView; 0: none.");
    prm.declare_entry("Picture",
                      "true",
                      Patterns::Bool(),
                      "Draw the final packing's force network "
                      "(force_network.png) and the velocity profile "
                      "(velocity_profile.png), with gnuplot.");
    prm.declare_entry("Picture width",
                      "1600",
                      Patterns::Integer(100, 10000),
                      "Width of the picture in pixels.");
    prm.leave_subsection();
  }

  void
  FlowOutputParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    snapshot_interval            = prm.get_double("Snapshot interval");
    picture                      = prm.get_bool("Picture");
    picture_options.width_pixels = prm.get_integer("Picture width");
    prm.leave_subsection();
  }

  void
  DemFlowParameters::declare_parameters(ParameterHandler &prm, bool loading)
  {
    FlowSceneParameters::declare_parameters(prm, loading);
    SampleParameters::declare_parameters<dem::GravityFlowParameters>(prm);
    NumericsParameters::declare_parameters(prm);
    SettlingParameters::declare_parameters(prm);
    FlowRunParameters::declare_parameters(prm);
    CoarseGrainingParameters::declare_parameters(prm);
    FlowOutputParameters::declare_parameters(prm);
  }

  void
  DemFlowParameters::parse_parameters(ParameterHandler &prm)
  {
    FlowSceneParameters::parse_parameters(prm, cell);
    sample.parse_parameters(prm, cell);
    NumericsParameters::parse_parameters(prm, cell);
    SettlingParameters::parse_parameters(prm, cell);
    FlowRunParameters::parse_parameters(prm, run);
    CoarseGrainingParameters::parse_parameters(prm, run);
    output.parse_parameters(prm);
    try
      {
        cell.validate(); // the engine's own checks, as a safety net
        run.validate();
      }
    catch (const std::invalid_argument &e)
      {
        throw ParameterError({}, "", e.what());
      }
  }
} // namespace cohflow::apps
