#include "shear_parameters.h"

#include <dem/size_distribution.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "parameter_file.h"

namespace cohflow::apps
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  namespace
  {
    constexpr double pi = 3.14159265358979323846;


    std::string
    str(double x)
    {
      std::ostringstream out;
      out.precision(10);
      out << x;
      return out.str();
    }

    std::string
    str(bool b)
    {
      return b ? "true" : "false";
    }

    void
    declare_cell_shape(ParameterHandler &prm, const dem::ShearCellParameters &d)
    {
      prm.declare_entry("Width over height",
                        str(d.width_over_height),
                        Patterns::Double(0.05, 20),
                        "Aspect ratio of the dense cell (periodic width / gap "
                        "height).");
    }

    void
    declare_cell_shape(ParameterHandler                 &prm,
                       const dem::GravityFlowParameters &d)
    {
      prm.declare_entry("Width",
                        str(d.width),
                        Patterns::Double(3, 1e5),
                        "Periodic length of the flow in mean diameters.");
    }

    /// Total disk area of the sample in mean diameters squared.
    template <typename Cell>
    double
    sample_area(const Cell &cell)
    {
      // Unit-mean diameters: <d^2> / <d>^2 of the sample's law.
      const dem::SizeDistribution psd{1.0, cell.size_ratio, cell.size_law};
      const double                mean_d2 = psd.mean_square_diameter() /
                             (psd.mean_diameter() * psd.mean_diameter());
      return cell.n_particles * 0.25 * pi * mean_d2;
    }

    /// Periodic width of the cell in mean diameters: the dense cell's is
    /// estimated from Np, the size distribution and its aspect ratio at a
    /// packing fraction of 0.8 (as the cell sizes its width).
    double
    periodic_width(const dem::ShearCellParameters &cell)
    {
      return std::sqrt(sample_area(cell) / 0.8 * cell.width_over_height);
    }

    double
    periodic_width(const dem::GravityFlowParameters &cell)
    {
      return cell.width;
    }

    /// Contact detection bins the disks by d_max, so a bin holds up to
    /// (d_max/d_min)^2 of the smallest ones: at 1000 that is the largest
    /// sample the Pattern admits (10^6 disks) in one bin and the search is
    /// quadratic; beyond, the smallest gaps also near the round-off of the
    /// largest disks' coordinates. The paper uses 10.
    constexpr double max_size_ratio = 1000;

    /// The largest disk must not reach its own periodic image: d_max < W.
    template <typename Cell>
    void
    refuse_disks_wider_than_the_cell(const Cell &cell)
    {
      const dem::SizeDistribution psd{1.0, cell.size_ratio, cell.size_law};
      const double largest = cell.size_ratio / psd.mean_diameter();
      const double width   = periodic_width(cell);
      if (largest >= width)
        throw ParameterError(
          {"Sample"},
          "Maximum diameter",
          "the largest disk (d_max = " + str(largest) +
            " mean diameters at d_max/d_min = " + str(cell.size_ratio) +
            ") reaches across the cell's periodic width (" + str(width) +
            " mean diameters): it would touch its own periodic image; use a "
            "smaller d_max/d_min, or more particles or a wider cell");
    }

    void
    parse_cell_shape(ParameterHandler &prm, dem::ShearCellParameters &cell)
    {
      cell.width_over_height = prm.get_double("Width over height");
    }

    void
    parse_cell_shape(ParameterHandler &prm, dem::GravityFlowParameters &cell)
    {
      cell.width = prm.get_double("Width");
    }
  } // namespace

  template <typename Cell>
  void
  SampleParameters::declare_parameters(ParameterHandler &prm)
  {
    const Cell d;
    prm.enter_subsection("Sample");
    prm.declare_entry("Number of particles",
                      std::to_string(d.n_particles),
                      Patterns::Integer(10, 1000000),
                      "Np: free disks between the walls (the paper: 8000).");
    prm.declare_entry("Minimum diameter",
                      "1",
                      positive,
                      "d_min. Diameters lie in [d_min, d_max] (see Size "
                      "distribution); the sample is rescaled so that its "
                      "number-mean diameter is the unit of length, so only "
                      "d_max/d_min matters (the paper: 10).");
    prm.declare_entry("Maximum diameter", "10", positive, "d_max >= d_min.");
    prm.declare_entry(
      "Size distribution",
      dem::name_of(d.size_law),
      Patterns::Selection(dem::names_of<dem::SizeDistribution::Law>("|")),
      "The two readings of the paper's 'uniform distribution of particle "
      "volumes': 'uniform area' draws each disk's area uniformly (most "
      "disks large, <d> = 6.7 d_min at d_max = 10 d_min); 'uniform area "
      "fraction' gives every diameter interval the same total area "
      "(number density ~ d^-2, most disks small, <d> = 2.6 d_min).");
    prm.declare_entry("Friction coefficient",
                      str(d.friction),
                      Patterns::Double(0, 10),
                      "mu_s between all disks, wall disks included.");
    prm.declare_entry("Seed",
                      std::to_string(d.seed),
                      Patterns::Integer(0),
                      "Seed of the random generation of the sample.");
    declare_cell_shape(prm, d);
    prm.declare_entry("Initial packing fraction",
                      str(d.initial_packing_fraction),
                      Patterns::Double(0.05, 0.6),
                      "Packing fraction of the random loose sample before "
                      "compaction.");
    prm.leave_subsection();
  }

  template <typename Cell>
  void
  SampleParameters::parse_parameters(ParameterHandler &prm, Cell &cell)
  {
    prm.enter_subsection("Sample");
    cell.n_particles = prm.get_integer("Number of particles");
    d_min            = prm.get_double("Minimum diameter");
    d_max            = prm.get_double("Maximum diameter");
    cell.friction    = prm.get_double("Friction coefficient");
    cell.seed        = prm.get_integer("Seed");
    cell.size_law    = dem::value_named<dem::SizeDistribution::Law>(
      prm.get("Size distribution"));
    parse_cell_shape(prm, cell);
    cell.initial_packing_fraction = prm.get_double("Initial packing fraction");
    prm.leave_subsection();
    if (d_max < d_min)
      throw ParameterError({"Sample"},
                           "Maximum diameter",
                           "d_max = " + str(d_max) +
                             " is smaller than d_min = " + str(d_min) +
                             "; d_max >= d_min is required");
    if (!(d_max / d_min <= max_size_ratio))
      throw ParameterError({"Sample"},
                           "Maximum diameter",
                           "d_max/d_min = " + str(d_max / d_min) +
                             " is above " + str(max_size_ratio) +
                             ": the contact search bins by d_max and would "
                             "hold up to (d_max/d_min)^2 of the smallest "
                             "disks in one bin (the paper: 10)");
    cell.size_ratio = d_max / d_min;
    refuse_disks_wider_than_the_cell(cell);
  }

  template void
  SampleParameters::declare_parameters<dem::ShearCellParameters>(
    ParameterHandler &);
  template void
  SampleParameters::declare_parameters<dem::GravityFlowParameters>(
    ParameterHandler &);
  template void
  SampleParameters::parse_parameters(ParameterHandler &,
                                     dem::ShearCellParameters &);
  template void
  SampleParameters::parse_parameters(ParameterHandler &,
                                     dem::GravityFlowParameters &);

  void
  LoadingParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::ShearCellParameters d;
    prm.enter_subsection("Loading");
    prm.declare_entry("Inertial number",
                      str(d.inertial_number),
                      Patterns::Double(1e-5, 1),
                      "Target I = gamma_dot d sqrt(rho/sigma_n): the top "
                      "wall moves at v_x = I H (H the gap after compaction). "
                      "The measured I (from the velocity profile) is lower "
                      "when the walls slip.");
    prm.declare_entry("Adhesion index",
                      str(d.adhesion_index),
                      Patterns::Double(0, 1000),
                      "eta = f_c / (sigma_n d) for two disks of the mean "
                      "diameter; f_c = 2 pi chi sqrt(Ri Rj). 0 switches "
                      "adhesion off (the cohesive branch is not built). The "
                      "paper saw shear bands above 20.");
    prm.declare_entry("Top wall mass",
                      str(d.top_wall_mass),
                      positive,
                      "Mass of the top wall in units of rho L d (one layer "
                      "of mean-size particles): the inertia of the wall's "
                      "dilatancy motion.");
    prm.leave_subsection();
  }

  void
  LoadingParameters::parse_parameters(ParameterHandler         &prm,
                                      dem::ShearCellParameters &cell)
  {
    prm.enter_subsection("Loading");
    cell.inertial_number = prm.get_double("Inertial number");
    cell.adhesion_index  = prm.get_double("Adhesion index");
    cell.top_wall_mass   = prm.get_double("Top wall mass");
    prm.leave_subsection();
  }

  void
  NumericsParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::ShearCellParameters d;
    prm.enter_subsection("Numerics");
    prm.declare_entry("Time step",
                      str(d.time_step),
                      Patterns::Double(1e-7, 0.1),
                      "h in t0 during shear; the strain per step h I must "
                      "stay below 0.01.");
    prm.declare_entry("Tolerance",
                      str(d.tolerance),
                      Patterns::Double(1e-12, 0.1),
                      "NLGS tolerance on the relative impulse change "
                      "(quadratic mean; the maximum must be below 16.7 "
                      "times it).");
    prm.declare_entry("Max sweeps",
                      std::to_string(d.max_sweeps),
                      Patterns::Integer(1),
                      "NLGS sweep budget per step; a step that exhausts it "
                      "is counted as not converged and reported.");
    prm.declare_entry("Alternate sweep directions",
                      str(d.alternate_sweep_directions),
                      Patterns::Bool(),
                      "Symmetric Gauss-Seidel (forward, backward, ...).");
    prm.declare_entry("Relaxation",
                      str(d.relaxation),
                      Patterns::Double(0.1, 1.9),
                      "NLGS over-relaxation of each local update, projected "
                      "back on the Coulomb cone; 1 is plain NLGS.");
    prm.declare_entry("Sweep order",
                      "by height",
                      Patterns::Selection("by height|by index"),
                      "Order of the contacts in a sweep: by the height of "
                      "the pair (the wall's load crosses the cell in one "
                      "sweep) or the Verlet list's (i, j) order.");
    prm.declare_entry("Acceleration",
                      dem::name_of(d.acceleration),
                      Patterns::Selection(
                        dem::names_of<dem::Acceleration>("|")),
                      "What the NLGS adds to its sweeps: none, or a "
                      "nonsmooth nonlinear conjugate gradient (each sweep's "
                      "change is a residual; the iterate moves on along a "
                      "conjugate direction). Same contact problem, same "
                      "tolerance (docs/performance.md).");
    prm.declare_entry("Neighbour margin",
                      str(d.neighbour_margin),
                      positive,
                      "Verlet margin (gap) in d.");
    prm.declare_entry("Contact alert",
                      str(d.contact_alert),
                      Patterns::Double(0),
                      "Pairs with a mid-step gap below this enter the "
                      "contact problem; must be below the Verlet margin.");
    prm.declare_entry("Adhesion gap tolerance",
                      str(d.adhesion_gap_tolerance),
                      Patterns::Double(0),
                      "The break distance delta in d, a material parameter "
                      "like the friction: under contact history (and held "
                      "bond) a bond breaks once its gap exceeds its "
                      "smallest gap by delta, so its breaking work is fc "
                      "delta; under gap tolerance pairs within delta are "
                      "\"at contact\". The cohesive rheology depends on it "
                      "(docs/break_distance.md): it is recorded with every "
                      "shear result and table, and tables of different "
                      "delta are never combined.");
    prm.declare_entry(
      "Adhesion rule",
      dem::name_of(d.adhesion_rule),
      Patterns::Selection(dem::names_of<dem::AdhesionRule>("|")),
      "Which pairs may pull: every pair within the gap tolerance (open "
      "pairs are captured; h-dependent, docs/performance.md), pairs "
      "bonded by a touch until their gap exceeds the tolerance (contact "
      "history), or such bonds held at their reference gap, so that only "
      "a pull at the adhesive limit opens them (held bond).");
    prm.leave_subsection();
  }

  void
  CompactionParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::ShearCellParameters d;
    prm.enter_subsection("Compaction");
    prm.declare_entry("Time step",
                      str(d.compaction_time_step),
                      Patterns::Double(1e-7, 0.1),
                      "h in t0 during the compaction under sigma_n.");
    prm.declare_entry("Tolerance",
                      str(d.compaction_tolerance),
                      Patterns::Double(1e-12, 0.1),
                      "NLGS tolerance during compaction.");
    prm.declare_entry("Max sweeps",
                      std::to_string(d.compaction_max_sweeps),
                      Patterns::Integer(1),
                      "NLGS budget per compaction step.");
    prm.declare_entry("Max wall speed",
                      str(d.compaction_max_wall_speed),
                      positive,
                      "Cap on the top wall's fall through the loose sample "
                      "(a preparation device).");
    prm.declare_entry("Wall speed",
                      str(d.compaction_wall_speed),
                      positive,
                      "Compaction ends when the top wall has moved slower "
                      "than this for one t0 ...");
    prm.declare_entry("Max time",
                      str(d.compaction_max_time),
                      positive,
                      "... or after this time (t0).");
    prm.leave_subsection();
  }

  template <typename Cell>
  void
  NumericsParameters::parse_parameters(ParameterHandler &prm, Cell &cell)
  {
    prm.enter_subsection("Numerics");
    cell.time_step  = prm.get_double("Time step");
    cell.tolerance  = prm.get_double("Tolerance");
    cell.max_sweeps = prm.get_integer("Max sweeps");
    cell.alternate_sweep_directions =
      prm.get_bool("Alternate sweep directions");
    cell.relaxation  = prm.get_double("Relaxation");
    cell.sweep_order = prm.get("Sweep order") == "by index" ?
                         dem::SweepOrder::by_index :
                         dem::SweepOrder::by_height;
    cell.acceleration =
      dem::value_named<dem::Acceleration>(prm.get("Acceleration"));
    cell.neighbour_margin       = prm.get_double("Neighbour margin");
    cell.contact_alert          = prm.get_double("Contact alert");
    cell.adhesion_gap_tolerance = prm.get_double("Adhesion gap tolerance");
    cell.adhesion_rule =
      dem::value_named<dem::AdhesionRule>(prm.get("Adhesion rule"));
    prm.leave_subsection();
    if (cell.contact_alert >= cell.neighbour_margin)
      throw ParameterError({"Numerics"},
                           "Contact alert",
                           "must be below the Neighbour margin (" +
                             str(cell.neighbour_margin) + ")");
    if (cell.adhesion_gap_tolerance >= cell.contact_alert)
      throw ParameterError({"Numerics"},
                           "Adhesion gap tolerance",
                           "must be below the Contact alert (" +
                             str(cell.contact_alert) +
                             "): pairs beyond it leave the contact problem");
  }

  template void
  NumericsParameters::parse_parameters(ParameterHandler &,
                                       dem::ShearCellParameters &);
  template void
  NumericsParameters::parse_parameters(ParameterHandler &,
                                       dem::GravityFlowParameters &);

  void
  CompactionParameters::parse_parameters(ParameterHandler         &prm,
                                         dem::ShearCellParameters &cell)
  {
    prm.enter_subsection("Compaction");
    cell.compaction_time_step      = prm.get_double("Time step");
    cell.compaction_tolerance      = prm.get_double("Tolerance");
    cell.compaction_max_sweeps     = prm.get_integer("Max sweeps");
    cell.compaction_max_wall_speed = prm.get_double("Max wall speed");
    cell.compaction_wall_speed     = prm.get_double("Wall speed");
    cell.compaction_max_time       = prm.get_double("Max time");
    prm.leave_subsection();
    if (cell.compaction_max_wall_speed <= cell.compaction_wall_speed)
      throw ParameterError({"Compaction"},
                           "Max wall speed",
                           "must exceed the Wall speed that ends the "
                           "compaction (" +
                             str(cell.compaction_wall_speed) + ")");
  }

  void
  RunParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::ShearCellParameters d;
    prm.enter_subsection("Run");
    prm.declare_entry("Shear strain",
                      str(d.shear_strain),
                      positive,
                      "Total shear strain (wall displacement / H) of the run.");
    prm.declare_entry("Record interval",
                      str(d.record_interval),
                      positive,
                      "Strain between two records; the stress of a record is "
                      "the mean over the time steps since the previous one.");
    prm.declare_entry("Checkpoint interval",
                      "1",
                      Patterns::Double(0),
                      "Strain between two checkpoints (--resume continues "
                      "from the last one); 0: none.");
    prm.leave_subsection();
  }

  void
  RunParameters::parse_parameters(ParameterHandler         &prm,
                                  dem::ShearCellParameters &cell)
  {
    prm.enter_subsection("Run");
    cell.shear_strain    = prm.get_double("Shear strain");
    cell.record_interval = prm.get_double("Record interval");
    checkpoint_interval  = prm.get_double("Checkpoint interval");
    prm.leave_subsection();
    if (cell.record_interval >= cell.shear_strain)
      throw ParameterError({"Run"},
                           "Record interval",
                           "the record interval " + str(cell.record_interval) +
                             " is not shorter than the shear strain " +
                             str(cell.shear_strain));
  }

  void
  MeasurementParameters::declare_parameters(ParameterHandler &prm)
  {
    const dem::MeasurementSettings d;
    const coupling::SummaryRules   r;
    prm.enter_subsection("Measurements");
    prm.declare_entry("Wall exclusion",
                      str(d.wall_exclusion),
                      Patterns::Double(0),
                      "The control volume is the gap between the wall "
                      "surfaces minus this (in d) at each wall.");
    prm.declare_entry("Force threshold",
                      str(d.force_threshold),
                      Patterns::Double(0, 1),
                      "A contact bears force when |f| exceeds this times the "
                      "mean |f| of the snapshot (Z, floating fraction, "
                      "fabric).");
    prm.declare_entry("Profile bins",
                      "0",
                      Patterns::Integer(0, 10000),
                      "Bins of the velocity profile across the gap; 0: one "
                      "per mean diameter.");
    prm.declare_entry("Transient strain",
                      str(r.transient_strain),
                      Patterns::Double(0),
                      "Strain always discarded before the steady window "
                      "(MSER-5 may discard more).");
    prm.declare_entry("Minimum steady records",
                      std::to_string(r.min_records),
                      Patterns::Integer(2),
                      "Fewer steady records than this: flagged as not "
                      "steady.");
    prm.declare_entry("Band minimum R squared",
                      str(r.band.min_r_squared),
                      Patterns::Double(0, 1),
                      "Shear band when the linear fit of the mean profile "
                      "over the control volume explains less than this ...");
    prm.declare_entry("Band maximum slope ratio",
                      str(r.band.max_slope_ratio),
                      Patterns::Double(1),
                      "... or when the largest/smallest local slope over "
                      "equal segments of the control volume exceeds this.");
    prm.declare_entry("Band segments",
                      std::to_string(r.band.n_segments),
                      Patterns::Integer(1, 100),
                      "Segments of the local-slope test.");
    prm.leave_subsection();
  }

  void
  MeasurementParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Measurements");
    settings.wall_exclusion    = prm.get_double("Wall exclusion");
    settings.force_threshold   = prm.get_double("Force threshold");
    profile_bins               = prm.get_integer("Profile bins");
    rules.transient_strain     = prm.get_double("Transient strain");
    rules.min_records          = prm.get_integer("Minimum steady records");
    rules.band.min_r_squared   = prm.get_double("Band minimum R squared");
    rules.band.max_slope_ratio = prm.get_double("Band maximum slope ratio");
    rules.band.n_segments      = prm.get_integer("Band segments");
    prm.leave_subsection();
  }

  void
  OutputParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    prm.declare_entry("Snapshot interval",
                      "1",
                      Patterns::Double(0),
                      "Strain between two VTU/VTP snapshots (particles, "
                      "contact network) for ParaView; 0: none.");
    prm.declare_entry("Picture",
                      "true",
                      Patterns::Bool(),
                      "Draw the final force network (force_network.png, "
                      "gnuplot).");
    prm.declare_entry("Picture width",
                      "1600",
                      Patterns::Integer(100, 10000),
                      "Width of the picture in pixels.");
    prm.leave_subsection();
  }

  void
  OutputParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    snapshot_interval            = prm.get_double("Snapshot interval");
    picture                      = prm.get_bool("Picture");
    picture_options.width_pixels = prm.get_integer("Picture width");
    prm.leave_subsection();
  }

  void
  ShearParameters::declare_parameters(ParameterHandler &prm)
  {
    SampleParameters::declare_parameters<dem::ShearCellParameters>(prm);
    LoadingParameters::declare_parameters(prm);
    NumericsParameters::declare_parameters(prm);
    CompactionParameters::declare_parameters(prm);
    RunParameters::declare_parameters(prm);
    MeasurementParameters::declare_parameters(prm);
    OutputParameters::declare_parameters(prm);
  }

  double
  ShearParameters::estimated_height() const
  {
    return sample_area(cell) / (0.8 * periodic_width(cell));
  }

  void
  ShearParameters::parse_parameters(ParameterHandler &prm)
  {
    sample.parse_parameters(prm, cell);
    LoadingParameters::parse_parameters(prm, cell);
    NumericsParameters::parse_parameters(prm, cell);
    CompactionParameters::parse_parameters(prm, cell);
    run.parse_parameters(prm, cell);
    measurements.parse_parameters(prm);
    output.parse_parameters(prm);

    if (cell.time_step * cell.inertial_number >= 0.01)
      throw ParameterError({"Numerics"},
                           "Time step",
                           "the strain per step h I = " +
                             str(cell.time_step * cell.inertial_number) +
                             " must be below 0.01");
    const double h = estimated_height();
    if (2 * measurements.settings.wall_exclusion >= 0.8 * h)
      throw ParameterError(
        {"Measurements"},
        "Wall exclusion",
        "2 x " + str(measurements.settings.wall_exclusion) +
          " leaves less than 20% of the estimated gap height " + str(h) +
          " as control volume; use fewer excluded layers or more particles");
    if (measurements.rules.transient_strain >= cell.shear_strain)
      throw ParameterError({"Measurements"},
                           "Transient strain",
                           "the transient " +
                             str(measurements.rules.transient_strain) +
                             " leaves nothing of the shear strain " +
                             str(cell.shear_strain) + " to average");
    try
      {
        cell.validate(); // the engine's own checks, as a safety net
      }
    catch (const std::invalid_argument &e)
      {
        throw ParameterError({}, "", e.what());
      }
  }
} // namespace cohflow::apps
