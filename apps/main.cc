// The `cohflow` command line: `cohflow <verb> scene.prm [--output DIR]
// [--force] [--resume] [--quiet]`, `cohflow <verb> --print-parameters`,
// `cohflow info`, `cohflow --version`.

#include <deal.II/base/mpi.h>

#include <coupling/version.h>

#include <CLI/CLI.hpp>

#include <iostream>

#include "driver.h"
#include "info.h"
#include "verb.h"

namespace cohflow::apps
{
  /// `cohflow table info|export|plot T.h5`: reads a rheology table (no
  /// parameter file). Sets @p exit_code (2 for a user error).
  void
  add_table_command(CLI::App &cli, int &exit_code);
} // namespace cohflow::apps

namespace
{
  constexpr int exit_user_error = 2; // docs/cli.md

  /// The sub-commands of @p app, as `--help` lists them.
  std::string
  sub_command_names(const CLI::App &app)
  {
    std::string names;
    for (const auto *sub :
         app.get_subcommands([](const CLI::App *) { return true; }))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    return names;
  }

  /// What a command line CLI11 refused lacks, in the words of verbs: the
  /// first word that names no verb where one is expected ("unknown verb
  /// 'x'"), or a missing verb, with the verbs there; else CLI11's message.
  std::string
  usage_problem(CLI::App &cli, int argc, char **argv, const std::string &what)
  {
    CLI::App   *at   = &cli;
    std::string path = "cohflow";
    for (int k = 1; k < argc && !at->get_subcommands({}).empty(); ++k)
      {
        const std::string word = argv[k];
        if (!word.empty() && word[0] == '-')
          continue;
        CLI::App *next = nullptr;
        for (auto *sub : at->get_subcommands({}))
          if (sub->get_name() == word)
            next = sub;
        if (next == nullptr)
          return path + ": unknown verb '" + word +
                 "'; the verbs are: " + sub_command_names(*at);
        at = next;
        path += " " + word;
      }
    if (!at->get_subcommands({}).empty() &&
        at->get_require_subcommand_min() > 0)
      return path + ": a verb is required: " + sub_command_names(*at) + " (" +
             path + " --help)";
    return path + ": " + what + " (" + path + " --help)";
  }
} // namespace

int
main(int argc, char **argv)
{
  using namespace cohflow;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);

  CLI::App cli{"cohflow: DEM-calibrated cohesive mu(I) rheology and "
               "continuum granular flows",
               "cohflow"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version",
                       coupling::code_version() + " (git " +
                         coupling::git_revision() + ")");

  cli.add_subcommand("info", "print versions of cohflow and its libraries")
    ->callback([] { apps::print_info(std::cout); });
  int table_exit_code = 0;
  apps::add_table_command(cli, table_exit_code); // verb_table.cc

  auto                             verbs = apps::make_verbs();
  std::vector<apps::DriverOptions> options(verbs.size());
  int                              exit_code = 0;
  for (std::size_t i = 0; i < verbs.size(); ++i)
    {
      auto &verb = *verbs[i];
      auto &o    = options[i];
      auto *sub  = cli.add_subcommand(verb.name(), verb.summary());
      sub->add_option("parameter_file",
                      o.parameter_file,
                      "parameter file (.prm or .json)");
      sub->add_option("-o,--output",
                      o.output,
                      "output directory (default: out/<file stem>)");
      sub->add_flag("--force", o.force, "overwrite existing results");
      if (verb.can_resume())
        sub->add_flag("--resume",
                      o.resume,
                      "continue an interrupted run from its last checkpoint");
      sub->add_flag("-q,--quiet", o.quiet, "no progress output");
      sub->add_flag("--print-parameters",
                    o.print_parameters,
                    "print the documented default parameter file and exit");
      verb.add_options(*sub);
      sub->callback(
        [&verb, &o, &exit_code] { exit_code = apps::drive(verb, o); });
    }

  try
    {
      cli.parse(argc, argv);
    }
  catch (const CLI::ParseError &e)
    {
      if (e.get_exit_code() == 0) // --help, --version
        return cli.exit(e);
      // Every command-line error is a refusal before any work: exit 2, as
      // docs/cli.md says (CLI11's own codes are 105, 106, 109, ...).
      if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
        std::cerr << usage_problem(cli, argc, argv, e.what()) << std::endl;
      return exit_user_error;
    }
  catch (const std::exception &e)
    {
      std::cerr << "cohflow: error: " << e.what() << std::endl;
      return 1;
    }
  return exit_code != 0 ? exit_code : table_exit_code;
}
