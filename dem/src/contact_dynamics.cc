#include <dem/contact_dynamics.h>
#include <dem/local_solver.h>
#include <dem/neighbour_list.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace cohflow::dem
{
  namespace
  {
    constexpr double theta = 0.5;
    constexpr double pi    = 3.14159265358979323846;

    double
    cross(double ax, double ay, double bx, double by)
    {
      return ax * by - ay * bx;
    }
  } // namespace

  using storage::BodyState;
  using storage::ContactCoupling;
  using storage::ContactState;

  ContactDynamics::ContactDynamics(const SolverSettings &settings)
    : settings_(settings)
  {
    if (!(settings.time_step > 0) || !(settings.tolerance > 0) ||
        settings.max_sweeps == 0 || settings.friction < 0 ||
        !(settings.neighbour_margin > settings.contact_alert) ||
        settings.contact_alert < 0 || !(settings.relaxation > 0) ||
        !(settings.overlap_recovery >= 0) ||
        !(settings.overlap_recovery <= 1) || !(settings.relaxation < 2))
      throw std::invalid_argument(
        "SolverSettings: need time_step > 0, tolerance > 0, max_sweeps > 0, "
        "friction >= 0, neighbour_margin > contact_alert >= 0, "
        "relaxation in (0, 2) and overlap_recovery in [0, 1]");
  }

  // ---------------------------------------------------------------- bodies

  std::size_t
  ContactDynamics::add_body(const Eigen::Vector2d &position,
                            double                 mass,
                            double                 inertia)
  {
    if (!(mass > 0) || !(inertia > 0))
      throw std::invalid_argument("a body needs a positive mass and inertia");
    const std::size_t id = n_bodies();
    body_.for_each([](auto &v) { v.emplace_back(); }, [](auto) {});
    body_.hot.emplace_back();
    body_.x[id]               = wrap_x(position.x());
    body_.y[id]               = position.y();
    body_.mass[id]            = mass;
    body_.inertia[id]         = inertia;
    body_.hot[id].inv_mass_x  = 1 / mass;
    body_.hot[id].inv_mass_y  = 1 / mass;
    body_.hot[id].inv_inertia = 1 / inertia;
    body_.mobile[id]          = 1;
    pairs_valid_              = false;
    return id;
  }

  std::size_t
  ContactDynamics::add_disk(const Eigen::Vector2d &position,
                            double                 radius,
                            double                 density)
  {
    const double m        = density * pi * radius * radius;
    const auto   id       = add_body(position, m, 0.5 * m * radius * radius);
    body_.simple_disk[id] = 1;
    disk_.for_each([](auto &v) { v.emplace_back(); });
    disk_.body.back()   = static_cast<std::uint32_t>(id);
    disk_.radius.back() = radius;
    return id;
  }

  std::size_t
  ContactDynamics::add_cluster(const Eigen::Vector2d              &position,
                               const std::vector<Eigen::Vector2d> &offsets,
                               const std::vector<double>          &radii,
                               double                              mass,
                               double                              inertia)
  {
    if (offsets.size() != radii.size() || offsets.empty())
      throw std::invalid_argument("add_cluster: one radius per offset");
    const auto id        = add_body(position, mass, inertia);
    body_.is_cluster[id] = 1;
    for (std::size_t k = 0; k < radii.size(); ++k)
      {
        disk_.for_each([](auto &v) { v.emplace_back(); });
        disk_.body.back()     = static_cast<std::uint32_t>(id);
        disk_.radius.back()   = radii[k];
        disk_.offset_x.back() = offsets[k].x();
        disk_.offset_y.back() = offsets[k].y();
      }
    return id;
  }

  void
  ContactDynamics::impose_velocity(std::size_t body, Dof dof, double velocity)
  {
    switch (dof)
      {
        case Dof::x:
          body_.hot[body].inv_mass_x = 0;
          body_.hot[body].vx         = velocity;
          break;
        case Dof::y:
          body_.hot[body].inv_mass_y = 0;
          body_.hot[body].vy         = velocity;
          break;
        case Dof::rotation:
          body_.hot[body].inv_inertia = 0;
          body_.hot[body].omega       = velocity;
          break;
      }
    const bool isotropic =
      body_.hot[body].inv_mass_x == body_.hot[body].inv_mass_y;
    body_.simple_disk[body] = body_.simple_disk[body] && isotropic;
    body_.mobile[body]      = body_.hot[body].inv_mass_x > 0 ||
                         body_.hot[body].inv_mass_y > 0 ||
                         body_.hot[body].inv_inertia > 0;
    pairs_valid_ = false;
  }

  void
  ContactDynamics::set_velocity(std::size_t            body,
                                const Eigen::Vector2d &v,
                                double                 omega)
  {
    body_.hot[body].vx    = v.x();
    body_.hot[body].vy    = v.y();
    body_.hot[body].omega = omega;
  }

  void
  ContactDynamics::set_external_force(std::size_t            body,
                                      const Eigen::Vector2d &f,
                                      double                 torque)
  {
    body_.fx[body]     = f.x();
    body_.fy[body]     = f.y();
    body_.torque[body] = torque;
  }

  void
  ContactDynamics::enable_gravity(const Eigen::Vector2d &g)
  {
    gravity_on_ = true;
    gravity_    = g;
  }

  void
  ContactDynamics::enable_adhesion(double chi, double range, AdhesionRule rule)
  {
    if (chi < 0 || range < 0)
      throw std::invalid_argument("enable_adhesion: chi and range >= 0");
    adhesion_law(rule); // throws for a rule without a row
    adhesion_on_    = true;
    chi_            = chi;
    adhesion_range_ = range;
    adhesion_rule_  = rule;
  }

  std::vector<std::string>
  ContactDynamics::active_effects() const
  {
    std::vector<std::string> effects;
    std::ostringstream       s;
    s << "contact: Signorini-Coulomb, zero restitution, mu = "
      << settings_.friction;
    effects.push_back(s.str());
    if (adhesion_on_)
      {
        s.str("");
        s << "adhesion at contact: f_c = 2 pi chi sqrt(Ri Rj), chi = " << chi_
          << ", rule: " << name_of(adhesion_rule_) << ", "
          << adhesion_law(adhesion_rule_).range_meaning() << " "
          << adhesion_range_;
        effects.push_back(s.str());
      }
    if (gravity_on_)
      {
        s.str("");
        s << "gravity: (" << gravity_.x() << ", " << gravity_.y() << ")";
        effects.push_back(s.str());
      }
    if (settings_.periodic_width > 0)
      {
        s.str("");
        s << "periodic in x, width " << settings_.periodic_width;
        effects.push_back(s.str());
      }
    std::size_t imposed = 0, clusters = 0;
    for (std::size_t b = 0; b < n_bodies(); ++b)
      {
        imposed += (body_.hot[b].inv_mass_x == 0) +
                   (body_.hot[b].inv_mass_y == 0) +
                   (body_.hot[b].inv_inertia == 0);
        clusters += body_.is_cluster[b];
      }
    s.str("");
    s << "bodies: " << n_bodies() << " (" << clusters << " clusters), "
      << imposed << " velocity-driven dofs";
    effects.push_back(s.str());
    return effects;
  }

  double
  ContactDynamics::wrap_x(double x) const
  {
    const double L = settings_.periodic_width;
    if (L > 0)
      {
        x -= L * std::floor(x / L);
        if (x >= L) // rounding of a tiny negative x
          x -= L;
      }
    return x;
  }

  // ------------------------------------------------------------ time step

  void
  ContactDynamics::predict_midpoint()
  {
    const double h = settings_.time_step * (1 - theta);
    for (std::size_t b = 0; b < n_bodies(); ++b)
      {
        body_.x_mid[b]     = body_.x[b] + h * body_.hot[b].vx;
        body_.y_mid[b]     = body_.y[b] + h * body_.hot[b].vy;
        body_.angle_mid[b] = body_.angle[b] + h * body_.hot[b].omega;
      }
    update_disk_positions();
  }

  std::pair<double, double>
  ContactDynamics::rotated_offset(std::size_t d) const
  {
    const auto b = disk_.body[d];
    if (!body_.is_cluster[b])
      return {0.0, 0.0};
    const double angle = body_.angle_mid[b];
    if (angle == 0)
      return {disk_.offset_x[d], disk_.offset_y[d]};
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * disk_.offset_x[d] - s * disk_.offset_y[d],
            s * disk_.offset_x[d] + c * disk_.offset_y[d]};
  }

  void
  ContactDynamics::update_disk_positions()
  {
    for (std::size_t d = 0; d < n_disks(); ++d)
      {
        const auto b        = disk_.body[d];
        const auto [ox, oy] = rotated_offset(d);
        disk_.x[d]          = wrap_x(body_.x_mid[b] + ox);
        disk_.y[d]          = body_.y_mid[b] + oy;
      }
  }

  bool
  ContactDynamics::neighbour_list_is_stale() const
  {
    if (!pairs_valid_)
      return true;
    const double limit2 =
      0.25 * settings_.neighbour_margin * settings_.neighbour_margin;
    for (std::size_t d = 0; d < n_disks(); ++d)
      {
        const double dx =
          minimum_image(disk_.x[d] - disk_.ref_x[d], settings_.periodic_width);
        const double dy = disk_.y[d] - disk_.ref_y[d];
        if (dx * dx + dy * dy > limit2)
          return true;
      }
    return false;
  }

  void
  ContactDynamics::rebuild_neighbour_list()
  {
    const PairSearchInput input{disk_.x,
                                disk_.y,
                                disk_.radius,
                                disk_.body,
                                body_.mobile,
                                settings_.neighbour_margin,
                                settings_.periodic_width};
    const auto            found = find_pairs_with_cell_list(input);

    // Carry the warm-start impulses over by a merge of the sorted lists.
    storage::PairArrays next;
    std::size_t         old = 0;
    for (const auto &p : found)
      {
        while (
          old < pair_.i.size() &&
          (pair_.i[old] < p.i || (pair_.i[old] == p.i && pair_.j[old] < p.j)))
          ++old;
        const bool kept =
          old < pair_.i.size() && pair_.i[old] == p.i && pair_.j[old] == p.j;
        next.i.push_back(p.i);
        next.j.push_back(p.j);
        next.r_n.push_back(kept ? pair_.r_n[old] : 0.0);
        next.r_t.push_back(kept ? pair_.r_t[old] : 0.0);
        next.bond_gap.push_back(kept ? pair_.bond_gap[old] : unbonded);
      }
    pair_ = std::move(next);
    order_pairs();
    disk_.ref_x  = disk_.x;
    disk_.ref_y  = disk_.y;
    pairs_valid_ = true;
  }

  void
  ContactDynamics::set_sweep_order(SweepOrder order)
  {
    if (order == settings_.sweep_order)
      return;
    settings_.sweep_order = order;
    order_pairs();
  }

  void
  ContactDynamics::order_pairs()
  {
    auto &order = pair_.order;
    order.resize(pair_.i.size());
    std::iota(order.begin(), order.end(), 0u);
    if (settings_.sweep_order == SweepOrder::by_index)
      return;
    std::vector<double> height(order.size());
    for (std::size_t p = 0; p < order.size(); ++p)
      height[p] = disk_.y[pair_.i[p]] + disk_.y[pair_.j[p]];
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) {
      return height[a] < height[b];
    });
  }

  template <bool gravity>
  void
  ContactDynamics::compute_free_velocity()
  {
    const double h = settings_.time_step;
    for (std::size_t b = 0; b < n_bodies(); ++b)
      {
        double fx = body_.fx[b], fy = body_.fy[b];
        if constexpr (gravity)
          {
            fx += body_.mass[b] * gravity_.x();
            fy += body_.mass[b] * gravity_.y();
          }
        body_.hot[b].vx += h * body_.hot[b].inv_mass_x * fx;
        body_.hot[b].vy += h * body_.hot[b].inv_mass_y * fy;
        body_.hot[b].omega += h * body_.hot[b].inv_inertia * body_.torque[b];
      }
  }

  double
  ContactDynamics::closing_speed(std::size_t a,
                                 std::size_t b,
                                 double      dx,
                                 double      dy,
                                 double      dist) const
  {
    const double w = -((body_.hot[b].vx - body_.hot[a].vx) * dx +
                       (body_.hot[b].vy - body_.hot[a].vy) * dy) /
                     dist;
    return std::max(0.0, w);
  }

  ContactDynamics::ContactFrame
  ContactDynamics::frame(std::size_t i,
                         std::size_t j,
                         double      nx,
                         double      ny) const
  {
    const double tx = -ny, ty = nx;
    const auto   a = disk_.body[i], b = disk_.body[j];
    const double ri = disk_.radius[i], rj = disk_.radius[j];
    // Lever arms from each body's centre to the contact point; exact zeros
    // for plain disks so that their W_nt is exactly zero.
    ContactFrame f{0, ri, 0, -rj, {}, false};
    if (body_.is_cluster[a])
      {
        const auto [ox, oy] = rotated_offset(i);
        f.a_n               = cross(ox + ri * nx, oy + ri * ny, nx, ny);
        f.a_t               = cross(ox + ri * nx, oy + ri * ny, tx, ty);
      }
    if (body_.is_cluster[b])
      {
        const auto [ox, oy] = rotated_offset(j);
        f.b_n               = cross(ox - rj * nx, oy - rj * ny, nx, ny);
        f.b_t               = cross(ox - rj * nx, oy - rj * ny, tx, ty);
      }
    f.general = !(body_.simple_disk[a] && body_.simple_disk[b]);
    if (!f.general)
      {
        const double m = body_.hot[a].inv_mass_x + body_.hot[b].inv_mass_x;
        f.w            = {m,
                          0,
                          m + body_.hot[a].inv_inertia * ri * ri +
                            body_.hot[b].inv_inertia * rj * rj};
        return f;
      }
    const auto block = [&](std::size_t body, double ln, double lt) {
      const double mx = body_.hot[body].inv_mass_x;
      const double my = body_.hot[body].inv_mass_y;
      const double jj = body_.hot[body].inv_inertia;
      return LocalDelassus{mx * nx * nx + my * ny * ny + jj * ln * ln,
                           mx * nx * tx + my * ny * ty + jj * ln * lt,
                           mx * tx * tx + my * ty * ty + jj * lt * lt};
    };
    const auto wa = block(a, f.a_n, f.a_t), wb = block(b, f.b_n, f.b_t);
    f.w = {wa.nn + wb.nn, wa.nt + wb.nt, wa.tt + wb.tt};
    return f;
  }

  template <bool adhesion>
  void
  ContactDynamics::build_contacts()
  {
    contact_.for_each([](auto &v) { v.clear(); },
                      [](auto &records, auto) { records.clear(); });
    const double h        = settings_.time_step;
    const double fc_scale = 2 * pi * chi_ * h;
    // Consulted once per contact here, never in the sweep.
    [[maybe_unused]] const AdhesionLaw &law = adhesion_law(adhesion_rule_);
    for (const std::uint32_t p : pair_.order)
      {
        const auto   i = pair_.i[p], j = pair_.j[p];
        const double dx =
          minimum_image(disk_.x[j] - disk_.x[i], settings_.periodic_width);
        const double dy   = disk_.y[j] - disk_.y[i];
        const double dist = std::sqrt(dx * dx + dy * dy);
        const double ri = disk_.radius[i], rj = disk_.radius[j];
        const double gap = dist - ri - rj;
        const auto   a = disk_.body[i], b = disk_.body[j];
        if (gap >= settings_.contact_alert &&
            gap >=
              settings_.contact_alert + h * closing_speed(a, b, dx, dy, dist))
          {
            pair_.r_n[p] = pair_.r_t[p] = 0; // no stale warm start later
            pair_.bond_gap[p]           = unbonded;
            continue;
          }
        const double nx = dx / dist, ny = dy / dist;
        const auto   f = frame(i, j, nx, ny);
        // The gap the Signorini condition lets the pair close this step:
        // an overlap stays (or loses the recovery's share), unless the
        // adhesion rule measures a pulling pair from elsewhere.
        double signorini_gap = gap > 0 ? gap : settings_.overlap_recovery * gap;
        bool   pulls         = false;
        if constexpr (adhesion)
          {
            const double bond_gap = pair_.bond_gap[p];
            pulls                 = law.pulls(gap, bond_gap, adhesion_range_);
            if (std::isfinite(bond_gap))
              count_bond(pulls, pair_.r_n[p]);
            if (pulls)
              signorini_gap = law.signorini_gap(gap, bond_gap, signorini_gap);
          }
        contact_.pair.push_back(static_cast<std::uint32_t>(p));
        contact_.hot.push_back({a,
                                b,
                                nx,
                                ny,
                                f.a_t,
                                f.b_t,
                                f.w.nn,
                                f.w.tt,
                                signorini_gap / (theta * h),
                                pair_.r_n[p],
                                pair_.r_t[p]});
        contact_.coupling.push_back({f.a_n, f.b_n, f.w.nt});
        contact_.general.push_back(f.general);
        contact_.gap.push_back(gap);
        if constexpr (adhesion)
          contact_.cohesion.push_back(pulls ? fc_scale * std::sqrt(ri * rj) :
                                              0.0);
      }
  }

  void
  ContactDynamics::count_bond(bool pulls, double last_r_n)
  {
    ++bonds_.bonded_contacts;
    if (!pulls && last_r_n > 0)
      ++bonds_.lapsed_while_pressed;
  }

  void
  ContactDynamics::store_impulses()
  {
    const AdhesionLaw &law = adhesion_law(adhesion_rule_);
    for (std::size_t k = 0; k < n_contacts(); ++k)
      {
        const auto p = contact_.pair[k];
        pair_.r_n[p] = contact_.hot[k].r_n;
        pair_.r_t[p] = contact_.hot[k].r_t;
        if (adhesion_on_)
          {
            // Compressed or pulling: what makes (or keeps) a bond.
            const bool held =
              contact_.hot[k].r_n > 0 || contact_.cohesion[k] > 0;
            pair_.bond_gap[p] =
              law.bond_after_step(pair_.bond_gap[p], contact_.gap[k], held);
          }
      }
  }

  void
  ContactDynamics::finish_positions()
  {
    const double h = settings_.time_step * theta;
    for (std::size_t b = 0; b < n_bodies(); ++b)
      {
        body_.x[b]     = wrap_x(body_.x_mid[b] + h * body_.hot[b].vx);
        body_.y[b]     = body_.y_mid[b] + h * body_.hot[b].vy;
        body_.angle[b] = body_.angle_mid[b] + h * body_.hot[b].omega;
      }
    time_ += settings_.time_step;
  }

  void
  ContactDynamics::prepare_contact_problem()
  {
    predict_midpoint();
    last_step_.rebuilt_neighbours = neighbour_list_is_stale();
    if (last_step_.rebuilt_neighbours)
      {
        rebuild_neighbour_list();
        ++summary_.neighbour_rebuilds;
      }
    if (gravity_on_)
      compute_free_velocity<true>();
    else
      compute_free_velocity<false>();
    if (adhesion_on_)
      build_contacts<true>();
    else
      build_contacts<false>();
    apply_warm_start();
  }

  void
  ContactDynamics::step()
  {
    prepare_contact_problem();
    solve_contact_problem();
    store_impulses();
    finish_positions();
  }

  // -------------------------------------------------------------- output

  Snapshot
  ContactDynamics::snapshot() const
  {
    Snapshot s;
    s.time              = time_;
    s.cell_width        = settings_.periodic_width;
    const std::size_t n = n_disks();
    s.position.resize(n);
    s.velocity.resize(n);
    s.radius = disk_.radius;
    s.omega.resize(n);
    s.is_wall.resize(n);
    for (std::size_t d = 0; d < n; ++d)
      {
        const auto b  = disk_.body[d];
        double     ox = 0, oy = 0;
        if (body_.is_cluster[b])
          {
            const double c  = std::cos(body_.angle[b]),
                         sn = std::sin(body_.angle[b]);
            ox              = c * disk_.offset_x[d] - sn * disk_.offset_y[d];
            oy              = sn * disk_.offset_x[d] + c * disk_.offset_y[d];
          }
        s.position[d] = {wrap_x(body_.x[b] + ox), body_.y[b] + oy};
        s.velocity[d] = {body_.hot[b].vx - body_.hot[b].omega * oy,
                         body_.hot[b].vy + body_.hot[b].omega * ox};
        s.omega[d]    = body_.hot[b].omega;
        s.is_wall[d]  = body_.is_cluster[b];
      }
    const double h = settings_.time_step;
    s.contacts.reserve(n_contacts());
    for (std::size_t k = 0; k < n_contacts(); ++k)
      {
        ContactRecord c;
        c.i      = pair_.i[contact_.pair[k]];
        c.j      = pair_.j[contact_.pair[k]];
        c.normal = {contact_.hot[k].nx, contact_.hot[k].ny};
        const double dist =
          contact_.gap[k] + disk_.radius[c.i] + disk_.radius[c.j];
        c.branch = dist * c.normal;
        c.f_n    = contact_.hot[k].r_n / h;
        c.f_t    = contact_.hot[k].r_t / h;
        c.gap    = contact_.gap[k];
        s.contacts.push_back(c);
      }
    return s;
  }

  double
  ContactDynamics::kinetic_energy() const
  {
    double e = 0;
    for (std::size_t b = 0; b < n_bodies(); ++b)
      {
        if (body_.hot[b].inv_mass_x > 0)
          e += body_.mass[b] * body_.hot[b].vx * body_.hot[b].vx;
        if (body_.hot[b].inv_mass_y > 0)
          e += body_.mass[b] * body_.hot[b].vy * body_.hot[b].vy;
        if (body_.hot[b].inv_inertia > 0)
          e += body_.inertia[b] * body_.hot[b].omega * body_.hot[b].omega;
      }
    return 0.5 * e;
  }

  double
  ContactDynamics::max_overlap() const
  {
    double overlap = 0;
    for (const double g : contact_.gap)
      overlap = std::max(overlap, -g);
    return overlap;
  }

  MemoryUse
  ContactDynamics::memory_use() const
  {
    auto      &self  = const_cast<ContactDynamics &>(*this);
    const auto bytes = [](auto &arrays) {
      double total = 0;
      arrays.for_each([&](auto &v) { total += sizeof(v[0]); });
      return total;
    };
    MemoryUse m;
    m.bytes_per_body = sizeof(BodyState);
    self.body_.for_each([&](auto &v) { m.bytes_per_body += sizeof(v[0]); },
                        [](auto) {});
    m.bytes_per_disk    = bytes(self.disk_);
    m.bytes_per_pair    = bytes(self.pair_);
    m.bytes_per_contact = sizeof(ContactState) + sizeof(ContactCoupling);
    self.contact_.for_each([&](
                             auto &v) { m.bytes_per_contact += sizeof(v[0]); },
                           [](auto &, auto) {});
    if (settings_.acceleration == Acceleration::conjugate_gradient)
      {
        m.bytes_per_body += ConjugateGradient::bytes_per_body();
        m.bytes_per_contact += ConjugateGradient::bytes_per_contact();
      }
    return m;
  }
} // namespace cohflow::dem
