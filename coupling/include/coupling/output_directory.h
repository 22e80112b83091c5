#pragma once

// Output rules shared by every run: a result is never overwritten without
// --force, and a file is written under a temporary name and renamed, so an
// interrupted run never leaves a half-written file.

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace cohflow::coupling
{
  /// A user-facing I/O error (existing results, unwritable directory, ...).
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// How to treat a directory that already holds results.
  enum class ExistingResults
  {
    refuse,    ///< default: stop before any work
    overwrite, ///< --force
    resume     ///< --resume: keep what is there and continue from it
  };

  /// Calls @p write with a temporary path next to @p target, then renames the
  /// temporary file onto @p target (atomic on POSIX file systems). If @p write
  /// throws, the temporary file is removed and @p target is untouched.
  void
  write_atomically(
    const std::filesystem::path                              &target,
    const std::function<void(const std::filesystem::path &)> &write);

  /// write_atomically() for a text file.
  void
  write_text_atomically(const std::filesystem::path &target,
                        const std::string           &content);

  /// The directory a run writes into.
  class OutputDirectory
  {
  public:
    /// Creates @p path if needed. Throws OutputError when it already holds
    /// files and @p policy is ExistingResults::refuse.
    OutputDirectory(std::filesystem::path path, ExistingResults policy);

    /// A directory that has already been checked and created (by rank 0
    /// of an MPI run): no file-system access, so no race with its writes.
    static OutputDirectory
    prepared(std::filesystem::path path, ExistingResults policy);

    const std::filesystem::path &
    path() const
    {
      return root;
    }

    std::filesystem::path
    file(const std::string &name) const
    {
      return root / name;
    }

    /// True when the run was asked to continue from what is already there.
    bool
    resuming() const
    {
      return policy == ExistingResults::resume;
    }

  private:
    OutputDirectory() = default;

    std::filesystem::path root;
    ExistingResults       policy = ExistingResults::refuse;
  };
} // namespace cohflow::coupling
