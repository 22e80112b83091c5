#include <dem/solver_statistics.h>

#include <sstream>

namespace cohflow::dem
{
  std::string
  describe(const SolverSummary &summary)
  {
    std::ostringstream s;
    s << summary.steps << " steps, " << summary.mean_sweeps_per_step()
      << " sweeps/step (max " << summary.max_sweeps_in_a_step << "), ";
    if (summary.steps_not_converged == 0)
      s << "all converged";
    else
      s << summary.steps_not_converged << " steps ("
        << 100.0 * summary.steps_not_converged / summary.steps
        << "%) NOT converged (worst residuals " << summary.worst_mean_residual
        << " mean, " << summary.worst_max_residual << " max)";
    s << ", " << summary.neighbour_rebuilds << " neighbour rebuilds";
    return s.str();
  }

  std::string
  describe_sweep_distribution(const SolverSummary &summary)
  {
    std::ostringstream s;
    s.precision(3);
    const auto &bins = summary.sweeps_histogram;
    for (std::size_t k = 0; k < bins.size(); ++k)
      if (bins[k] > 0)
        {
          s << (s.tellp() > 0 ? " " : "") << '[' << (1u << k) << ',';
          if (k + 1 < bins.size())
            s << (2u << k);
          else
            s << "inf";
          s << "): " << 100.0 * bins[k] / summary.steps << '%';
        }
    return s.str();
  }
} // namespace cohflow::dem
