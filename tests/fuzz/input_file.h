#pragma once

// The readers take files: a fuzz input is written to a file of this
// process's own (so that parallel fuzzing jobs do not share one).

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace cohflow::fuzz
{
  /// Writes @p size bytes to /tmp/cohflow_fuzz_<pid><suffix>; its path.
  inline const std::string &
  input_file(const std::uint8_t *data, std::size_t size, const char *suffix)
  {
    static const std::string file =
      (std::filesystem::temp_directory_path() /
       ("cohflow_fuzz_" + std::to_string(getpid()) + suffix))
        .string();
    if (FILE *f = std::fopen(file.c_str(), "wb"))
      {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
      }
    return file;
  }
} // namespace cohflow::fuzz
