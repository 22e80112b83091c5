#pragma once

// The bookkeeping of the NLGS acceleration Acceleration::conjugate_gradient,
// a nonsmooth nonlinear conjugate gradient (Silcowitz, Niebe & Erleben
// 2010). The sweep's change dr = NLGS(x) - x plays the residual of a
// preconditioned CG, beta = |dr_k|^2 / |dr_(k-1)|^2 (Fletcher-Reeves),
// restarted (beta = 0: p = dr) when the change grows. The correction
// x += beta p may leave the cone; the next sweep projects every contact
// again, and the convergence test reads the sweep's own change, so a
// converged state is a sweep's output. The bodies keep their share of the
// direction, M^-1 H^T p, which is the sweep's velocity change plus beta
// times the last one: the correction costs a pass over the bodies
// (correct_bodies()), and the contacts take theirs as the next sweep visits
// them (correct_contact()). Not part of the engine's state: every step
// starts it afresh.

#include <dem/engine_storage.h>

#include <cstddef>
#include <vector>

namespace cohflow::dem
{
  class ConjugateGradient
  {
  public:
    /// Zero directions for @p n_contacts; the bodies' velocities as the
    /// first sweep starts.
    void
    start(const std::vector<storage::BodyState> &bodies,
          std::size_t                            n_contacts);

    /// Before contact @p k's update in a sweep: adds its share of the
    /// pending correction, @p beta times its direction, to its impulse;
    /// the direction becomes the last sweep's change plus that share.
    void
    correct_contact(std::size_t k, double beta, double &r_n, double &r_t)
    {
      Direction   &d   = contacts_[k];
      const double c_n = beta * d.p_n, c_t = beta * d.p_t;
      r_n += c_n;
      r_t += c_t;
      d.p_n = d.dr_n + c_n;
      d.p_t = d.dr_t + c_t;
    }

    /// After contact @p k's local solve: this sweep's change of its impulse.
    void
    record_change(std::size_t k, double dr_n, double dr_t)
    {
      contacts_[k].dr_n = dr_n;
      contacts_[k].dr_t = dr_t;
    }

    /// After a sweep whose squared impulse change is @p sum_dr2: the beta of
    /// the next correction (0 restarts).
    double
    next_beta(double sum_dr2);

    /// Moves every body by @p beta times its share of the direction and
    /// updates that share to the last sweep's change plus the move.
    void
    correct_bodies(double beta, std::vector<storage::BodyState> &bodies);

    /// Memory of its arrays (MemoryUse).
    static constexpr std::size_t
    bytes_per_contact()
    {
      return sizeof(Direction);
    }
    static constexpr std::size_t
    bytes_per_body()
    {
      return sizeof(BodyDirection);
    }

  private:
    /// Per contact: the last sweep's impulse change and the direction.
    struct Direction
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
      remember(const storage::BodyState &v)
      {
        vx = v.vx;
        vy = v.vy;
        w  = v.omega;
      }
    };

    std::vector<Direction>     contacts_;
    std::vector<BodyDirection> bodies_;
    double                     previous_sum_dr2_ = 0;
  };
} // namespace cohflow::dem
