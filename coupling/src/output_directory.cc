#include <coupling/output_directory.h>
#include <coupling/rheology_table.h> // utc_now()

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace cohflow::coupling
{
  namespace fs = std::filesystem;

  namespace
  {
    /// The test hook COHFLOW_FAULT_WRITE=NAME[:N]: the writes of a file
    /// named NAME fail as on a full disk (from the N-th write of it on in
    /// this process, 1 by default), so that tests reach the error paths of
    /// any writer, on whichever rank writes it.
    void
    inject_write_fault(const fs::path &target)
    {
      const char *hook = std::getenv("COHFLOW_FAULT_WRITE");
      if (hook == nullptr)
        return;
      const std::string spec  = hook;
      const auto        colon = spec.rfind(':');
      if (target.filename() != spec.substr(0, colon))
        return;
      static std::atomic<long> writes{0};
      const long               from = colon == std::string::npos ?
                                        1 :
                                        std::strtol(spec.c_str() + colon + 1, nullptr, 10);
      if (++writes >= from)
        throw WriteError("cannot write '" + target.string() +
                         "': " + std::strerror(ENOSPC) +
                         " (injected by COHFLOW_FAULT_WRITE)");
    }

    /// @p message with the temporary file's name replaced by the target's:
    /// the user knows the file by the name it was to have.
    std::string
    naming_the_target(std::string     message,
                      const fs::path &temporary,
                      const fs::path &target)
    {
      const std::string from = temporary.string(), to = target.string();
      for (auto at = message.find(from); at != std::string::npos;
           at      = message.find(from, at + to.size()))
        message.replace(at, from.size(), to);
      return message;
    }
  } // namespace

  void
  write_file(const fs::path &path, std::string_view bytes)
  {
    const auto failed = [&](const char *step) {
      return WriteError("cannot " + std::string(step) + " '" + path.string() +
                        "': " + std::strerror(errno));
    };
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
      throw failed("create");
    for (std::size_t done = 0; done < bytes.size();)
      {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR)
          continue;
        if (n <= 0)
          {
            const auto error = failed("write");
            ::close(fd);
            throw error;
          }
        done += std::size_t(n);
      }
    // A network file system may report a full disk only here.
    if (::close(fd) != 0)
      throw failed("write");
  }

  void
  write_atomically(const fs::path                              &target,
                   const std::function<void(const fs::path &)> &write)
  {
    // Same directory as the target so that rename() cannot cross devices.
    const fs::path temporary =
      target.parent_path() /
      ("." + target.filename().string() + ".tmp." + std::to_string(getpid()));
    const auto remove_temporary = [&temporary] {
      std::error_code ignored;
      fs::remove(temporary, ignored);
    };
    try
      {
        inject_write_fault(target);
        write(temporary);
      }
    catch (const WriteError &e)
      {
        remove_temporary();
        throw WriteError(naming_the_target(e.what(), temporary, target));
      }
    catch (...)
      {
        remove_temporary();
        throw;
      }
    std::error_code error;
    fs::rename(temporary, target, error);
    if (error)
      {
        std::error_code ignored; // the rename's error is the one to report
        fs::remove(temporary, ignored);
        throw WriteError("cannot move the finished file into place at '" +
                         target.string() + "': " + error.message());
      }
  }

  void
  write_text_atomically(const fs::path &target, const std::string &content)
  {
    write_atomically(target, [&](const fs::path &temporary) {
      write_file(temporary, content);
    });
  }

  std::string
  read_text(const fs::path &file)
  {
    std::ifstream      in(file, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    return content.str();
  }

  namespace
  {
    std::string
    host_name()
    {
      char name[HOST_NAME_MAX + 1] = {};
      if (gethostname(name, sizeof name - 1) != 0)
        return "unknown";
      return name;
    }

    /// Boot id and start time (clock ticks since boot) of process @p pid;
    /// empty where /proc does not tell.
    std::string
    process_identity(long pid)
    {
      std::string boot = read_text("/proc/sys/kernel/random/boot_id");
      while (!boot.empty() && std::isspace((unsigned char)boot.back()))
        boot.pop_back();
      const std::string stat =
        read_text("/proc/" + std::to_string(pid) + "/stat");
      // Field 22 (starttime) counts from after the command name, which
      // is in parentheses and may contain spaces.
      const auto end_of_name = stat.rfind(')');
      if (boot.empty() || end_of_name == std::string::npos)
        return "";
      std::istringstream fields(stat.substr(end_of_name + 1));
      std::string        field;
      for (int k = 3; k <= 22 && fields >> field; ++k)
        if (k == 22)
          return boot + " " + field;
      return "";
    }

    std::string
    lock_text(const LockHolder &h)
    {
      return "pid " + std::to_string(h.pid) + "\nhost " + h.host + "\nsince " +
             h.since + "\ncommand " + h.command + "\nprocess " + h.process +
             "\n";
    }

    /// Whether @p h is a process that still runs (or may: one on another
    /// host, or one whose pid we may not signal).
    bool
    may_be_running(const LockHolder &h)
    {
      if (h.host != host_name())
        return true;
      if (kill(pid_t(h.pid), 0) != 0 && errno == ESRCH)
        return false;
      // The pid exists; it is the holder unless /proc says it is a
      // process started after the holder (a reused pid).
      const std::string now = process_identity(h.pid);
      return h.process.empty() || now.empty() || now == h.process;
    }

    /// Creates @p lock with @p content, complete or not at all: written
    /// under a private name and hard-linked into place, which fails if the
    /// lock exists (on file systems without hard links: O_EXCL). False when
    /// the lock exists.
    bool
    create_lock_file(const fs::path &lock, const std::string &content)
    {
      const fs::path own =
        lock.string() + "." + std::to_string(getpid()) + ".new";
      write_text_atomically(own, content);
      // Test hook: COHFLOW_NO_HARD_LINKS set, link() fails as on a file
      // system without hard links, so that tests reach the O_EXCL path.
      const bool no_links = std::getenv("COHFLOW_NO_HARD_LINKS") != nullptr;
      const int  linked   = no_links ? -1 : ::link(own.c_str(), lock.c_str());
      const int  error    = no_links ? EPERM : errno;
      fs::remove(own);
      if (linked == 0)
        return true;
      if (error == EEXIST)
        return false;
      if (error != EPERM && error != ENOTSUP && error != EOPNOTSUPP)
        throw OutputError("cannot create the lock file '" + lock.string() +
                          "': " + std::strerror(error));
      const int fd = ::open(lock.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
      if (fd < 0)
        {
          if (errno == EEXIST)
            return false;
          throw OutputError("cannot create the lock file '" + lock.string() +
                            "': " + std::strerror(errno));
        }
      const ssize_t n = ::write(fd, content.data(), content.size());
      // A short write without an error is a full disk.
      const int reason = n < 0 ? errno : ENOSPC;
      ::close(fd);
      if (n != ssize_t(content.size()))
        throw OutputError("cannot write the lock file '" + lock.string() +
                          "': " + std::strerror(reason));
      return true;
    }

    /// Moves a stale lock (whose text is @p stale) out of the way. Another
    /// run may take it over at the same moment: the lock is moved aside
    /// atomically and put back if what was moved is not the stale one.
    bool
    remove_stale_lock(const fs::path &lock, const std::string &stale)
    {
      const fs::path aside =
        lock.string() + "." + std::to_string(getpid()) + ".stale";
      if (::rename(lock.c_str(), aside.c_str()) != 0)
        return errno == ENOENT; // gone already: try again
      if (read_text(aside) == stale)
        {
          fs::remove(aside);
          return true;
        }
      ::rename(aside.c_str(), lock.c_str()); // a live lock: give it back
      return false;
    }

    OutputError
    in_use(const fs::path &directory, const LockHolder &h)
    {
      return OutputError(
        "output directory '" + directory.string() +
        "' is in use by another run (" + h.describe() +
        "); wait for it to end or choose another --output" +
        (h.host == host_name() ?
           "" :
           " (on another host it cannot be checked from here: if it no "
           "longer runs, remove '" +
             (directory / DirectoryLock::file_name).string() + "')"));
    }
  } // namespace


  std::string
  LockHolder::describe() const
  {
    std::string text =
      "pid " + std::to_string(pid) + " on host " + host + ", since " + since;
    if (!command.empty())
      text += ": " + command;
    return text;
  }


  std::optional<LockHolder>
  read_lock_holder(const fs::path &lock_file)
  {
    std::ifstream in(lock_file);
    if (!in)
      return std::nullopt;
    LockHolder  h;
    std::string line;
    while (std::getline(in, line))
      {
        const auto space = line.find(' ');
        const auto key   = line.substr(0, space);
        const auto value =
          space == std::string::npos ? "" : line.substr(space + 1);
        if (key == "pid")
          h.pid = std::atol(value.c_str());
        else if (key == "host")
          h.host = value;
        else if (key == "since")
          h.since = value;
        else if (key == "command")
          h.command = value;
        else if (key == "process")
          h.process = value;
      }
    if (h.pid <= 0 || h.host.empty())
      return std::nullopt;
    return h;
  }


  DirectoryLock::DirectoryLock(const fs::path    &directory,
                               const std::string &command)
    : file_(directory / file_name)
  {
    std::error_code error;
    fs::create_directories(directory, error);
    if (error)
      throw OutputError("cannot create output directory '" +
                        directory.string() + "': " + error.message());
    std::string one_line = command;
    std::replace(one_line.begin(), one_line.end(), '\n', ' ');
    const LockHolder self{long(getpid()),
                          host_name(),
                          utc_now(),
                          one_line,
                          process_identity(getpid())};
    content = lock_text(self);
    // A few rounds: each lost race against another starter is one.
    for (int round = 0; round < 5; ++round)
      {
        if (create_lock_file(file_, content))
          return;
        const std::string held   = read_text(file_);
        const auto        holder = read_lock_holder(file_);
        if (!holder)
          {
            if (!fs::exists(file_))
              continue; // released meanwhile
            throw OutputError(
              "output directory '" + directory.string() +
              "' is locked by a lock file that does not say who holds it ('" +
              file_.string() + "'); if no run uses the directory, remove it");
          }
        if (may_be_running(*holder))
          throw in_use(directory, *holder);
        if (remove_stale_lock(file_, held))
          note_ = "took over the lock of '" + directory.string() +
                  "' left by " + holder->describe() + " (no longer running)";
      }
    throw OutputError("cannot take the lock of '" + directory.string() +
                      "': other runs keep taking it");
  }


  DirectoryLock::~DirectoryLock()
  {
    // Only our own lock: if someone removed ours and took the directory,
    // theirs stays.
    if (read_text(file_) == content)
      {
        std::error_code ignored;
        fs::remove(file_, ignored);
      }
  }


  bool
  holds_results(const fs::path &directory)
  {
    std::error_code error;
    for (const auto &entry : fs::directory_iterator(directory, error))
      if (entry.path().filename() != DirectoryLock::file_name)
        return true;
    return false;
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
        if (holds_results(root) && policy == ExistingResults::refuse)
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
