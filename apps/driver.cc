#include "driver.h"

#include <deal.II/base/mpi.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include "parameter_file.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr int exit_user_error = 2;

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

    std::string
    parameters_text(const dealii::ParameterHandler &prm)
    {
      std::ostringstream out;
      prm.print_parameters(out, dealii::ParameterHandler::ShortPRM);
      return out.str();
    }

    std::string
    read_file(const std::filesystem::path &file)
    {
      std::ifstream      in(file);
      std::ostringstream content;
      content << in.rdbuf();
      return content.str();
    }

    coupling::ExistingResults
    policy(const DriverOptions &options)
    {
      if (options.resume)
        return coupling::ExistingResults::resume;
      return options.force ? coupling::ExistingResults::overwrite :
                             coupling::ExistingResults::refuse;
    }

    // Prepares the output directory on rank 0 (the only writer). Returns an
    // empty string or the error message, identical on every rank.
    /// The parameter texts a resume compares: what the run uses now and
    /// the declared defaults (for parameters added since it started).
    struct ParameterTexts
    {
      std::string used;
      std::string defaults;
    };

    std::string
    prepare_output(const std::filesystem::path &dir,
                   const DriverOptions         &options,
                   const ParameterTexts        &texts)
    {
      std::string error;
      if (is_root())
        try
          {
            const coupling::OutputDirectory output(dir, policy(options));
            const auto used = output.file("parameters.prm");
            if (options.resume && std::filesystem::exists(used))
              if (const auto differences = parameter_differences(
                    read_file(used), texts.used, texts.defaults);
                  !differences.empty())
                error = "cannot resume in '" + dir.string() +
                        "': the parameters differ from those the run "
                        "started with (" +
                        used.string() + "): " + differences;
          }
        catch (const coupling::OutputError &e)
          {
            error = e.what();
          }
      return dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, error, 0);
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

    try
      {
        parse_parameter_file(prm, options.parameter_file);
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
    if (const std::string error = prepare_output(dir, options, texts);
        !error.empty())
      {
        report(error);
        return exit_user_error;
      }
    // Checked and created by rank 0 in prepare_output().
    const auto output =
      coupling::OutputDirectory::prepared(dir, policy(options));
    if (is_root())
      coupling::write_text_atomically(output.file("parameters.prm"), used);

    const RunContext context{options.parameter_file,
                             output,
                             used,
                             options.quiet || !is_root()};
    return verb.run(context);
  }
} // namespace cohflow::apps
