#pragma once

// Gravity-driven DEM flows, the particle counterparts of the continuum's
// scenes, with the shear cell's grains, walls and engine:
//
// - inclined plane: a layer on a rough fixed base (the shear cell's wall),
//   periodic in x, free surface on top, gravity g (sin theta, -cos theta)
//   in the frame of the base (x down the slope, y normal to it);
// - vertical chute: the shear cell's two rough walls, the bottom one fixed,
//   the top one fixed in x and in rotation and pressed by sigma_c L in y;
//   gravity g along x (the channel's axis, periodic).
//
// Units: mean diameter d = 1, areal grain density rho = 1, gravity g = 1;
// hence t0 = sqrt(d / g) and stresses in rho g d. Adhesion is set as the
// continuum sets it, by the Bond number Bo = f_c / (rho g d^2) of a
// mean-size pair (f_c = 2 Bo sqrt(Ri Rj)): the local adhesion index
// eta = f_c / (p d) then follows from the local pressure, growing towards
// a free surface.
//
// The sample is generated at random, settled (plane: under gravity normal
// to the base; chute: compacted by the top wall under sigma_c, gravity off),
// then the flow starts from rest with gravity tilted (plane) or turned on
// along the channel (chute), adhesion on.

#include <dem/contact_dynamics.h>
#include <dem/enum_names.h>
#include <dem/size_distribution.h>
#include <dem/snapshot.h>

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

namespace cohflow::dem
{
  namespace building
  {
    struct RoughWall;
  }

  enum class GravityFlowGeometry : unsigned int
  {
    inclined_plane = 0,
    vertical_chute = 1
  };

  template <>
  struct EnumNames<GravityFlowGeometry>
  {
    static constexpr const char *noun = "DEM flow scene";
    static constexpr std::array<NamedValue<GravityFlowGeometry>, 2>
    rows()
    {
      return {{{GravityFlowGeometry::inclined_plane, "inclined plane"},
               {GravityFlowGeometry::vertical_chute, "vertical chute"}}};
    }
  };

  /// Everything that defines a gravity-flow cell, dimensionless (units
  /// above). Plain data: the parameter-file glue lives in apps/.
  struct GravityFlowParameters
  {
    GravityFlowGeometry geometry = GravityFlowGeometry::inclined_plane;

    // --- sample (the shear cell's grains)
    unsigned int          n_particles = 1000;
    double                size_ratio  = 10;
    SizeDistribution::Law size_law    = SizeDistribution::Law::uniform_area;
    double                friction    = 0.4;
    std::uint64_t         seed        = 1;
    double                width       = 40; ///< periodic length in d
    /// Packing fraction of the random (loose) configuration, in (0, 0.6].
    double initial_packing_fraction = 0.45;

    // --- loading
    double angle = 25; ///< plane: slope in degrees, in (0, 90)
    /// Chute: sigma_c on the top wall in rho g d.
    double confining_stress = 10;
    /// Chute: top-wall mass in rho L d.
    double top_wall_mass = 1;
    /// Bo = f_c / (rho g d^2) of a mean-size pair; 0 switches adhesion off.
    double bond_number = 0;
    /// Plane: after settling, the grains centred less than this (in d)
    /// above the flat base's surface are frozen into the base (a random
    /// rough base of the flow's own grains, against which a layer does not
    /// slip as on a row of equal disks). Chute: > 0 glues bumps of the
    /// grains' sizes onto both walls. 0 keeps the flat rough walls.
    double base_roughness = 2;
    /// The start: 0 from rest; > 0 the grains start sheared at this rate
    /// (in 1/t0) along the flow, u = rate z on a plane (z above the base),
    /// u = rate min(z, gap - z) in a chute (a flowing start: whether a
    /// layer that flows keeps flowing, h_stop, where one started from rest
    /// need not start, h_start).
    double initial_shear_rate = 0;

    // --- numerics (times in t0, lengths in d): as the shear cell's
    double       time_step                  = 1e-3;
    double       tolerance                  = 1e-4;
    unsigned int max_sweeps                 = 2000;
    bool         alternate_sweep_directions = false;
    double       relaxation                 = 1.0;
    SweepOrder   sweep_order                = SweepOrder::by_height;
    Acceleration acceleration               = Acceleration::none;
    double       neighbour_margin           = 0.1;
    double       contact_alert              = 0.02;
    /// The break distance delta of the contact-history rule (the capture
    /// range of the gap-tolerance rule).
    double       adhesion_gap_tolerance = 1e-4;
    AdhesionRule adhesion_rule          = AdhesionRule::contact_history;

    // --- settling
    double       settling_time_step        = 1e-2;
    double       settling_tolerance        = 1e-3;
    unsigned int settling_max_sweeps       = 500;
    double       settling_overlap_recovery = 0.01;
    /// Grains (plane) or the top wall (chute) fall no faster than this: a
    /// preparation device that keeps the closing per step below the
    /// contact alert.
    double settling_max_speed = 2.0;
    /// Settled when the fastest grain (plane) or the top wall (chute) has
    /// been slower than this for one t0 ...
    double settling_speed = 1e-2;
    /// ... or after this time.
    double settling_max_time = 300;

    /// Throws std::invalid_argument naming the first inconsistent field.
    void
    validate() const;
  };

  class GravityFlowCell
  {
  public:
    explicit GravityFlowCell(const GravityFlowParameters &parameters);

    /// Generation, settling, start of the flow from rest. Calls
    /// @p progress (if any) every 1 t0 of settling.
    void
    prepare(const std::function<void(const GravityFlowCell &)> &progress = {});

    /// One time step of the flow.
    void
    advance();

    /// The engine's snapshot with the frozen grains marked as wall.
    Snapshot
    snapshot() const;

    /// Time since the flow started, in t0.
    double
    flow_time() const
    {
      return engine_.time() - settling_time_;
    }
    double
    settling_time() const
    {
      return settling_time_;
    }
    double
    width() const
    {
      return width_;
    }
    /// Total grain area over the width: the layer's depth at packing
    /// fraction 1 (the continuum's depth is this over its packing
    /// fraction).
    double
    solid_depth() const
    {
      return particle_area_ / width_;
    }
    /// z = 0: the top of the flat base's disks plus the base roughness
    /// (the level below which grains were frozen) on a plane; plus the
    /// bumps' mean radius (their mean top) in a chute.
    double
    base_surface() const;
    /// Grains free to move (frozen ones are part of the base).
    std::size_t
    n_free_grains() const;
    /// Chute: the top wall's surface (its row's bottom minus the bumps'
    /// mean radius); plane: the top of the highest grain.
    double
    top_surface() const;
    /// Mass-weighted mean x velocity of the grains.
    double
    mean_velocity() const;
    /// Kinetic energy of the grains per grain, in m g d of a mean grain.
    double
    kinetic_energy_per_grain() const;
    /// chi of f_c = 2 pi chi sqrt(Ri Rj): Bo / pi.
    double
    chi() const
    {
      return parameters_.bond_number / 3.14159265358979323846;
    }
    /// The adhesion force of a mean-size pair, f_c = Bo (rho g d^2 = 1).
    double
    mean_adhesion_force() const
    {
      return parameters_.bond_number;
    }
    /// The gravity vector of the flow.
    Eigen::Vector2d
    gravity() const;
    const GravityFlowParameters &
    parameters() const
    {
      return parameters_;
    }
    std::vector<std::string>
    active_effects() const;

    const StepStatistics &
    last_step() const
    {
      return engine_.last_step();
    }
    const SolverSummary &
    summary() const
    {
      return engine_.summary();
    }
    const SolverSummary &
    settling_summary() const
    {
      return settling_summary_;
    }
    const ContactDynamics &
    engine() const
    {
      return engine_;
    }

    /// Binary state of a prepared cell; one built with the same parameters
    /// and loaded with it continues bit-identically. The NLGS controls are
    /// the loading cell's.
    void
    save_state(std::ostream &out) const;
    /// Throws std::runtime_error for a foreign or corrupt checkpoint or one
    /// written with different physics (naming the field).
    void
    load_state(std::istream &in);

  private:
    bool
    is_chute() const
    {
      return parameters_.geometry == GravityFlowGeometry::vertical_chute;
    }
    void
    generate_sample();
    void
    settle(const std::function<void(const GravityFlowCell &)> &progress);
    bool
    settling_step_calm();
    double
    add_bumps(building::RoughWall    &wall,
              double                  side,
              const SizeDistribution &psd);
    void
    freeze_base_layer();
    void
    start_flow();

    GravityFlowParameters parameters_;
    ContactDynamics       engine_;
    std::mt19937_64       rng_;
    bool                  prepared_      = false;
    double                width_         = 0;
    double                particle_area_ = 0;
    std::size_t           base_ = 0, top_wall_ = 0;
    /// Chute: mean radius of the walls' bumps (0: flat walls).
    double        bottom_bump_ = 0, top_bump_ = 0;
    double        settling_time_ = 0;
    SolverSummary settling_summary_;
    /// Per grain: frozen into the base.
    std::vector<std::uint8_t> frozen_;
  };
} // namespace cohflow::dem
