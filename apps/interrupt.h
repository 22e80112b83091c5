#pragma once

// SIGINT and SIGTERM. The handler only sets a flag and, for a run that
// cannot stop cleanly, removes the output directory's lock and exits; all
// it calls is async-signal-safe. A verb that stops cleanly (shear,
// calibrate) polls stop_requested() at its record boundaries, keeps a
// checkpoint, says how to resume and returns interrupted_exit_code(); a
// second signal ends the process at once (checkpoints and tables are
// written atomically, so what is on disk stays whole).

#include <filesystem>
#include <string>

namespace cohflow::apps
{
  /// Installs the handlers (idempotent) and forgets an earlier stop
  /// request: a new run starts. Until stop_cleanly_on_signal(true) a signal
  /// ends the process at once with 128 + its number.
  void
  install_signal_handlers();

  /// Whether the first signal only asks the run to stop (true) or ends the
  /// process at once (false).
  void
  stop_cleanly_on_signal(bool cleanly);

  /// The lock file to remove when a signal ends the process at once (the
  /// lock object's destructor does not run then); empty: none.
  void
  release_on_signal_exit(const std::filesystem::path &lock_file);

  /// True once SIGINT or SIGTERM asked the run to stop.
  bool
  stop_requested();

  /// 128 + the number of the signal that stopped the run (130 for SIGINT,
  /// 143 for SIGTERM), the shells' convention.
  int
  interrupted_exit_code();

  /// "cohflow VERB FILE --output DIR --resume", quoted for a shell.
  std::string
  resume_command(const std::string           &verb,
                 const std::filesystem::path &parameter_file,
                 const std::filesystem::path &output);

  /// Blocks SIGINT and SIGTERM while alive (on this thread), so that a
  /// lock being taken is registered with release_on_signal_exit() before a
  /// signal can end the process.
  class SignalsDeferred
  {
  public:
    SignalsDeferred();
    ~SignalsDeferred();
    SignalsDeferred(const SignalsDeferred &) = delete;
    SignalsDeferred &
    operator=(const SignalsDeferred &) = delete;
  };
} // namespace cohflow::apps
