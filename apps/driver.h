#pragma once

#include <filesystem>
#include <optional>

#include "verb.h"

namespace cohflow::apps
{
  struct DriverOptions
  {
    std::filesystem::path                parameter_file;
    std::optional<std::filesystem::path> output;
    bool                                 force            = false;
    bool                                 resume           = false;
    bool                                 quiet            = false;
    bool                                 print_parameters = false;
  };

  /// Runs @p verb as the command line asked. All user errors are reported
  /// (on rank 0) before any work starts; returns the exit code.
  int
  drive(Verb &verb, const DriverOptions &options);
} // namespace cohflow::apps
