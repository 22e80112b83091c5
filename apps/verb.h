#pragma once

// A `cohflow` subcommand that takes a parameter file. The driver
// (driver.cc) does what every verb shares: --print-parameters, parsing with
// located errors, the output-directory rules, writing the parameters used;
// a verb only declares, parses and runs.

#include <deal.II/base/parameter_handler.h>

#include <coupling/output_directory.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace CLI
{
  class App;
}

namespace cohflow::apps
{
  struct RunContext
  {
    std::filesystem::path            parameter_file;
    const coupling::OutputDirectory &output;
    /// The complete parameter set in effect, in .prm syntax (provenance).
    std::string parameters_text;
    bool        quiet;
  };

  class Verb
  {
  public:
    virtual ~Verb() = default;

    virtual std::string
    name() const = 0;

    virtual std::string
    summary() const = 0;

    /// Whether `--resume` continues an interrupted run of this verb.
    virtual bool
    can_resume() const
    {
      return false;
    }

    /// Whether a run in @p output (which holds results) has nothing left to
    /// do, so that --resume leaves it alone. Asked on rank 0 only, with the
    /// directory locked, for verbs that can_resume().
    virtual bool
    has_finished(const coupling::OutputDirectory & /*output*/) const
    {
      return false;
    }

    /// The files and folders this verb writes into its output directory,
    /// as fnmatch patterns ("summary.json", "particles_*.vtu", "cells/"
    /// for a folder); `--force` removes them (and parameters.prm) before
    /// the run, so that no file of the old run stays beside the new ones,
    /// and leaves everything else in the directory alone.
    virtual std::vector<std::string>
    owned_files() const
    {
      return {};
    }

    /// Whether the verb runs on one process only (a serial DEM run): under
    /// mpirun with more ranks it is refused before any work, instead of
    /// every rank running the whole job into the same files.
    virtual bool
    serial() const
    {
      return false;
    }

    /// Whether run() stops cleanly on SIGINT/SIGTERM: it polls
    /// stop_requested() (interrupt.h), keeps a checkpoint, says how to
    /// resume and returns interrupted_exit_code(). Otherwise a signal ends
    /// the process at once (the output directory's lock released).
    virtual bool
    stops_on_signal() const
    {
      return false;
    }

    /// Adds options of this verb only (beyond those every verb has) to its
    /// subcommand; their values must not change the results (those belong
    /// in the parameter file, which --resume compares).
    virtual void
    add_options(CLI::App & /*subcommand*/)
    {}

    /// Declares every subsection and entry, with Patterns and documentation.
    virtual void
    declare_parameters(dealii::ParameterHandler &prm) const = 0;

    /// Reads the parsed values; throws ParameterError for values that their
    /// Pattern admits but the physics does not. No work is done here.
    virtual void
    parse_parameters(dealii::ParameterHandler &prm) = 0;

    /// Does the work; returns the process exit code.
    virtual int
    run(const RunContext &context) = 0;
  };

  /// Every verb, in the order `cohflow --help` lists them.
  std::vector<std::unique_ptr<Verb>>
  make_verbs();
} // namespace cohflow::apps
