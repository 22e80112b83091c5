#include <coupling/output_directory.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  fs::path
  fresh_dir(const std::string &name)
  {
    const fs::path dir = fs::temp_directory_path() /
                         ("cohflow_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    return dir;
  }

  std::string
  read(const fs::path &file)
  {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), {}};
  }
} // namespace

TEST(OutputDirectory, RefusesExistingResultsUnlessForcedOrResumed)
{
  const fs::path dir = fresh_dir("refuse");
  {
    const OutputDirectory out(dir, ExistingResults::refuse);
    write_text_atomically(out.file("a.txt"), "first");
  }
  EXPECT_THROW(OutputDirectory(dir, ExistingResults::refuse), OutputError);
  EXPECT_NO_THROW(OutputDirectory(dir, ExistingResults::overwrite));
  const OutputDirectory resumed(dir, ExistingResults::resume);
  EXPECT_TRUE(resumed.resuming());
  EXPECT_EQ(read(dir / "a.txt"), "first");
  fs::remove_all(dir);
}

TEST(OutputDirectory, PreparedKeepsThePolicyAndTouchesNothing)
{
  const fs::path dir = fresh_dir("prepared");
  const auto     out = OutputDirectory::prepared(dir, ExistingResults::resume);
  EXPECT_TRUE(out.resuming());
  EXPECT_FALSE(
    OutputDirectory::prepared(dir, ExistingResults::overwrite).resuming());
  EXPECT_FALSE(fs::exists(dir));
}

TEST(OutputDirectory, FailedWriteLeavesTargetUntouchedAndNoTemporary)
{
  const fs::path        dir = fresh_dir("atomic");
  const OutputDirectory out(dir, ExistingResults::refuse);
  write_text_atomically(out.file("r.txt"), "good");
  EXPECT_THROW(write_atomically(out.file("r.txt"),
                                [](const fs::path &tmp) {
                                  std::ofstream(tmp) << "half";
                                  throw std::runtime_error("interrupted");
                                }),
               std::runtime_error);
  EXPECT_EQ(read(out.file("r.txt")), "good");
  std::size_t n_files = 0;
  for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir))
    ++n_files;
  EXPECT_EQ(n_files, 1u); // no temporary left behind
  fs::remove_all(dir);
}

// Write errors say why (the system's reason), and an injected fault
// (COHFLOW_FAULT_WRITE, the tests' full disk) fails only the file it names.
TEST(OutputDirectory, WriteErrorsGiveTheSystemsReason)
{
  const auto message = [](const std::function<void()> &write) {
    try
      {
        write();
      }
    catch (const OutputError &e)
      {
        return std::string(e.what());
      }
    return std::string("no error");
  };
  EXPECT_NE(
    message([] {
      write_file("/dev/full", "data");
    }).find("cannot write '/dev/full': " + std::string(std::strerror(ENOSPC))),
    std::string::npos);

  const fs::path        dir = fresh_dir("reasons");
  const OutputDirectory out(dir, ExistingResults::refuse);
  // A rename onto a non-empty directory fails: its reason, not "Success".
  fs::create_directories(out.file("busy") / "inside");
  const auto renamed =
    message([&] { write_text_atomically(out.file("busy"), "x"); });
  EXPECT_NE(renamed.find("cannot move the finished file into place"),
            std::string::npos);
  EXPECT_EQ(renamed.find("Success"), std::string::npos) << renamed;

  setenv("COHFLOW_FAULT_WRITE", "b.txt", 1);
  EXPECT_EQ(message([&] { write_text_atomically(out.file("a.txt"), "a"); }),
            "no error");
  EXPECT_NE(message([&] {
              write_text_atomically(out.file("b.txt"), "b");
            }).find(std::strerror(ENOSPC)),
            std::string::npos);
  unsetenv("COHFLOW_FAULT_WRITE");
  EXPECT_FALSE(fs::exists(out.file("b.txt")));
  fs::remove_all(dir);
}

namespace
{
  std::string
  this_host()
  {
    char name[256] = {};
    gethostname(name, sizeof name - 1);
    return name;
  }

  /// A lock file as another run would leave it.
  void
  plant_lock(const fs::path    &dir,
             long               pid,
             const std::string &host,
             const std::string &process = "")
  {
    fs::create_directories(dir);
    std::ofstream(dir / DirectoryLock::file_name)
      << "pid " << pid << "\nhost " << host
      << "\nsince 2026-01-01T00:00:00Z\ncommand cohflow calibrate c.prm\n"
      << (process.empty() ? "" : "process " + process + "\n");
  }

  /// The refusal of a lock of @p dir, or empty if it was taken.
  std::string
  refusal(const fs::path &dir)
  {
    try
      {
        const DirectoryLock lock(dir);
      }
    catch (const OutputError &e)
      {
        return e.what();
      }
    return "";
  }

  // No process has a pid above Linux's largest pid_max (2^22).
  constexpr long dead_pid = 99999999;
} // namespace

TEST(DirectoryLock, SecondHolderIsRefusedNamingTheFirst)
{
  const fs::path dir = fresh_dir("lock_second");
  {
    const DirectoryLock lock(dir, "cohflow shear a.prm");
    EXPECT_TRUE(fs::exists(dir / DirectoryLock::file_name));
    EXPECT_TRUE(lock.note().empty());
    const auto holder = read_lock_holder(lock.file());
    ASSERT_TRUE(holder);
    EXPECT_EQ(holder->pid, getpid());
    EXPECT_EQ(holder->host, this_host());
    EXPECT_EQ(holder->command, "cohflow shear a.prm");
    const std::string refused = refusal(dir);
    EXPECT_NE(refused.find("'" + dir.string() + "' is in use by another run"),
              std::string::npos)
      << refused;
    EXPECT_NE(refused.find("pid " + std::to_string(getpid()) + " on host " +
                           this_host()),
              std::string::npos)
      << refused;
    EXPECT_NE(refused.find("cohflow shear a.prm"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / DirectoryLock::file_name)); // released
  EXPECT_EQ(refusal(dir), "");
  fs::remove_all(dir);
}

// On a file system without hard links (vfat, some network file systems)
// the lock is created with O_EXCL: the same refusal, the same holder.
TEST(DirectoryLock, WithoutHardLinksTheLockIsCreatedExclusively)
{
  const fs::path dir = fresh_dir("lock_no_links");
  ::setenv("COHFLOW_NO_HARD_LINKS", "1", 1);
  {
    const DirectoryLock lock(dir, "cohflow calibrate c.prm");
    const auto          holder = read_lock_holder(lock.file());
    ASSERT_TRUE(holder);
    EXPECT_EQ(holder->pid, getpid());
    EXPECT_EQ(holder->command, "cohflow calibrate c.prm");
    EXPECT_NE(refusal(dir).find("is in use by another run"), std::string::npos);
    for (const auto &entry : fs::directory_iterator(dir)) // no private copy
      EXPECT_EQ(entry.path().filename(), DirectoryLock::file_name);
  }
  ::unsetenv("COHFLOW_NO_HARD_LINKS");
  EXPECT_FALSE(fs::exists(dir / DirectoryLock::file_name));
  fs::remove_all(dir);
}

TEST(DirectoryLock, LockOfADeadProcessIsTakenOverWithANote)
{
  const fs::path dir = fresh_dir("lock_stale");
  plant_lock(dir, dead_pid, this_host());
  {
    const DirectoryLock lock(dir);
    EXPECT_NE(lock.note().find("took over the lock of '" + dir.string() +
                               "' left by pid " + std::to_string(dead_pid)),
              std::string::npos)
      << lock.note();
    EXPECT_NE(lock.note().find("no longer running"), std::string::npos);
    EXPECT_EQ(read_lock_holder(lock.file())->pid, getpid());
  }
  EXPECT_FALSE(fs::exists(dir / DirectoryLock::file_name));
  fs::remove_all(dir);
}

// A pid that runs again, but as a process started after the holder's.
TEST(DirectoryLock, ReusedPidIsNotTakenForTheHolder)
{
  const fs::path dir = fresh_dir("lock_reused");
  plant_lock(dir, getpid(), this_host(), "another-boot 12");
  EXPECT_EQ(refusal(dir), "");
  fs::remove_all(dir);
}

TEST(DirectoryLock, LockOfAnotherHostIsRespected)
{
  const fs::path dir = fresh_dir("lock_host");
  plant_lock(dir, dead_pid, "elsewhere.example");
  const std::string refused = refusal(dir);
  EXPECT_NE(refused.find("pid " + std::to_string(dead_pid) +
                         " on host elsewhere.example"),
            std::string::npos)
    << refused;
  EXPECT_NE(refused.find("remove '" +
                         (dir / DirectoryLock::file_name).string() + "'"),
            std::string::npos)
    << refused;
  EXPECT_TRUE(fs::exists(dir / DirectoryLock::file_name)); // untouched
  fs::remove_all(dir);
}

TEST(DirectoryLock, UnreadableLockIsRefused)
{
  const fs::path dir = fresh_dir("lock_garbage");
  fs::create_directories(dir);
  std::ofstream(dir / DirectoryLock::file_name) << "garbage";
  EXPECT_NE(refusal(dir).find("does not say who holds it"), std::string::npos);
  fs::remove_all(dir);
}

TEST(DirectoryLock, TheLockFileIsNoResult)
{
  const fs::path      dir = fresh_dir("lock_no_result");
  const DirectoryLock lock(dir);
  EXPECT_FALSE(holds_results(dir));
  EXPECT_NO_THROW(OutputDirectory(dir, ExistingResults::refuse));
  write_text_atomically(dir / "a.txt", "result");
  EXPECT_TRUE(holds_results(dir));
  EXPECT_THROW(OutputDirectory(dir, ExistingResults::refuse), OutputError);
  fs::remove_all(dir);
}

TEST(OutputDirectory, AFailedWriteNamesTheTargetNotItsTemporary)
{
  // A writer reports the file it writes, the temporary one: the user knows
  // the file by the name it was to have (a full disk in table plot said
  // "cannot write 'DIR/.fig4_cohesion.gp.tmp.12314'").
  const fs::path  dir = fresh_dir("target_name");
  OutputDirectory out(dir, ExistingResults::refuse);
  std::string     what;
  try
    {
      write_atomically(out.file("t.bin"), [](const fs::path &temporary) {
        write_file(temporary, "x");
        throw WriteError("cannot write '" + temporary.string() +
                         "': " + std::strerror(ENOSPC));
      });
    }
  catch (const WriteError &e)
    {
      what = e.what();
    }
  EXPECT_EQ(what,
            "cannot write '" + out.file("t.bin").string() +
              "': " + std::strerror(ENOSPC));
  EXPECT_TRUE(fs::is_empty(dir)); // the temporary is gone
  fs::remove_all(dir);
}
