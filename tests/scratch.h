#pragma once

// Per-process scratch files for tests that write real files.

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>
#include <system_error>

namespace cohflow::testing
{
  /// `<tmp>/cohflow_<group>_<pid>/`, created on first use and removed, with
  /// everything in it, when the test process exits (a run of the suite
  /// leaves nothing behind in /tmp).
  inline std::filesystem::path
  scratch_directory(const std::string &group)
  {
    struct RemovedAtExit
    {
      std::set<std::filesystem::path> directories;
      ~RemovedAtExit()
      {
        for (const auto &d : directories)
          {
            std::error_code ignored; // nothing to report at exit
            std::filesystem::remove_all(d, ignored);
          }
      }
    };
    static RemovedAtExit created;
    const auto           dir = std::filesystem::temp_directory_path() /
                     ("cohflow_" + group + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    created.directories.insert(dir);
    return dir;
  }

  /// `<tmp>/cohflow_<group>_<pid>/<name>` (see scratch_directory()).
  inline std::filesystem::path
  scratch_file(const std::string &group, const std::string &name)
  {
    return scratch_directory(group) / name;
  }
} // namespace cohflow::testing
