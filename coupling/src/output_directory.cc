#include <coupling/output_directory.h>

#include <unistd.h>

#include <fstream>
#include <system_error>

namespace cohflow::coupling
{
  namespace fs = std::filesystem;

  void
  write_atomically(const fs::path                              &target,
                   const std::function<void(const fs::path &)> &write)
  {
    // Same directory as the target so that rename() cannot cross devices.
    const fs::path temporary =
      target.parent_path() /
      ("." + target.filename().string() + ".tmp." + std::to_string(getpid()));
    try
      {
        write(temporary);
      }
    catch (...)
      {
        std::error_code ignored;
        fs::remove(temporary, ignored);
        throw;
      }
    std::error_code error;
    fs::rename(temporary, target, error);
    if (error)
      {
        fs::remove(temporary, error);
        throw OutputError("cannot move the finished file into place at '" +
                          target.string() + "': " + error.message());
      }
  }

  void
  write_text_atomically(const fs::path &target, const std::string &content)
  {
    write_atomically(target, [&](const fs::path &temporary) {
      std::ofstream out(temporary, std::ios::binary);
      out << content;
      out.flush();
      if (!out)
        throw OutputError("cannot write '" + target.string() + "'");
    });
  }

  OutputDirectory
  OutputDirectory::prepared(fs::path path, ExistingResults policy)
  {
    OutputDirectory dir;
    dir.root   = std::move(path);
    dir.policy = policy;
    return dir;
  }

  OutputDirectory::OutputDirectory(fs::path path, ExistingResults policy)
    : root(std::move(path))
    , policy(policy)
  {
    std::error_code error;
    if (fs::exists(root, error))
      {
        if (!fs::is_directory(root))
          throw OutputError("output path '" + root.string() +
                            "' exists and is not a directory");
        const bool has_results = !fs::is_empty(root, error);
        if (has_results && policy == ExistingResults::refuse)
          throw OutputError(
            "output directory '" + root.string() +
            "' already holds results; pass --force to overwrite them or "
            "--output to choose another directory");
        return;
      }
    fs::create_directories(root, error);
    if (error)
      throw OutputError("cannot create output directory '" + root.string() +
                        "': " + error.message());
  }
} // namespace cohflow::coupling
