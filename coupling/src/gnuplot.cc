#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace cohflow::coupling
{
  namespace
  {
    namespace fs = std::filesystem;

    /// Whether @p png ends with the IEND chunk that closes every PNG.
    /// gnuplot exits 0 when its terminal could not write (a full disk):
    /// the picture then stops short, and this is the only sign of it.
    bool
    is_complete_png(const fs::path &png)
    {
      static constexpr std::array<unsigned char, 12> iend = {
        0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
      std::ifstream in(png, std::ios::binary | std::ios::ate);
      if (!in || in.tellg() < std::streamoff(8 + iend.size()))
        return false;
      in.seekg(-std::streamoff(iend.size()), std::ios::end);
      std::array<char, iend.size()> tail{};
      in.read(tail.data(), tail.size());
      return in && std::equal(tail.begin(),
                              tail.end(),
                              iend.begin(),
                              [](char a, unsigned char b) {
                                return static_cast<unsigned char>(a) == b;
                              });
    }

    /// The first line of gnuplot's @p log that names a problem (its
    /// messages end in "...: <what>"), or empty.
    std::string
    first_complaint(const fs::path &log)
    {
      std::ifstream in(log);
      for (std::string line; std::getline(in, line);)
        if (line.find(" line ") != std::string::npos &&
            line.find(": ") != std::string::npos)
          return line;
      return "";
    }

    /// Throws the error for a gnuplot that ran (@p status from
    /// std::system) and did not leave a complete picture.
    [[noreturn]] void
    fail(const std::string &gnuplot,
         int                status,
         const fs::path    &png,
         const fs::path    &temporary,
         const fs::path    &log)
    {
      // The shell's "command not found".
      if (status == -1 || (WIFEXITED(status) && WEXITSTATUS(status) == 127))
        throw std::runtime_error("gnuplot ('" + gnuplot +
                                 "') is not installed (not found on PATH); "
                                 "no " +
                                 png.filename().string());
      if (status != 0)
        {
          const std::string why = first_complaint(log);
          throw std::runtime_error(
            "gnuplot could not draw " + png.filename().string() +
            (why.empty() ? "" : ": " + why) + " (see " + log.string() + ")");
        }
      std::error_code ignored;
      const auto      free =
        fs::space(png.has_parent_path() ? png.parent_path() : ".", ignored);
      const std::string bytes =
        std::to_string(fs::file_size(temporary, ignored));
      throw WriteError(
        "cannot write '" + png.string() + "': gnuplot's picture stops short (" +
        bytes + " bytes, no PNG end), as on a full disk (" +
        std::to_string(free.available / 1024) + " KiB free there)");
    }
  } // namespace

  void
  render_png(const std::filesystem::path &png,
             const std::filesystem::path &script,
             const std::string           &gnuplot)
  {
    const std::filesystem::path dir =
      png.has_parent_path() ? png.parent_path() : ".";
    auto log = png;
    log.replace_extension(".log");
    // The log is kept only when gnuplot said something (warnings, errors).
    const auto remove_empty_log = [&log] {
      std::error_code ignored;
      if (std::filesystem::file_size(log, ignored) == 0)
        std::filesystem::remove(log, ignored);
    };
    try
      {
        write_atomically(png, [&](const std::filesystem::path &temporary) {
          const std::string command =
            "cd '" + dir.string() + "' && " + gnuplot + " -e \"outfile='" +
            temporary.filename().string() + "'\" '" +
            std::filesystem::absolute(script).string() + "' > '" +
            log.filename().string() + "' 2>&1";
          const int status = std::system(command.c_str());
          if (status != 0 || !is_complete_png(temporary))
            fail(gnuplot, status, png, temporary, log);
        });
      }
    catch (...)
      {
        remove_empty_log();
        throw;
      }
    remove_empty_log();
  }

  std::string
  write_gnuplot_figure(
    const std::filesystem::path                                    &png,
    const std::string                                              &data,
    const std::function<std::string(const std::string &data_file)> &script,
    const std::string                                              &gnuplot)
  {
    auto data_file = png, gp = png;
    data_file.replace_extension(".dat");
    gp.replace_extension(".gp");
    try
      {
        write_text_atomically(data_file, data);
        write_text_atomically(gp, script(data_file.filename().string()));
        render_png(png, gp, gnuplot);
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace cohflow::coupling
