#pragma once

// The files a flow run leaves next to its ParaView output (rank 0 writes
// them). Plain C++.

#include <continuum/flow_scene.h>
#include <continuum/flow_summary.h>

#include <filesystem>

namespace cohflow::continuum
{
  /// profile.csv and .dat, profile.gp and .png (gnuplot), summary.json and
  /// .txt, and coverage.json when the summary's coverage is tracked.
  void
  write_profile_files(const std::filesystem::path &directory,
                      const FlowSummary           &summary,
                      const ProfileAxis           &axis);
} // namespace cohflow::continuum
