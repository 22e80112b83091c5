#pragma once

// Contact dynamics of rigid disks and rigid clusters of disks in 2D
// (Moreau–Jean, theta = 1/2, impulses as unknowns, nonlinear Gauss–Seidel
// with the exact Signorini–Coulomb local solver). The method is described in
// docs/dem_engine.md.
//
// Storage is structure-of-arrays (engine_storage.h). A body is either a
// single disk (the common case, handled with the closed-form diagonal local
// solver) or a cluster of glued disks (rough walls; general 2x2 solver).
// Each body dof (x, y, rotation) is either force-driven (free, under its
// external force) or velocity-driven (its velocity is imposed and contact
// impulses do not change it). Which pairs pull is the adhesion rule's
// (adhesion_rule.h); the conjugate-gradient acceleration keeps its own
// bookkeeping (conjugate_gradient.h); the checkpoint is written and read in
// contact_dynamics_checkpoint.cc.

#include <dem/adhesion_rule.h>
#include <dem/conjugate_gradient.h>
#include <dem/engine_storage.h>
#include <dem/local_solver.h>
#include <dem/snapshot.h>
#include <dem/solver_settings.h>
#include <dem/solver_statistics.h>

#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace cohflow::dem
{
  enum class Dof : unsigned int
  {
    x        = 0,
    y        = 1,
    rotation = 2
  };

  /// Memory of the engine's arrays, for the performance notes.
  struct MemoryUse
  {
    double bytes_per_body    = 0;
    double bytes_per_disk    = 0;
    double bytes_per_contact = 0; ///< contact arrays
    double bytes_per_pair    = 0; ///< Verlet pair arrays
  };

  class ContactDynamics
  {
  public:
    explicit ContactDynamics(const SolverSettings &settings);

    /// A free rigid disk of the given areal density: m = rho pi R^2,
    /// J = m R^2 / 2. Returns its body index (equal to its disk index when
    /// every disk is added before the first cluster).
    std::size_t
    add_disk(const Eigen::Vector2d &position, double radius, double density);

    /// A rigid cluster of disks glued at @p offsets from @p position (its
    /// reference point). Returns its body index.
    std::size_t
    add_cluster(const Eigen::Vector2d              &position,
                const std::vector<Eigen::Vector2d> &offsets,
                const std::vector<double>          &radii,
                double                              mass,
                double                              inertia);

    /// Makes @p dof of @p body velocity-driven at @p velocity.
    void
    impose_velocity(std::size_t body, Dof dof, double velocity);

    void
    set_velocity(std::size_t body, const Eigen::Vector2d &v, double omega);

    void
    set_external_force(std::size_t            body,
                       const Eigen::Vector2d &f,
                       double                 torque);

    /// Turns gravity on (a body force m g on force-driven dofs).
    void
    enable_gravity(const Eigen::Vector2d &g);

    /// Turns adhesion on: f_c = 2 pi chi sqrt(R_i R_j) for the contacts
    /// @p rule calls "at contact", with @p range its gap (gap tolerance or
    /// break distance). chi = 0 still runs the cohesive path (that is what
    /// the bit-identity test compares).
    void
    enable_adhesion(double chi, double range, AdhesionRule rule);

    /// One Moreau–Jean step.
    void
    step();

    /// The effects built into the step, one line each, for the run log.
    std::vector<std::string>
    active_effects() const;

    Snapshot
    snapshot() const;

    // --- state access -------------------------------------------------
    double
    time() const
    {
      return time_;
    }
    std::size_t
    n_bodies() const
    {
      return body_.x.size();
    }
    std::size_t
    n_disks() const
    {
      return disk_.radius.size();
    }
    std::size_t
    n_contacts() const
    {
      return contact_.hot.size();
    }
    /// Verlet pairs (candidates within the neighbour margin).
    std::size_t
    n_pairs() const
    {
      return pair_.i.size();
    }
    Eigen::Vector2d
    position(std::size_t body) const
    {
      return {body_.x[body], body_.y[body]};
    }
    Eigen::Vector2d
    velocity(std::size_t body) const
    {
      return {body_.hot[body].vx, body_.hot[body].vy};
    }
    double
    angular_velocity(std::size_t body) const
    {
      return body_.hot[body].omega;
    }
    double
    mass(std::size_t body) const
    {
      return body_.mass[body];
    }
    /// Kinetic energy of the force-driven dofs (imposed dofs excluded).
    double
    kinetic_energy() const;
    /// Largest overlap (-gap) over the current contacts, >= 0.
    double
    max_overlap() const;

    const SolverSettings &
    settings() const
    {
      return settings_;
    }
    SolverSettings &
    settings()
    {
      return settings_;
    }
    /// Changes the sweep order of the current pairs at once (studies of a
    /// loaded state); the same order keeps them untouched.
    void
    set_sweep_order(SweepOrder order);
    const StepStatistics &
    last_step() const
    {
      return last_step_;
    }
    const SolverSummary &
    summary() const
    {
      return summary_;
    }
    const BondStatistics &
    bond_statistics() const
    {
      return bonds_;
    }
    MemoryUse
    memory_use() const;
    /// Starts a new accumulation (e.g. between compaction and shear).
    void
    reset_summary()
    {
      summary_ = SolverSummary();
      bonds_   = BondStatistics();
    }

    // --- pieces of a step, public for the benchmarks ------------------
    /// Prediction, detection, contact frames, warm start: everything up
    /// to the NLGS iterations.
    void
    prepare_contact_problem();
    /// One NLGS sweep over the current contacts; returns the relative
    /// quadratic-mean impulse change.
    double
    sweep_once();

    // --- checkpoint (contact_dynamics_checkpoint.cc) -------------------
    /// Binary state (bodies, disks, neighbour pairs with their warm-start
    /// impulses, contacts, time, statistics, settings, effects). Loading it
    /// into an engine continues bit-identically.
    void
    save_state(std::ostream &out) const;
    void
    load_state(std::istream &in);

  private:
    struct SweepResult
    {
      double      sum_dr2 = 0, max_dr2 = 0, sum_abs_rn = 0;
      std::size_t n_active = 0;
    };

    std::size_t
    add_body(const Eigen::Vector2d &position, double mass, double inertia);
    double
    wrap_x(double x) const;
    void
    predict_midpoint();
    /// Offset of disk @p d from its body's centre at the mid-step angle.
    std::pair<double, double>
    rotated_offset(std::size_t d) const;
    void
    update_disk_positions();
    bool
    neighbour_list_is_stale() const;
    void
    rebuild_neighbour_list();
    void
    order_pairs();
    template <bool gravity>
    void
    compute_free_velocity();
    /// Approach speed of two bodies' centres along their disks' branch
    /// (translation only: a disk's spin does not move its surface).
    double
    closing_speed(std::size_t a,
                  std::size_t b,
                  double      dx,
                  double      dy,
                  double      dist) const;
    /// Lever-arm terms and Delassus block of the contact of disks i, j.
    struct ContactFrame
    {
      double        a_n, a_t, b_n, b_t;
      LocalDelassus w;
      bool          general;
    };
    ContactFrame
    frame(std::size_t i, std::size_t j, double nx, double ny) const;
    template <bool adhesion>
    void
    build_contacts();
    /// BondStatistics of a contact whose pair is bonded (finite bond_gap).
    void
    count_bond(bool pulls, double last_r_n);

    // --- NLGS (contact_dynamics_nlgs.cc) -------------------------------
    /// The warm-start impulses (the contacts' r at the build) onto the
    /// bodies' free velocities.
    void
    apply_warm_start();
    /// What the sweep needs of a contact's geometry, in registers.
    struct ContactGeometry
    {
      std::uint32_t a, b;
      double        nx, ny, a_n, a_t, b_n, b_t;
    };
    /// With @p general false, a_n = b_n = 0 without reading them.
    template <bool general = true>
    ContactGeometry
    geometry(std::size_t k) const;
    /// With @p general false, the contact of two plain disks (a_n = b_n = 0).
    template <bool general>
    void
    apply_impulse(const ContactGeometry &g, double dr_n, double dr_t);
    /// One NLGS sweep; with @p record (the acceleration), each contact first
    /// takes @p beta times its search direction and its impulse change is
    /// recorded in conjugate_.
    template <bool adhesion, bool record = false>
    SweepResult
    sweep(bool forward, double beta = 0);
    /// What every update of a sweep uses, in registers: friction,
    /// relaxation and the conjugate step.
    struct SweepFactors
    {
      double mu, omega, beta;
    };
    /// The sweep itself; @p relaxed: omega != 1 (a loop-invariant test kept
    /// out of the loop).
    template <bool adhesion, bool record, bool relaxed>
    SweepResult
    sweep(bool forward, const SweepFactors &f);
    /// One contact's update within sweep(); @p general as the contact's
    /// flag in ContactArrays::general.
    template <bool adhesion, bool record, bool relaxed, bool general>
    void
    update_contact(std::size_t k, const SweepFactors &f, SweepResult &result);
    /// NLGS to convergence or max_sweeps; last_step() and summary() tell.
    void
    solve_contact_problem();
    /// The iteration the settings ask for; true if converged.
    template <bool adhesion>
    bool
    iterate(StepStatistics &stats);
    template <bool adhesion>
    bool
    iterate_plain(StepStatistics &stats);
    template <bool adhesion>
    bool
    iterate_conjugate(StepStatistics &stats);
    bool
    converged(const SweepResult &r, StepStatistics &stats) const;

    // --- after the solve -------------------------------------------------
    /// The impulses into the pairs (the next step's warm start) and, with
    /// adhesion, the bonds after the step (AdhesionLaw::bond_after_step).
    void
    store_impulses();
    void
    finish_positions();

    SolverSettings settings_;
    bool           adhesion_on_    = false;
    double         chi_            = 0;
    double         adhesion_range_ = 0; ///< the rule's gap
    /// Consulted only with adhesion on; checkpoints store it either way.
    AdhesionRule    adhesion_rule_ = AdhesionRule::gap_tolerance;
    bool            gravity_on_    = false;
    Eigen::Vector2d gravity_{0, 0};

    double                 time_        = 0;
    bool                   pairs_valid_ = false;
    storage::BodyArrays    body_;
    storage::DiskArrays    disk_;
    storage::PairArrays    pair_;
    storage::ContactArrays contact_;
    ConjugateGradient      conjugate_; ///< not part of the state
    StepStatistics         last_step_;
    SolverSummary          summary_;
    BondStatistics         bonds_; ///< not part of the state
  };
} // namespace cohflow::dem
