#pragma once

// The contact-dynamics engine's storage, structure-of-arrays: one
// contiguous array per quantity for bodies, disks, neighbour pairs and
// contacts, except what an NLGS update touches, which is packed into one
// record per body (BodyState) and per contact (ContactState, with the terms
// only a cluster's contacts need in ContactCoupling). Each array set walks
// its arrays in the engine checkpoint's order (for_each), which is the order
// of the arrays before the records were packed: the format does not depend
// on the packing.

#include <cstdint>
#include <vector>

namespace cohflow::dem::storage
{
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
  /// and the bond of an adhesion rule with memory.
  struct PairArrays
  {
    std::vector<std::uint32_t> i, j;
    std::vector<double>        r_n, r_t;
    /// Smallest mid-step gap since the bond formed (<= 0), unbonded or
    /// broken_bond (adhesion_rule.h).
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

  template <typename F, typename G>
  void
  BodyArrays::for_each(F &&f, G &&field)
  {
    for (auto *v : {&x, &y, &angle})
      f(*v);
    for (auto m : {&BodyState::vx, &BodyState::vy, &BodyState::omega})
      field(m);
    for (auto *v : {&x_mid, &y_mid, &angle_mid})
      f(*v);
    for (auto m : {&BodyState::inv_mass_x,
                   &BodyState::inv_mass_y,
                   &BodyState::inv_inertia})
      field(m);
    for (auto *v : {&mass, &inertia, &fx, &fy, &torque})
      f(*v);
    for (auto *v : {&simple_disk, &is_cluster, &mobile})
      f(*v);
  }

  template <typename F>
  void
  DiskArrays::for_each(F &&f)
  {
    f(body);
    for (auto *v : {&radius, &offset_x, &offset_y, &x, &y, &ref_x, &ref_y})
      f(*v);
  }

  template <typename F>
  void
  PairArrays::for_each(F &&f)
  {
    f(i);
    f(j);
    f(r_n);
    f(r_t);
    f(bond_gap);
    f(order);
  }

  template <typename F, typename G>
  void
  ContactArrays::for_each(F &&f, G &&field)
  {
    f(pair);
    field(hot, &ContactState::a);
    field(hot, &ContactState::b);
    field(hot, &ContactState::nx);
    field(hot, &ContactState::ny);
    field(coupling, &ContactCoupling::a_n);
    field(hot, &ContactState::a_t);
    field(coupling, &ContactCoupling::b_n);
    field(hot, &ContactState::b_t);
    field(hot, &ContactState::w_nn);
    field(coupling, &ContactCoupling::w_nt);
    field(hot, &ContactState::w_tt);
    field(hot, &ContactState::approach);
    f(cohesion);
    f(gap);
    field(hot, &ContactState::r_n);
    field(hot, &ContactState::r_t);
    f(general);
  }
} // namespace cohflow::dem::storage
