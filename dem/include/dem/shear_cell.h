#pragma once

// The plane-shear cell of the paper: Np polydisperse disks between two rough
// walls (clusters of glued disks), periodic in x, zero gravity. The bottom
// wall is fixed; the top wall has its x velocity and rotation imposed and
// its y free under F_y = -sigma_n L. The sample is generated at random,
// compacted under sigma_n, then sheared at constant v_x from a linear
// velocity profile.
//
// Units: mean diameter d = 1, normal stress sigma_n = 1 (force per length in
// 2D), areal density rho = 1; hence t0 = d sqrt(rho / sigma_n) = 1, and
// I = gammadot t0 = v_x / H. Adhesion index eta = f_c / (sigma_n d) defines
// chi through the mean-size pair: f_c = 2 pi chi sqrt(Ri Rj) with
// Ri = Rj = d/2 gives chi = eta sigma_n / pi, so a pair of radii Ri, Rj has
// f_c = 2 eta sigma_n sqrt(Ri Rj).

#include <dem/contact_dynamics.h>
#include <dem/size_distribution.h>
#include <dem/snapshot.h>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

namespace cohflow::dem
{
  /// Everything that defines a shear cell run, dimensionless (units above).
  /// Plain data: the parameter-file glue lives in apps/.
  struct ShearCellParameters
  {
    // --- sample
    unsigned int n_particles = 8000; ///< free disks (walls excluded)
    double       size_ratio  = 10;   ///< d_max / d_min (>= 1)
    /// Which reading of "uniform distribution of particle volumes".
    SizeDistribution::Law size_law = SizeDistribution::Law::uniform_area;
    double                friction = 0.4; ///< mu_s, also at wall contacts
    std::uint64_t         seed     = 1;   ///< generation RNG
    /// Width / height of the dense cell; sets the periodic width from the
    /// particle area assuming a packing fraction of 0.8.
    double width_over_height = 1.0;
    /// Packing fraction of the random (loose) configuration before
    /// compaction, in (0, 0.6].
    double initial_packing_fraction = 0.45;

    // --- loading
    double inertial_number = 0.1; ///< target I; v_x = I H after compaction
    double adhesion_index  = 0.0; ///< eta >= 0; 0 switches adhesion off
    /// Mass of the top wall in units of rho L d (one solid layer of
    /// mean-size particles over the width): it sets the time scale of the
    /// wall's dilatancy motion.
    double top_wall_mass = 1.0;

    // --- numerics (times in t0, lengths in d)
    double       time_step  = 1e-3;
    double       tolerance  = 1e-4; ///< NLGS, see SolverSettings
    unsigned int max_sweeps = 2000; ///< NLGS budget per step
    bool         alternate_sweep_directions = false;
    /// NLGS over-relaxation in (0, 2), projected on the cone; 1 is plain
    /// NLGS (docs/performance.md: 1.4 halves the sweeps per step).
    double     relaxation  = 1.0;
    SweepOrder sweep_order = SweepOrder::by_height;
    /// NLGS acceleration (SolverSettings::acceleration).
    Acceleration acceleration     = Acceleration::none;
    double       neighbour_margin = 0.1;
    double       contact_alert    = 0.02;
    /// Which pairs adhesion acts on (AdhesionRule), with this gap: the
    /// capture range of the gap-tolerance rule, the break distance of the
    /// contact-history rule.
    double       adhesion_gap_tolerance = 1e-4;
    AdhesionRule adhesion_rule          = AdhesionRule::contact_history;

    // --- compaction under sigma_n (no shear)
    double       compaction_time_step  = 1e-2;
    double       compaction_tolerance  = 1e-3;
    unsigned int compaction_max_sweeps = 500;
    /// The top wall's fall through the loose sample is capped at this
    /// speed (a preparation device, not dynamics): it keeps the distance a
    /// pair closes per step below the contact alert and Verlet margin.
    double compaction_max_wall_speed = 2.0;
    /// Overlap recovery during compaction only (SolverSettings::
    /// overlap_recovery): the large compaction step leaves overlaps of a
    /// few % of d_min without it; the shear runs with 0.
    double compaction_overlap_recovery = 0.01;
    /// Stops when the top wall has moved slower than this for one t0 ...
    double compaction_wall_speed = 1e-3;
    /// ... or after this time.
    double compaction_max_time = 300;

    // --- run
    double shear_strain    = 10;   ///< total strain of the shear run
    double record_interval = 0.05; ///< strain between two records

    /// Diagnostics: run the cohesive branch even with adhesion_index = 0
    /// (chi = 0); must give the same bits as the adhesion-free branch.
    bool cohesive_path_without_adhesion = false;

    /// Throws std::invalid_argument naming the first inconsistent field.
    void
    validate() const;
  };

  /// The scene the `cohflow shear` verb drives: prepare(), then run() or
  /// run_until() with an observer per record, snapshot() for measurements.
  class ShearCell
  {
  public:
    using Observer = std::function<void(const ShearCell &)>;

    /// Validates the parameters; no work yet.
    explicit ShearCell(const ShearCellParameters &parameters);

    /// Random generation, compaction under sigma_n, start of the shear
    /// (linear profile, v_x = I H). Calls @p progress (if any) every 1 t0 of
    /// compaction.
    void
    prepare(const Observer &progress = {});

    /// One time step of the shear run.
    void
    advance();

    /// Steps until the accumulated strain reaches @p strain; calls
    /// @p on_record each time the strain passes a multiple of
    /// record_interval (record 1 at one interval, ...), and @p on_step
    /// after every step (e.g. to collect last_step() for the distribution
    /// of sweeps per step).
    void
    run_until(double          strain,
              const Observer &on_record = {},
              const Observer &on_step   = {});

    /// Runs to parameters().shear_strain.
    void
    run(const Observer &on_record = {})
    {
      run_until(parameters_.shear_strain, on_record);
    }

    Snapshot
    snapshot() const
    {
      return engine_.snapshot();
    }

    // --- state
    double
    strain() const
    {
      return strain_;
    }
    /// Records passed so far.
    std::uint64_t
    n_records() const
    {
      return n_records_;
    }
    /// Engine time (compaction included), in t0.
    double
    time() const
    {
      return engine_.time();
    }
    /// Time since the shear started, in t0.
    double
    shear_time() const
    {
      return engine_.time() - compaction_time_;
    }
    double
    width() const
    {
      return width_;
    }
    /// Distance between the wall surfaces (bottom-wall disk tops, top-wall
    /// disk bottoms).
    double
    height() const;
    double
    bottom_surface() const;
    double
    top_surface() const;
    double
    top_wall_velocity() const
    {
      return wall_velocity_;
    }
    /// Nominal inertial number v_x / H (t0 = 1); the measured one comes
    /// from the velocity profile (walls slip).
    double
    nominal_inertial_number() const
    {
      return wall_velocity_ / height();
    }
    /// Top-wall mass in rho d^2 (2D mass).
    double
    top_wall_mass() const;
    /// chi of f_c = 2 pi chi sqrt(Ri Rj), from eta (see file comment).
    double
    chi() const
    {
      return parameters_.adhesion_index / 3.14159265358979323846;
    }
    /// Packing fraction of the whole cell between the wall surfaces.
    double
    bulk_packing_fraction() const;
    double
    max_overlap() const
    {
      return engine_.max_overlap();
    }
    /// Smallest diameter of the sample.
    double
    d_min() const;

    const StepStatistics &
    last_step() const
    {
      return engine_.last_step();
    }
    /// Shear-run NLGS statistics (compaction excluded).
    const SolverSummary &
    summary() const
    {
      return engine_.summary();
    }
    /// Compaction NLGS statistics.
    const SolverSummary &
    compaction_summary() const
    {
      return compaction_summary_;
    }
    double
    compaction_time() const
    {
      return compaction_time_;
    }
    std::vector<std::string>
    active_effects() const;
    /// The engine, for benchmarks and diagnostics.
    ContactDynamics &
    engine()
    {
      return engine_;
    }
    const ContactDynamics &
    engine() const
    {
      return engine_;
    }

    // --- checkpoint
    /// Binary state of a prepared cell; a cell built with the same
    /// parameters and loaded with it continues bit-identically. The run
    /// length, record interval and the NLGS controls (tolerance,
    /// max_sweeps, alternate_sweep_directions) are taken from the loading
    /// cell's parameters, so a study can vary them from one state; so are
    /// the relaxation, sweep order and acceleration.
    void
    save_state(std::ostream &out) const;
    /// Throws std::runtime_error for a foreign or corrupt checkpoint or one
    /// written with different physical parameters (naming the field).
    void
    load_state(std::istream &in);

  private:
    void
    generate_sample();
    void
    add_walls(double bottom_y, double top_y);
    void
    cap_top_wall_speed();
    void
    compact(const Observer &progress);
    void
    start_shear();

    ShearCellParameters parameters_;
    ContactDynamics     engine_;
    std::mt19937_64     rng_;
    bool                prepared_      = false;
    double              width_         = 0;
    double              particle_area_ = 0;
    std::size_t         bottom_wall_ = 0, top_wall_ = 0;
    double              wall_velocity_ = 0;
    double              strain_        = 0;
    std::uint64_t       n_records_     = 0;
    SolverSummary       compaction_summary_;
    double              compaction_time_ = 0;
  };
} // namespace cohflow::dem
