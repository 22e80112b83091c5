#pragma once

// Output rules shared by every run: a result is never overwritten without
// --force, a file is written under a temporary name and renamed, so an
// interrupted run never leaves a half-written file, and one run at a time
// writes into a directory (DirectoryLock).

#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cohflow::coupling
{
  /// A user-facing I/O error (existing results, unwritable directory, ...).
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// A write that failed for the environment's sake (a full disk, an I/O
  /// error), not the run's: worth retrying once the cause is fixed.
  class WriteError : public OutputError
  {
  public:
    using OutputError::OutputError;
  };

  /// How to treat a directory that already holds results.
  enum class ExistingResults
  {
    refuse,    ///< default: stop before any work
    overwrite, ///< --force
    resume     ///< --resume: keep what is there and continue from it
  };

  /// Writes @p bytes to @p path; throws OutputError with the system's
  /// reason (a full disk, ...).
  void
  write_file(const std::filesystem::path &path, std::string_view bytes);

  /// Calls @p write with a temporary path next to @p target, then renames the
  /// temporary file onto @p target (atomic on POSIX file systems). If @p write
  /// throws, the temporary file is removed and @p target is untouched.
  void
  write_atomically(
    const std::filesystem::path                              &target,
    const std::function<void(const std::filesystem::path &)> &write);

  /// The whole of @p file as text; empty if it cannot be read.
  std::string
  read_text(const std::filesystem::path &file);

  /// write_atomically() for a text file.
  void
  write_text_atomically(const std::filesystem::path &target,
                        const std::string           &content);

  /// Who holds a directory's lock, as its lock file records it.
  struct LockHolder
  {
    long        pid = 0;
    std::string host;
    std::string since;   ///< UTC time the lock was taken
    std::string command; ///< what runs there (may be empty)
    /// Boot id and start time of the process (Linux), so that a pid reused
    /// by another process after the holder died is not taken for it.
    std::string process;

    /// "pid 123 on host h, since ..., running ...".
    std::string
    describe() const;
  };

  /// Exclusive use of an output directory by one run: a lock file in it
  /// (LockHolder) that a second run finds and is refused by, naming the
  /// holder. The lock of a process that no longer runs on this host is
  /// taken over (note()); one of a process on another host is respected,
  /// since it cannot be checked from here. The destructor removes the file.
  class DirectoryLock
  {
  public:
    /// The lock file's name inside the directory it locks.
    static constexpr const char *file_name = ".cohflow.lock";

    /// Takes the lock of @p directory, creating the directory if needed;
    /// @p command describes the run for a refused second writer. Throws
    /// OutputError naming the directory and the holder when it is held.
    DirectoryLock(const std::filesystem::path &directory,
                  const std::string           &command = "");
    ~DirectoryLock();
    DirectoryLock(const DirectoryLock &) = delete;
    DirectoryLock &
    operator=(const DirectoryLock &) = delete;

    const std::filesystem::path &
    file() const
    {
      return file_;
    }

    /// A stale lock taken over ("took over ... left by pid ..."), or empty.
    const std::string &
    note() const
    {
      return note_;
    }

  private:
    std::filesystem::path file_;
    std::string           content; ///< what we wrote: removed only if intact
    std::string           note_;
  };

  /// The holder recorded in @p lock_file; empty when the file is missing or
  /// does not read as a lock.
  std::optional<LockHolder>
  read_lock_holder(const std::filesystem::path &lock_file);

  /// Whether @p directory holds anything besides its lock file.
  bool
  holds_results(const std::filesystem::path &directory);

  /// The directory a run writes into.
  class OutputDirectory
  {
  public:
    /// Creates @p path if needed. Throws OutputError when it already holds
    /// files (its lock file aside) and @p policy is ExistingResults::refuse.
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
