#include "driver.h"

#include <deal.II/base/mpi.h>

#include <continuum/collective.h>

#include <fnmatch.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "interrupt.h"
#include "parameter_file.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr int exit_user_error = 2;
    constexpr int exit_failure    = 1;

    bool
    is_root()
    {
      return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    }

    void
    report(const std::string &message)
    {
      if (is_root())
        std::cerr << "cohflow: " << message << std::endl;
    }

    coupling::ExistingResults
    policy(const DriverOptions &options)
    {
      if (options.resume)
        return coupling::ExistingResults::resume;
      return options.force ? coupling::ExistingResults::overwrite :
                             coupling::ExistingResults::refuse;
    }

    /// The parameter texts a resume compares: what the run uses now and
    /// the declared defaults (for parameters added since it started).
    struct ParameterTexts
    {
      std::string used;
      std::string defaults;
    };

    /// What rank 0 found in the output directory, told to every rank.
    struct Preparation
    {
      enum Outcome : int
      {
        proceed,
        refused, ///< exit 2 with the message
        finished ///< --resume on a finished run: exit 0 with the message
      };
      Outcome     outcome = proceed;
      std::string message;
    };

    /// Rank 0's lock of the output directory while the verb runs; a signal
    /// that ends the process at once removes the file instead.
    struct HeldLock
    {
      std::optional<coupling::DirectoryLock> lock;

      void
      take(const std::filesystem::path &dir, const std::string &command)
      {
        const SignalsDeferred deferred; // until the handler knows the file
        lock.emplace(dir, command);
        release_on_signal_exit(lock->file());
      }

      ~HeldLock()
      {
        release_on_signal_exit({}); // before the file goes
      }
    };

    std::string
    start_command(const Verb &verb, const DriverOptions &options)
    {
      return "cohflow " + verb.name() + " " + options.parameter_file.string();
    }

    /// --resume needs a run to continue: the refusal for a directory that
    /// does not exist or is empty, else empty.
    std::string
    nothing_to_resume(const Verb                  &verb,
                      const std::filesystem::path &dir,
                      const DriverOptions         &options)
    {
      std::string state;
      if (!std::filesystem::exists(dir))
        state = "does not exist";
      else if (std::filesystem::is_directory(dir) &&
               !coupling::holds_results(dir))
        state = "is empty";
      if (state.empty())
        return "";
      return "nothing to resume: '" + dir.string() + "' " + state +
             "; start the run with: " + start_command(verb, options) +
             " --output " + dir.string();
    }

    /// --force: the verb's files of the old run go before the new run
    /// writes any (a new run beside old snapshots, or a failed one beside
    /// an old summary, would contradict itself); other files stay.
    void
    remove_owned_files(const Verb &verb, const std::filesystem::path &dir)
    {
      auto patterns = verb.owned_files();
      patterns.push_back("parameters.prm");
      for (const auto &entry : std::filesystem::directory_iterator(dir))
        {
          const std::string name = entry.path().filename().string();
          for (const auto &pattern : patterns)
            {
              const bool folder = !pattern.empty() && pattern.back() == '/';
              const std::string glob =
                folder ? pattern.substr(0, pattern.size() - 1) : pattern;
              if (folder != entry.is_directory() ||
                  fnmatch(glob.c_str(), name.c_str(), 0) != 0)
                continue;
              std::filesystem::remove_all(entry.path());
              break;
            }
        }
    }

    Preparation
    prepare_on_root(const Verb                  &verb,
                    const std::filesystem::path &dir,
                    const DriverOptions         &options,
                    const ParameterTexts        &texts,
                    HeldLock                    &held)
    {
      if (options.resume)
        if (auto refusal = nothing_to_resume(verb, dir, options);
            !refusal.empty())
          return {Preparation::refused, refusal};
      // Locked before anything is looked at, so that a second writer is
      // refused before it writes (or judges) anything.
      held.take(dir, start_command(verb, options));
      if (!held.lock->note().empty())
        report("note: " + held.lock->note());
      const coupling::OutputDirectory output(dir, policy(options));
      if (options.force)
        remove_owned_files(verb, dir);
      if (!options.resume)
        return {};
      const auto used = output.file("parameters.prm");
      if (std::filesystem::exists(used))
        if (const auto differences = parameter_differences(
              coupling::read_text(used), texts.used, texts.defaults);
            !differences.empty())
          return {Preparation::refused,
                  "cannot resume in '" + dir.string() +
                    "': the parameters differ from those the run "
                    "started with (" +
                    used.string() + "): " + differences};
      if (verb.has_finished(output))
        return {Preparation::finished,
                "nothing to resume: the run in '" + dir.string() +
                  "' is finished (--force runs it again)"};
      return {};
    }

    /// Prepares (and on rank 0 locks) the output directory; rank 0 is the
    /// only writer and decides for every rank.
    Preparation
    prepare_output(const Verb                  &verb,
                   const std::filesystem::path &dir,
                   const DriverOptions         &options,
                   const ParameterTexts        &texts,
                   HeldLock                    &held)
    {
      Preparation p;
      if (is_root())
        try
          {
            p = prepare_on_root(verb, dir, options, texts, held);
          }
        catch (const std::exception &e) // OutputError, or the file system's
          {
            p = {Preparation::refused, e.what()};
          }
      const int outcome =
        dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, int(p.outcome), 0);
      p.outcome = Preparation::Outcome(outcome);
      p.message =
        dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, p.message, 0);
      return p;
    }
    /// An error on this rank alone: under mpirun the other ranks may wait
    /// for it in a collective operation for ever, so it stops them all
    /// (MPI_Abort, exit 1) after releasing the lock. Serial: exit 1.
    [[noreturn]] void
    stop_every_rank(const std::string &message, HeldLock &held)
    {
      const unsigned int n_ranks =
        dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
      if (n_ranks == 1)
        throw; // main() reports it
      std::cerr << "cohflow: error on rank "
                << dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD)
                << " of " << n_ranks << ": " << message
                << "; stopping every rank" << std::endl;
      release_on_signal_exit({});
      held.lock.reset();
      MPI_Abort(MPI_COMM_WORLD, exit_failure);
      std::_Exit(exit_failure); // MPI_Abort does not return
    }
  } // namespace

  int
  drive(Verb &verb, const DriverOptions &options)
  {
    dealii::ParameterHandler prm;
    verb.declare_parameters(prm);
    if (options.print_parameters)
      {
        if (is_root())
          print_documented_parameters(prm, std::cout);
        return 0;
      }
    if (options.parameter_file.empty())
      {
        report(verb.name() + ": a parameter file is required (see `cohflow " +
               verb.name() + " --print-parameters` for a documented one)");
        return exit_user_error;
      }
    if (options.resume && !verb.can_resume())
      {
        report(verb.name() + " cannot --resume");
        return exit_user_error;
      }
    if (options.resume && options.force)
      {
        report("--resume and --force exclude each other");
        return exit_user_error;
      }
    if (verb.serial() &&
        dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      {
        report(verb.name() +
               " runs on one process (its DEM run is serial): run it "
               "without mpirun");
        return exit_user_error;
      }

    try
      {
        parse_parameter_file(prm, options.parameter_file, verb.name());
        try
          {
            verb.parse_parameters(prm);
          }
        catch (const ParameterError &e)
          {
            throw locate(e, options.parameter_file);
          }
      }
    catch (const ParameterFileError &e)
      {
        report(e.what());
        return exit_user_error;
      }

    const std::filesystem::path dir =
      options.output ?
        *options.output :
        std::filesystem::path("out") / options.parameter_file.stem();
    dealii::ParameterHandler fresh;
    verb.declare_parameters(fresh);
    const ParameterTexts texts{parameters_text(prm), parameters_text(fresh)};
    const std::string   &used = texts.used;
    install_signal_handlers();
    HeldLock          held;
    const Preparation prepared =
      prepare_output(verb, dir, options, texts, held);
    if (prepared.outcome == Preparation::refused)
      {
        report(prepared.message);
        return exit_user_error;
      }
    if (prepared.outcome == Preparation::finished)
      {
        if (is_root())
          std::cout << "cohflow: " << prepared.message << std::endl;
        return 0;
      }
    // Checked and created by rank 0 in prepare_output().
    const auto output =
      coupling::OutputDirectory::prepared(dir, policy(options));
    try
      {
        continuum::all_ranks_or_none([&] {
          if (is_root())
            coupling::write_text_atomically(output.file("parameters.prm"),
                                            used);
        });
      }
    catch (const continuum::CollectiveError &e)
      {
        report(std::string("error: ") + e.what());
        return exit_failure;
      }

    const RunContext context{options.parameter_file,
                             output,
                             used,
                             options.quiet || !is_root()};
    stop_cleanly_on_signal(verb.stops_on_signal());
    int code = exit_failure;
    try
      {
        code = verb.run(context);
      }
    catch (const continuum::CollectiveError &e) // on every rank
      {
        report(std::string("error: ") + e.what());
      }
    catch (const std::exception &e)
      {
        stop_every_rank(e.what(), held);
      }
    stop_cleanly_on_signal(false);
    return code;
  }
} // namespace cohflow::apps
