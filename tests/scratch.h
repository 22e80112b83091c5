#pragma once

// Per-process scratch files for tests that write real files.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace cohflow::testing
{
  /// `<tmp>/cohflow_<group>_<pid>/<name>`; the directory is created.
  inline std::filesystem::path
  scratch_file(const std::string &group, const std::string &name)
  {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("cohflow_" + group + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
  }
} // namespace cohflow::testing
