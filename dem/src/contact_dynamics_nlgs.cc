// The contact problem's solution: nonlinear Gauss-Seidel sweeps over the
// contacts the build wrote (ContactDynamics::build_contacts), optionally
// accelerated (ConjugateGradient), to the QM/16 criterion.

#include <dem/contact_dynamics.h>
#include <dem/local_solver.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace cohflow::dem
{
  using storage::BodyState;
  using storage::ContactCoupling;
  using storage::ContactState;

  template <bool general>
  inline ContactDynamics::ContactGeometry
  ContactDynamics::geometry(std::size_t k) const
  {
    const ContactState &c = contact_.hot[k];
    if constexpr (general)
      {
        const ContactCoupling &e = contact_.coupling[k];
        return {c.a, c.b, c.nx, c.ny, e.a_n, c.a_t, e.b_n, c.b_t};
      }
    else
      return {c.a, c.b, c.nx, c.ny, 0.0, c.a_t, 0.0, c.b_t};
  }

  template <bool general>
  inline void
  ContactDynamics::apply_impulse(const ContactGeometry &g,
                                 double                 dr_n,
                                 double                 dr_t)
  {
    const double px = dr_n * g.nx - dr_t * g.ny; // dr_n n + dr_t t
    const double py = dr_n * g.ny + dr_t * g.nx;
    BodyState   &va = body_.hot[g.a], &vb = body_.hot[g.b];
    vb.vx += vb.inv_mass_x * px;
    vb.vy += vb.inv_mass_y * py;
    vb.omega +=
      vb.inv_inertia * (general ? g.b_n * dr_n + g.b_t * dr_t : g.b_t * dr_t);
    va.vx -= va.inv_mass_x * px;
    va.vy -= va.inv_mass_y * py;
    va.omega -=
      va.inv_inertia * (general ? g.a_n * dr_n + g.a_t * dr_t : g.a_t * dr_t);
  }

  template <bool adhesion, bool record>
  ContactDynamics::SweepResult
  ContactDynamics::sweep(bool forward, double beta)
  {
    const SweepFactors f{settings_.friction, settings_.relaxation, beta};
    return f.omega != 1.0 ? sweep<adhesion, record, true>(forward, f) :
                            sweep<adhesion, record, false>(forward, f);
  }

  template <bool adhesion, bool record, bool relaxed>
  ContactDynamics::SweepResult
  ContactDynamics::sweep(bool forward, const SweepFactors &f)
  {
    // A local copy: the velocity stores could alias f and force reloads.
    const SweepFactors   factors = f;
    SweepResult          result;
    const std::ptrdiff_t n    = n_contacts();
    const std::ptrdiff_t step = forward ? 1 : -1;
    const std::ptrdiff_t end  = forward ? n : -1;
    for (std::ptrdiff_t k = forward ? 0 : n - 1; k != end; k += step)
      // Most contacts are between two plain disks; the wall contacts are
      // the exception (laid out off the straight path).
      if (__builtin_expect(contact_.general[k], 0))
        update_contact<adhesion, record, relaxed, true>(k, factors, result);
      else
        update_contact<adhesion, record, relaxed, false>(k, factors, result);
    return result;
  }

  namespace
  {
    /// x != 0 || y != 0, exactly (a NaN is not zero), in one integer test
    /// instead of two NaN-aware comparisons: both are zeros iff their bits,
    /// the signs left out, are all zero.
    inline bool
    either_nonzero(double x, double y)
    {
      std::uint64_t a, b;
      std::memcpy(&a, &x, sizeof a);
      std::memcpy(&b, &y, sizeof b);
      return ((a | b) << 1) != 0;
    }
  } // namespace

  // With general == false (two plain disks) a_n = b_n = W_nt = 0 exactly, and
  // the terms they multiply are left out: they add only signed zeros.
  template <bool adhesion, bool record, bool relaxed, bool general>
  inline void
  ContactDynamics::update_contact(std::size_t         k,
                                  const SweepFactors &f,
                                  SweepResult        &result)
  {
    // Everything about contact k is read once into registers: the velocity
    // updates below could alias the contact arrays otherwise.
    const double          mu = f.mu, omega = f.omega, beta = f.beta;
    const ContactState   &c  = contact_.hot[k];
    const ContactGeometry g  = geometry<general>(k);
    const BodyState      &va = body_.hot[g.a], &vb = body_.hot[g.b];
    const double          dvx = vb.vx - va.vx, dvy = vb.vy - va.vy;
    // The general path keeps the former order of the sums (same rounding).
    const double u_n = general ? dvx * g.nx + dvy * g.ny + vb.omega * g.b_n -
                                   va.omega * g.a_n + c.approach :
                                 dvx * g.nx + dvy * g.ny + c.approach;
    const double u_t =
      -dvx * g.ny + dvy * g.nx + vb.omega * g.b_t - va.omega * g.a_t;
    const LocalDelassus w{c.w_nn,
                          general ? contact_.coupling[k].w_nt : 0.0,
                          c.w_tt};
    double              r_n = c.r_n, r_t = c.r_t;
    if constexpr (record)
      {
        // This contact's share of the pending conjugate correction (the
        // bodies got theirs before the sweep).
        conjugate_.correct_contact(k, beta, r_n, r_t);
      }
    const double q_n = u_n - (general ? w.nn * r_n + w.nt * r_t : w.nn * r_n);
    // Without W_nt r_n, q_t is +0 where it was -0 - (+0 + -0) = -0, when
    // u_t = r_t = -0: the only result the left-out zeros can change is the
    // sign of a zero r_t, in scenes at exact rest (review; none of the tests).
    const double q_t = u_t - (general ? w.nt * r_n + w.tt * r_t : w.tt * r_t);
    LocalImpulse r;
    if constexpr (adhesion)
      r =
        solve_adhesive_contact<general>(q_n, q_t, w, mu, contact_.cohesion[k]);
    else if constexpr (general)
      r = solve_general_contact(q_n, q_t, w, mu);
    else
      r = solve_diagonal_contact(q_n, q_t, w, mu);
    if constexpr (relaxed)
      {
        const double f_c = adhesion ? contact_.cohesion[k] : 0.0;
        r                = project_on_cone(
          {r_n + omega * (r.n - r_n), r_t + omega * (r.t - r_t)}, mu, f_c);
      }
    const double dr_n = r.n - r_n, dr_t = r.t - r_t;
    if constexpr (record)
      {
        conjugate_.record_change(k, dr_n, dr_t);
        contact_.hot[k].r_n = r_n; // corrected, even if the sweep
        contact_.hot[k].r_t = r_t; // leaves it
      }
    // An unchanged contact would add +0 to both statistics: it is skipped.
    if (either_nonzero(dr_n, dr_t))
      {
        apply_impulse<general>(g, dr_n, dr_t);
        contact_.hot[k].r_n = r.n;
        contact_.hot[k].r_t = r.t;
        const double dr2    = dr_n * dr_n + dr_t * dr_t;
        result.sum_dr2 += dr2;
        result.max_dr2 = std::max(result.max_dr2, dr2);
      }
    if constexpr (adhesion)
      {
        if (either_nonzero(r.n, r.t))
          {
            ++result.n_active;
            result.sum_abs_rn += std::abs(r.n);
          }
      }
    else
      {
        // Without adhesion r_n >= 0 (or -0) and |r_t| <= mu r_n: active iff
        // r_n > 0, and adding the zeros of the others leaves the sum as it
        // was, bit for bit: no branch.
        result.n_active += r.n > 0;
        result.sum_abs_rn += r.n;
      }
  }

  bool
  ContactDynamics::converged(const SweepResult &r, StepStatistics &stats) const
  {
    stats.n_active = r.n_active;
    if (r.n_active == 0)
      {
        stats.mean_residual = stats.max_residual = 0;
        return r.sum_dr2 == 0;
      }
    const double mean_r = r.sum_abs_rn / r.n_active;
    if (!(mean_r > 0)) // zero, or NaN (a NaN impulse is in the sum)
      {
        stats.mean_residual = stats.max_residual =
          std::isnan(mean_r) ? mean_r : 0.0;
        return r.sum_dr2 == 0;
      }
    stats.mean_residual = std::sqrt(r.sum_dr2 / r.n_active) / mean_r;
    stats.max_residual  = std::sqrt(r.max_dr2) / mean_r;
    return stats.mean_residual < settings_.tolerance &&
           stats.max_residual <
             settings_.max_to_mean_ratio * settings_.tolerance;
  }

  template <bool adhesion>
  bool
  ContactDynamics::iterate_plain(StepStatistics &stats)
  {
    for (unsigned int s = 0; s < settings_.max_sweeps; ++s)
      {
        const bool forward = !settings_.alternate_directions || s % 2 == 0;
        stats.sweeps       = s + 1;
        if (converged(sweep<adhesion>(forward), stats))
          return true;
      }
    return false;
  }

  // The acceleration's bookkeeping is ConjugateGradient's
  // (conjugate_gradient.h); the contacts take their share of its correction
  // within the sweep (update_contact with record).
  template <bool adhesion>
  bool
  ContactDynamics::iterate_conjugate(StepStatistics &stats)
  {
    conjugate_.start(body_.hot, n_contacts());
    double beta = 0;
    for (unsigned int s = 0; s < settings_.max_sweeps; ++s)
      {
        const bool forward = !settings_.alternate_directions || s % 2 == 0;
        stats.sweeps       = s + 1;
        const auto result  = sweep<adhesion, true>(forward, beta);
        if (converged(result, stats))
          return true;
        // Out of sweeps: end on this sweep's output (a correction now would
        // move the bodies and never reach the contacts).
        if (s + 1 == settings_.max_sweeps)
          break;
        beta = conjugate_.next_beta(result.sum_dr2);
        conjugate_.correct_bodies(beta, body_.hot);
      }
    return false;
  }

  template <bool adhesion>
  bool
  ContactDynamics::iterate(StepStatistics &stats)
  {
    return settings_.acceleration == Acceleration::conjugate_gradient ?
             iterate_conjugate<adhesion>(stats) :
             iterate_plain<adhesion>(stats);
  }

  void
  ContactDynamics::solve_contact_problem()
  {
    StepStatistics stats;
    stats.n_contacts         = n_contacts();
    stats.rebuilt_neighbours = last_step_.rebuilt_neighbours;
    stats.converged =
      adhesion_on_ ? iterate<true>(stats) : iterate<false>(stats);
    last_step_ = stats;
    ++summary_.steps;
    summary_.total_sweeps += stats.sweeps;
    summary_.add_step(stats.sweeps);
    summary_.max_sweeps_in_a_step =
      std::max(summary_.max_sweeps_in_a_step, stats.sweeps);
    if (!stats.converged)
      {
        ++summary_.steps_not_converged;
        summary_.worst_mean_residual =
          std::max(summary_.worst_mean_residual, stats.mean_residual);
        summary_.worst_max_residual =
          std::max(summary_.worst_max_residual, stats.max_residual);
      }
  }

  void
  ContactDynamics::apply_warm_start()
  {
    for (std::size_t k = 0; k < n_contacts(); ++k)
      if (contact_.hot[k].r_n != 0 || contact_.hot[k].r_t != 0)
        apply_impulse<true>(geometry(k),
                            contact_.hot[k].r_n,
                            contact_.hot[k].r_t);
  }

  double
  ContactDynamics::sweep_once()
  {
    StepStatistics stats;
    const auto     r = adhesion_on_ ? sweep<true>(true) : sweep<false>(true);
    converged(r, stats);
    return stats.mean_residual;
  }
} // namespace cohflow::dem
