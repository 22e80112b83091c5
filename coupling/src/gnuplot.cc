#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>

#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace cohflow::coupling
{
  void
  render_png(const std::filesystem::path &png,
             const std::filesystem::path &script,
             const std::string           &gnuplot)
  {
    const std::filesystem::path dir =
      png.has_parent_path() ? png.parent_path() : ".";
    auto log = png;
    log.replace_extension(".log");
    write_atomically(png, [&](const std::filesystem::path &temporary) {
      const std::string command = "cd '" + dir.string() + "' && " + gnuplot +
                                  " -e \"outfile='" +
                                  temporary.filename().string() + "'\" '" +
                                  std::filesystem::absolute(script).string() +
                                  "' > '" + log.filename().string() + "' 2>&1";
      if (std::system(command.c_str()) != 0 ||
          !std::filesystem::exists(temporary))
        throw std::runtime_error("gnuplot ('" + gnuplot +
                                 "') failed or is not installed; see " +
                                 log.string());
    });
    // Kept only when gnuplot said something (warnings) on success.
    std::error_code ignored;
    if (std::filesystem::file_size(log, ignored) == 0)
      std::filesystem::remove(log, ignored);
  }
} // namespace cohflow::coupling
