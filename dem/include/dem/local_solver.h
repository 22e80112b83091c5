#pragma once

// The exact 2D Signorini–Coulomb solver of one contact, at velocity level,
// with impulses as unknowns (docs/dem_engine.md, "Local solver").
//
// Notation: the contact's local relative velocity after the step is
//   u = q + W r,
// with q the local velocity caused by everything except this contact's own
// impulse r = (r_n, r_t) and W the 2x2 local Delassus block. The law is
//   Signorini:  r_n >= 0, u_n >= 0, r_n u_n = 0,
//   Coulomb:    |r_t| <= mu r_n; if |r_t| < mu r_n then u_t = 0,
//               else r_t = -mu r_n sign(u_t).
// Adhesion shifts the graph: with c = f_c h, the standard law holds for
// r' = r + c e_n, i.e. tension down to -c and Coulomb threshold mu (r_n + c).

#include <cmath>
#include <initializer_list>

namespace cohflow::dem
{
  /// Local impulse (normal, tangential).
  struct LocalImpulse
  {
    double n = 0;
    double t = 0;
  };

  /// Symmetric local Delassus block.
  struct LocalDelassus
  {
    double nn = 0;
    double nt = 0;
    double tt = 0;
  };

  /// Two free disks: W_nt = 0, so the normal and tangential problems
  /// decouple and the solution is closed form.
  inline LocalImpulse
  solve_diagonal_contact(const double         q_n,
                         const double         q_t,
                         const LocalDelassus &w,
                         const double         mu)
  {
    if (q_n >= 0)
      return {0, 0};
    const double r_n   = -q_n / w.nn;
    const double bound = mu * r_n;
    double       r_t   = -q_t / w.tt;
    r_t                = r_t > bound ? bound : (r_t < -bound ? -bound : r_t);
    return {r_n, r_t};
  }

  /// General 2x2 block (contacts with a wall cluster or a body with
  /// direction-dependent mobility, W_nt != 0): open, stick, or slide on the
  /// side of the cone the stick solution violates.
  inline LocalImpulse
  solve_general_contact(const double         q_n,
                        const double         q_t,
                        const LocalDelassus &w,
                        const double         mu)
  {
    if (q_n >= 0)
      return {0, 0};
    const double det    = w.nn * w.tt - w.nt * w.nt;
    const double r_n_st = (-w.tt * q_n + w.nt * q_t) / det;
    const double r_t_st = (w.nt * q_n - w.nn * q_t) / det;
    if (r_n_st >= 0 && std::abs(r_t_st) <= mu * r_n_st)
      return {r_n_st, r_t_st};

    // Slide with r_t = s mu r_n; u_n = 0 gives r_n = -q_n / (W_nn + s mu W_nt);
    // admissible if r_n >= 0 and the slip u_t opposes r_t.
    const double first_side = r_t_st >= 0 ? 1.0 : -1.0;
    for (const double s : {first_side, -first_side})
      {
        const double denominator = w.nn + s * mu * w.nt;
        if (denominator <= 0)
          continue;
        const double r_n = -q_n / denominator;
        const double r_t = s * mu * r_n;
        const double u_t = q_t + w.nt * r_n + w.tt * r_t;
        if (s * u_t <= 0)
          return {r_n, r_t};
      }
    // Not reached for a positive definite W with mu |W_nt| < W_nn; keep
    // the contact closed normally without friction rather than open.
    return {-q_n / w.nn, 0};
  }

  /// Closest admissible impulse in the (shifted) Coulomb cone
  /// r_n >= -c, |r_t| <= mu (r_n + c), for over-relaxed iterations.
  inline LocalImpulse
  project_on_cone(const LocalImpulse r, const double mu, const double c)
  {
    const double x_n = r.n + c, abs_t = std::abs(r.t);
    // x_n >= 0 first: with mu = 0, 0 <= mu * x_n holds for x_n = -0.0 < 0
    // too, and a pull beyond the adhesive limit would pass as inside.
    if (x_n >= 0 && abs_t <= mu * x_n)
      return r; // inside
    if (mu * abs_t <= -x_n)
      return {-c, 0.0}; // in the polar cone: the apex
    const double along = (x_n + mu * abs_t) / (1 + mu * mu);
    return {along - c, (r.t >= 0 ? mu : -mu) * along};
  }

  /// The adhesive law by graph shift: solve the standard law for r' = r + c
  /// with q' = q - c W e_n, then r = r' - c. With c = 0 every operation is
  /// exact, so the result equals the non-adhesive solver bit for bit.
  template <bool general>
  inline LocalImpulse
  solve_adhesive_contact(const double         q_n,
                         const double         q_t,
                         const LocalDelassus &w,
                         const double         mu,
                         const double         c)
  {
    const double qs_n = q_n - c * w.nn;
    const double qs_t = q_t - c * w.nt;
    LocalImpulse r    = general ? solve_general_contact(qs_n, qs_t, w, mu) :
                                  solve_diagonal_contact(qs_n, qs_t, w, mu);
    r.n -= c;
    return r;
  }
} // namespace cohflow::dem
