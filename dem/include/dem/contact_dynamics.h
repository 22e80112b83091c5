#pragma once

// Contact dynamics of rigid disks and rigid clusters of disks in 2D
// (Moreau–Jean, theta = 1/2, impulses as unknowns, nonlinear Gauss–Seidel
// with the exact Signorini–Coulomb local solver). The method is described in
// docs/dem_engine.md.
//
// Storage is structure-of-arrays: one contiguous array per quantity for
// bodies, disks, neighbour pairs and contacts, except what an NLGS update of
// a contact touches of its two bodies, which is one record per body
// (BodyState: the sweep reaches the bodies in no particular order), and
// what it reads of a contact, one record per contact (ContactState, with the
// terms only a cluster's contacts need in ContactCoupling). A body
// is either a single disk (the common case, handled with the closed-form
// diagonal local solver) or a cluster of glued disks (rough walls; general
// 2x2 solver).
// Each body dof (x, y, rotation) is either force-driven (free, under its
// external force) or velocity-driven (its velocity is imposed and contact
// impulses do not change it).

#include <dem/local_solver.h>
#include <dem/snapshot.h>

#include <array>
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

  enum class SweepOrder : unsigned int
  {
    by_index  = 0,
    by_height = 1
  };

  /// What the NLGS iteration adds to the plain sweeps.
  enum class Acceleration : unsigned int
  {
    none = 0,
    /// Nonsmooth nonlinear conjugate gradient (Silcowitz, Niebe & Erleben
    /// 2010): each sweep's impulse change is taken as a preconditioned
    /// residual and the iterate moves on along a Fletcher-Reeves
    /// conjugate direction, restarted when the change grows.
    conjugate_gradient = 1
  };

  /// "none" or "conjugate gradient" (the parameter-file names).
  std::string
  acceleration_name(Acceleration acceleration);

  /// Inverse of acceleration_name(); throws std::invalid_argument listing
  /// the names.
  Acceleration
  acceleration_from_name(const std::string &name);

  /// Which pairs may pull: the shifted Signorini graph (tension down to
  /// -f_c) applies to a pair only while this rule calls it "at contact".
  enum class AdhesionRule : unsigned int
  {
    /// Any pair whose mid-step gap is below the tolerance, open or not.
    /// Open pairs within the tolerance are captured (pulled shut), so the
    /// results depend on h (docs/performance.md, adhesion-range study).
    gap_tolerance,
    /// A pair bonds when it carries a compressive impulse and stays bonded
    /// until its gap exceeds the smallest gap of the bond (the overlap a
    /// Moreau-Jean collision leaves, or 0) by the tolerance: the break
    /// distance is the tolerance whatever the step. Never-touched pairs
    /// never pull.
    contact_history,
    /// Contact history with the bond held at its reference gap: a bonded
    /// pair's unilateral constraint is measured from the bond's smallest gap
    /// instead of from max(0, gap), so it closes back to it. The velocity-
    /// level constraint of a pressed pair that slides lets its gap creep by
    /// ~(h v_t)^2 / (2 d) per step; under contact history that creep breaks
    /// bonds that were never pulled open (at I = 0.01, eta = 10, h = 0.1 t0:
    /// 4 % of the bonded contacts, docs/performance.md). Held, a bond opens
    /// only when it is pulled at the adhesive limit.
    held_bond
  };

  /// "gap tolerance", "contact history" or "held bond" (the parameter-file
  /// names).
  std::string
  adhesion_rule_name(AdhesionRule rule);

  /// Inverse of adhesion_rule_name(); throws std::invalid_argument listing
  /// the names.
  AdhesionRule
  adhesion_rule_from_name(const std::string &name);

  struct SolverSettings
  {
    double time_step = 1e-3;
    double friction  = 0.4;
    /// NLGS stops when the quadratic mean of the impulse changes of a sweep,
    /// relative to the mean impulse, is below tolerance AND the largest one
    /// is below max_to_mean_ratio * tolerance (the "QM/16" criterion: a
    /// newly created contact cannot hide in the mean).
    double       tolerance         = 1e-4;
    double       max_to_mean_ratio = 16.7;
    unsigned int max_sweeps        = 2000;
    /// Alternate forward and backward sweeps (symmetric Gauss–Seidel).
    bool alternate_directions = false;
    /// Order of the contacts in a sweep. by_height sweeps them by the height
    /// of the pair's midpoint (fixed at each Verlet rebuild): the load of a
    /// wall then travels through the whole column in one sweep instead of
    /// one random hop per sweep. by_index is the Verlet list's (i, j) order.
    SweepOrder sweep_order = SweepOrder::by_height;
    /// Over-relaxation of each local update, projected back onto the
    /// Coulomb cone; 1 is plain NLGS.
    double       relaxation   = 1.0;
    Acceleration acceleration = Acceleration::none;
    /// Verlet margin: pairs closer than this (gap) are kept; the list is
    /// rebuilt when a disk has moved more than half of it.
    double neighbour_margin = 0.2;
    /// Pairs with a mid-step gap below this, or below this plus the
    /// distance they close in one step at their free approach speed, enter
    /// the contact problem (gap anticipation then decides whether they
    /// carry an impulse). The Verlet margin must exceed the largest
    /// distance a pair closes in one step.
    double contact_alert = 0.05;
    /// Share of an overlap (negative mid-step gap) that the Signorini
    /// condition removes per step. 0 (default) is the pure max(0, g)
    /// anticipation: no push-out, no energy injected; overlaps are then
    /// bounded by what the mid-step prediction leaves, about
    /// (1 - theta) h times the approach speed at impact, plus the drift
    /// from the finite tolerance. A share s > 0 removes them but makes the
    /// pair separate at up to s * overlap / (theta h).
    double overlap_recovery = 0;
    /// > 0: periodic in x with this length.
    double periodic_width = 0;
  };

  /// Per-step NLGS report.
  struct StepStatistics
  {
    unsigned int sweeps             = 0;
    double       mean_residual      = 0; ///< quadratic mean, relative
    double       max_residual       = 0; ///< maximum, relative
    bool         converged          = true;
    std::size_t  n_contacts         = 0; ///< contacts in the problem
    std::size_t  n_active           = 0; ///< carrying a non-zero impulse
    bool         rebuilt_neighbours = false;
  };

  /// Accumulated over the run; non-convergence is counted, never hidden.
  struct SolverSummary
  {
    std::uint64_t steps                = 0;
    std::uint64_t steps_not_converged  = 0;
    std::uint64_t total_sweeps         = 0;
    unsigned int  max_sweeps_in_a_step = 0;
    double        worst_mean_residual  = 0;
    double        worst_max_residual   = 0;
    std::uint64_t neighbour_rebuilds   = 0;
    /// Distribution of sweeps per step: entry k counts the steps that took
    /// [2^k, 2^(k+1)) sweeps (the last entry: 2^15 and more).
    std::array<std::uint64_t, 16> sweeps_histogram{};

    void
    add_step(unsigned int sweeps)
    {
      unsigned int k = 0;
      while (k + 1 < sweeps_histogram.size() && (2u << k) <= sweeps)
        ++k;
      ++sweeps_histogram[k];
    }

    double
    mean_sweeps_per_step() const
    {
      return steps ? double(total_sweeps) / steps : 0.0;
    }
  };

  /// How the bonds of a history rule fare: contacts counted over every step
  /// since the last reset_summary() (not part of the checkpoint).
  struct BondStatistics
  {
    std::uint64_t bonded_contacts = 0; ///< contacts of a bonded pair
    /// Of those, the ones past the break distance while their pair was
    /// pressed (last normal impulse compressive): bonds lost to the creep
    /// of a sliding pair's gap, not to a pull. AdhesionRule::held_bond
    /// keeps them.
    std::uint64_t lapsed_while_pressed = 0;
  };

  /// One line for the run log, e.g. "12000 steps, 210.3 sweeps/step (max
  /// 2000), 3 steps (0.025%) NOT converged (worst residuals 2e-4 mean,
  /// 4e-3 max), 310 neighbour rebuilds".
  std::string
  describe(const SolverSummary &summary);

  /// The non-empty bins of the sweeps-per-step histogram as
  /// "[lo,hi): share%" items, e.g. "[128,256): 61.2% [256,512): 38.8%".
  std::string
  describe_sweep_distribution(const SolverSummary &summary);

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
    /// @p rule calls "at contact" (with @p gap_tolerance). chi = 0 still
    /// runs the cohesive path (that is what the bit-identity test compares).
    void
    enable_adhesion(double       chi,
                    double       gap_tolerance,
                    AdhesionRule rule = AdhesionRule::gap_tolerance);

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
    double
    inertia(std::size_t body) const
    {
      return body_.inertia[body];
    }
    double
    disk_radius(std::size_t disk) const
    {
      return disk_.radius[disk];
    }
    std::size_t
    body_of_disk(std::size_t disk) const
    {
      return disk_.body[disk];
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

    // --- checkpoint ---------------------------------------------------
    /// Binary state (bodies, disks, neighbour pairs with their warm-start
    /// impulses, contacts, time, statistics, settings, effects). Loading it
    /// into an engine continues bit-identically.
    void
    save_state(std::ostream &out) const;
    void
    load_state(std::istream &in);

  private:
    /// What an NLGS update reads and writes of a body, in one record: a
    /// sweep visits the bodies in no particular order, and six separate
    /// arrays cost six cache lines per body (docs/performance.md, "One NLGS
    /// sweep").
    struct BodyState
    {
      double vx = 0, vy = 0, omega = 0;
      double inv_mass_x = 0, inv_mass_y = 0, inv_inertia = 0;
    };

    struct BodyArrays
    {
      std::vector<double>    x, y, angle;
      std::vector<BodyState> hot;
      std::vector<double>    x_mid, y_mid, angle_mid;
      std::vector<double>    mass, inertia;
      std::vector<double>    fx, fy, torque;
      /// One disk at zero offset, isotropic translation mobility: its
      /// contacts with another such body have W_nt = 0 exactly.
      std::vector<std::uint8_t> simple_disk;
      std::vector<std::uint8_t> is_cluster;
      std::vector<std::uint8_t> mobile; ///< some dof is force-driven

      /// @p f on each array and @p field on each BodyState member (as a
      /// pointer to member), in the checkpoint's order: the members are
      /// saved as the arrays they were before they were packed.
      template <typename F, typename G>
      void
      for_each(F &&f, G &&field);
    };

    struct DiskArrays
    {
      std::vector<std::uint32_t> body;
      std::vector<double>        radius, offset_x, offset_y;
      std::vector<double>        x, y;         ///< mid-step, wrapped
      std::vector<double>        ref_x, ref_y; ///< at the last pair build

      template <typename F>
      void
      for_each(F &&f);
    };

    /// Verlet pairs, sorted by (i, j); they carry the warm-start impulses
    /// and, under AdhesionRule::contact_history, the bond.
    struct PairArrays
    {
      std::vector<std::uint32_t> i, j;
      std::vector<double>        r_n, r_t;
      /// Smallest mid-step gap since the bond formed (<= 0); +infinity for
      /// an unbonded pair, -infinity for a bond broken inside the overlap.
      std::vector<double> bond_gap;
      /// The pairs in sweep order (SolverSettings::sweep_order).
      std::vector<std::uint32_t> order;

      template <typename F>
      void
      for_each(F &&f);
    };

    /// What an NLGS update reads and writes of a contact between two plain
    /// disks, in one 80-B record: one stream through memory instead of
    /// eleven arrays.
    struct ContactState
    {
      std::uint32_t a = 0, b = 0;
      double        nx = 0, ny = 0;
      double        a_t = 0, b_t = 0; ///< tangential lever-arm terms
      double        w_nn = 0, w_tt = 0;
      double approach = 0; ///< anticipated gap closure, see overlap_recovery
      double r_n = 0, r_t = 0;
    };
    /// What a general contact (a cluster or a body with direction-dependent
    /// mobility) adds: zero for two plain disks, and read only for the
    /// others, so that the disks' sweep streams 80 B per contact, not 112.
    struct ContactCoupling
    {
      double a_n = 0, b_n = 0; ///< normal lever-arm terms
      double w_nt = 0;
    };

    struct ContactArrays
    {
      std::vector<std::uint32_t>   pair;
      std::vector<ContactState>    hot;
      std::vector<ContactCoupling> coupling;
      std::vector<std::uint8_t>    general;
      std::vector<double>          cohesion; ///< f_c h (adhesion only)
      std::vector<double>          gap;

      /// @p f on each array and @p field(records, member) on each member of
      /// the two records, in the checkpoint's order (that of the arrays
      /// before the records were packed).
      template <typename F, typename G>
      void
      for_each(F &&f, G &&field);
    };

    /// Scratch of the conjugate-gradient acceleration, per contact: the
    /// last sweep's impulse change and the search direction.
    struct ConjugateState
    {
      double dr_n = 0, dr_t = 0, p_n = 0, p_t = 0;
    };
    /// Per body: the velocities before the sweep and the direction's
    /// velocity change M^-1 H^T p.
    struct BodyDirection
    {
      double vx = 0, vy = 0, w = 0; ///< before the sweep
      double px = 0, py = 0, pw = 0;

      void
      remember(const BodyState &v)
      {
        vx = v.vx;
        vy = v.vy;
        w  = v.omega;
      }
    };

    struct SweepResult
    {
      double      sum_dr2 = 0, max_dr2 = 0, sum_abs_rn = 0;
      std::size_t n_active = 0;
    };

    std::size_t
    add_body(const Eigen::Vector2d &position, double mass, double inertia);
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
    /// kept in conjugate_.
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
    template <bool adhesion>
    void
    solve_contact_problem();
    template <bool adhesion>
    bool
    iterate_plain(StepStatistics &stats);
    template <bool adhesion>
    bool
    iterate_conjugate(StepStatistics &stats);
    /// Moves every body by @p beta times its share of the search direction
    /// and updates that share to the last sweep's change plus the move.
    void
    correct_bodies(double beta);
    template <bool adhesion, bool gravity>
    void
    step_with();
    /// Whether a contact at mid-step @p gap pulls this step (adhesion on),
    /// given its pair's bond_gap.
    bool
    adheres(double gap, double bond_gap) const;
    /// Contact history or held bond: bonds are state of the pairs.
    bool
    bonds_have_history() const;
    /// The gap the Signorini condition lets contact @p gap close this step
    /// (approach = signorini_gap / (theta h)), given the bond_gap of a pair
    /// that pulls this step (unbonded otherwise).
    double
    signorini_gap(double gap, double bond_gap) const;
    /// BondStatistics of a contact whose pair is bonded (finite bond_gap).
    void
    count_bond(bool pulls, double last_r_n);
    void
    store_impulses();
    /// The contact-history state machine of one pair after the solve of
    /// contact @p k at mid-step @p gap.
    void
    update_bond(double &bond_gap, double gap, std::size_t k) const;
    void
    finish_positions();
    double
    wrap_x(double x) const;
    bool
    converged(const SweepResult &r, StepStatistics &stats) const;

    SolverSettings  settings_;
    bool            adhesion_on_            = false;
    double          chi_                    = 0;
    double          adhesion_gap_tolerance_ = 0;
    AdhesionRule    adhesion_rule_          = AdhesionRule::gap_tolerance;
    bool            gravity_on_             = false;
    Eigen::Vector2d gravity_{0, 0};

    double                      time_        = 0;
    bool                        pairs_valid_ = false;
    BodyArrays                  body_;
    DiskArrays                  disk_;
    PairArrays                  pair_;
    ContactArrays               contact_;
    std::vector<ConjugateState> conjugate_;      ///< not part of the state
    std::vector<BodyDirection>  body_direction_; ///< not part of the state
    StepStatistics              last_step_;
    SolverSummary               summary_;
    BondStatistics              bonds_; ///< not part of the state
  };
} // namespace cohflow::dem
