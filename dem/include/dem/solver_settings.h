#pragma once

// What the contact-dynamics engine is told: its time step, friction, NLGS
// controls and neighbour search (SolverSettings). Stored raw in the engine's
// checkpoint: a new field changes the format (contact_dynamics_checkpoint.cc).

#include <dem/enum_names.h>

#include <array>

namespace cohflow::dem
{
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
  template <>
  struct EnumNames<Acceleration>
  {
    static constexpr const char *noun = "NLGS acceleration";
    static constexpr std::array<NamedValue<Acceleration>, 2>
    rows()
    {
      return {{{Acceleration::none, "none"},
               {Acceleration::conjugate_gradient, "conjugate gradient"}}};
    }
  };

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
} // namespace cohflow::dem
