#include <dem/conjugate_gradient.h>

namespace cohflow::dem
{
  void
  ConjugateGradient::start(const std::vector<storage::BodyState> &bodies,
                           std::size_t                            n_contacts)
  {
    contacts_.assign(n_contacts, Direction());
    bodies_.assign(bodies.size(), BodyDirection());
    for (std::size_t b = 0; b < bodies.size(); ++b)
      bodies_[b].remember(bodies[b]);
    previous_sum_dr2_ = 0;
  }

  double
  ConjugateGradient::next_beta(double sum_dr2)
  {
    double beta = previous_sum_dr2_ > 0 ? sum_dr2 / previous_sum_dr2_ : 0.0;
    beta        = beta <= 1 ? beta : 0.0;
    previous_sum_dr2_ = sum_dr2;
    return beta;
  }

  void
  ConjugateGradient::correct_bodies(double                           beta,
                                    std::vector<storage::BodyState> &bodies)
  {
    for (std::size_t b = 0; b < bodies.size(); ++b)
      {
        storage::BodyState &v   = bodies[b];
        BodyDirection      &d   = bodies_[b];
        const double        dvx = v.vx - d.vx, dvy = v.vy - d.vy;
        const double        dw = v.omega - d.w;
        v.vx += beta * d.px;
        v.vy += beta * d.py;
        v.omega += beta * d.pw;
        d.px = dvx + beta * d.px;
        d.py = dvy + beta * d.py;
        d.pw = dw + beta * d.pw;
        d.remember(v);
      }
  }
} // namespace cohflow::dem
