#include "interrupt.h"

#include <deal.II/base/mpi.h>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>

namespace cohflow::apps
{
  namespace
  {
    // Shared with the handler: lock-free atomics and a fixed buffer (no
    // allocation, no locks in a signal handler).
    std::atomic<int>  received_signal{0};
    std::atomic<bool> clean_stop{false};
    std::atomic<bool> prints_messages{true};
    std::atomic<bool> lock_registered{false};
    char              lock_path[PATH_MAX] = {};
    static_assert(std::atomic<int>::is_always_lock_free &&
                    std::atomic<bool>::is_always_lock_free,
                  "the signal handler needs lock-free atomics");

    void
    say(const char *text)
    {
      if (!prints_messages)
        return;
      // write() is async-signal-safe; a short write loses only a message.
      [[maybe_unused]] const auto n =
        ::write(STDERR_FILENO, text, std::strlen(text));
    }

    const char *
    signal_name(int signo)
    {
      return signo == SIGINT ? "SIGINT" : "SIGTERM";
    }

    [[noreturn]] void
    exit_at_once(int signo)
    {
      if (lock_registered)
        ::unlink(lock_path);
      _exit(128 + signo);
    }

    extern "C" void
    on_signal(int signo)
    {
      int        none  = 0;
      const bool first = received_signal.compare_exchange_strong(none, signo);
      if (!clean_stop)
        {
          say("cohflow: ");
          say(signal_name(signo));
          say(": stopping at once\n");
          exit_at_once(signo);
        }
      if (!first)
        {
          say("cohflow: second signal: stopping at once (the last "
              "checkpoint on disk is intact)\n");
          exit_at_once(received_signal.load());
        }
      say("cohflow: ");
      say(signal_name(signo));
      say(": stopping at the next record boundary with a checkpoint (send "
          "it again to stop at once)\n");
    }

    sigset_t
    stop_signals()
    {
      sigset_t set;
      sigemptyset(&set);
      sigaddset(&set, SIGINT);
      sigaddset(&set, SIGTERM);
      return set;
    }
  } // namespace


  void
  install_signal_handlers()
  {
    received_signal = 0;
    clean_stop      = false;
    prints_messages =
      dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    struct sigaction action = {};
    action.sa_handler       = on_signal;
    action.sa_flags         = SA_RESTART; // no EINTR in file or MPI calls
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
  }


  void
  stop_cleanly_on_signal(bool cleanly)
  {
    clean_stop = cleanly;
  }


  void
  release_on_signal_exit(const std::filesystem::path &lock_file)
  {
    lock_registered = false; // the handler must not read a half-copied path
    const std::string path = lock_file.string();
    if (path.empty() || path.size() >= sizeof lock_path)
      return;
    std::memcpy(lock_path, path.c_str(), path.size() + 1);
    lock_registered = true;
  }


  bool
  stop_requested()
  {
    return received_signal != 0;
  }


  int
  interrupted_exit_code()
  {
    return 128 + received_signal;
  }


  namespace
  {
    std::string
    shell_quoted(const std::string &word)
    {
      if (!word.empty() &&
          word.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                                 "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                 "_./-+=:,@%") == std::string::npos)
        return word;
      std::string quoted = "'";
      for (const char c : word)
        quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      return quoted + "'";
    }
  } // namespace


  std::string
  resume_command(const std::string           &verb,
                 const std::filesystem::path &parameter_file,
                 const std::filesystem::path &output)
  {
    return "cohflow " + verb + " " + shell_quoted(parameter_file.string()) +
           " --output " + shell_quoted(output.string()) + " --resume";
  }


  SignalsDeferred::SignalsDeferred()
  {
    const sigset_t set = stop_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
  }


  SignalsDeferred::~SignalsDeferred()
  {
    const sigset_t set = stop_signals();
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  }
} // namespace cohflow::apps
