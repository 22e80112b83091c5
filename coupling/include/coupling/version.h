#pragma once

#include <string>

namespace cohflow::coupling
{
  /// Semantic version of cohflow.
  std::string
  code_version();

  /// Git revision of the build ("-dirty" with uncommitted changes).
  std::string
  git_revision();

  /// CMAKE_BUILD_TYPE of this build.
  std::string
  build_type();
} // namespace cohflow::coupling
