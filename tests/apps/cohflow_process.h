#pragma once

// Runs the cohflow binary of this build from a test, as a user would.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../scratch.h"

namespace cohflow::testing
{
  inline std::string
  read_file(const std::filesystem::path &file)
  {
    std::ifstream      in(file);
    std::ostringstream out;
    out << in.rdbuf();
    return out.str();
  }

  /// `cohflow ARGUMENTS`, stdout discarded; returns the exit status (-1 if
  /// killed) and its stderr in @p errors.
  inline int
  run_cohflow(const std::string &arguments, std::string &errors)
  {
    const auto err = scratch_file("cohflow_process", "stderr.txt");
    const int  status =
      std::system((std::string(COHFLOW_BINARY) + " " + arguments +
                   " > /dev/null 2> " + err.string())
                    .c_str());
    errors = read_file(err);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
} // namespace cohflow::testing
