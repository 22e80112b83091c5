#pragma once

// What the contact-dynamics engine reports: per step (StepStatistics), over
// a run (SolverSummary, part of the checkpoint, stored raw) and of the bonds
// of a history rule (BondStatistics).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace cohflow::dem
{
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
} // namespace cohflow::dem
