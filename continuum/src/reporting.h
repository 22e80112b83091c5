#pragma once

// Numbers for the run's log and diagnosis: residuals as sentences print
// them, wall and CPU time. Plain C++.

#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <string>

namespace cohflow::continuum
{
  /// A residual or tolerance for a diagnosis (std::to_string prints 1e-7
  /// as 0.000000).
  inline std::string
  format_number(const double x)
  {
    if (std::isnan(x)) // not the platform's "-nan"
      return "NaN";
    std::ostringstream o;
    o << std::setprecision(3) << x;
    return o.str();
  }

  /// Process CPU time [s]: on a shared machine the honest cost.
  inline double
  cpu_seconds()
  {
    return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  }

  inline double
  seconds_since(std::chrono::steady_clock::time_point start)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         start)
      .count();
  }
} // namespace cohflow::continuum
