#pragma once

// Progress output of long verbs.

#include <coupling/timing.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace cohflow::apps
{
  using coupling::Clock;
  using coupling::seconds_since;

  /// A duration for a progress line or an ETA: "42s", "3m07s", "2h05m".
  inline std::string
  duration(double seconds)
  {
    const long         s = std::lround(std::max(0.0, seconds));
    std::ostringstream out;
    if (s >= 3600)
      out << s / 3600 << "h" << std::setw(2) << std::setfill('0')
          << (s % 3600) / 60 << "m";
    else if (s >= 60)
      out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60
          << "s";
    else
      out << s << "s";
    return out.str();
  }
} // namespace cohflow::apps
