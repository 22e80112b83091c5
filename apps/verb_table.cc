// `cohflow table info T.h5`, `cohflow table export T.h5 --csv OUT
// [--law NAME]` (NAME: a registered rheology, evaluated at each point's
// measured I and eta in an extra column),
// `cohflow table plot T.h5 [--output DIR]`: read a rheology table written
// by `cohflow calibrate`. No parameter file. A missing, foreign or damaged
// table is refused with exit code 2 and one clear message.
// `cohflow table fit T.h5 --output F.h5`: (re)fit the closed forms on the
// points a table has (a campaign still running or stopped part-way).
// `cohflow table upgrade OLD.h5 --output NEW.h5`: rewrite a table of
// HDF5's earliest format (no metadata checksums; other verbs refuse it)
// in the checksummed one: the same contents, last written now.
// `cohflow table closed-form OUT.h5`: a table in the same format holding the
// paper's closed-form law at grid points (not DEM data; docs/flow.md).

#include <deal.II/base/mpi.h>

#include <coupling/figures.h>
#include <coupling/fits.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_registry.h>
#include <coupling/rheology_table.h>
#include <coupling/rheology_tabulated.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>

#include "calibrate_parameters.h"

namespace cohflow::apps
{
  namespace
  {
    constexpr int exit_user_error = 2;

    struct TableOptions
    {
      std::filesystem::path table;
      std::filesystem::path csv;
      std::string           law; // export: evaluate this rheology too
      std::filesystem::path output;
      bool                  force = false;
      // closed-form: the grid and the stated relative standard error
      double      I_min = 1e-3, I_max = 0.5, eta_max = 20;
      std::size_t I_points = 17, eta_points = 11;
      double      relative_error = 0.01;
      // fit
      coupling::CalibrationOptions fit;
      // subsample: keep every k-th node of each axis (and the last)
      std::size_t         I_every = 1, eta_every = 1;
      std::vector<double> I_values, eta_values; // or these nodes
      // upgrade: read a table of the format without checksums
      coupling::FormatWithoutChecksums old_format =
        coupling::FormatWithoutChecksums::refuse;
    };

    /// The indices of @p axis to keep: the nodes at @p values if any
    /// (each must be a node), else every @p k-th and the last.
    std::vector<std::size_t>
    kept_nodes(const std::vector<double> &axis,
               const std::vector<double> &values,
               std::size_t                k,
               const std::string         &option)
    {
      if (values.empty())
        return coupling::every_kth_node(axis.size(), k);
      std::vector<std::size_t> kept;
      for (const double v : values)
        {
          const auto at = std::find_if(axis.begin(), axis.end(), [v](double x) {
            return std::abs(x - v) <= 1e-9 * std::max(1.0, std::abs(v));
          });
          if (at == axis.end())
            throw coupling::OutputError(option + ": " + std::to_string(v) +
                                        " is not a node of the table");
          kept.push_back(at - axis.begin());
        }
      std::sort(kept.begin(), kept.end());
      kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
      return kept;
    }

    /// Runs @p action on the table (rank 0 only); user errors -> 2.
    int
    with_table(
      const TableOptions                                        &o,
      const std::function<int(const coupling::RheologyTable &)> &action)
    {
      if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
        return 0;
      if (o.table.empty())
        {
          std::cerr << "cohflow table: a rheology table file is required"
                    << std::endl;
          return exit_user_error;
        }
      try
        {
          return action(coupling::read_table(o.table, o.old_format));
        }
      catch (const coupling::TableError &e)
        {
          std::cerr << "cohflow table: " << e.what() << std::endl;
        }
      catch (const coupling::OutputError &e)
        {
          std::cerr << "cohflow table: " << e.what() << std::endl;
        }
      return exit_user_error;
    }

    /// A file the sub-command would write must not exist, unless --force.
    void
    refuse_existing(const std::filesystem::path &file, bool force)
    {
      if (std::filesystem::exists(file) && !force)
        throw coupling::OutputError("'" + file.string() +
                                    "' exists; use --force to overwrite it");
    }

    /// q/p of the registered law @p name at each point's measured (I, eta),
    /// in the order of table_csv()'s rows ("nan" where either is unknown).
    /// The law's "Table file" is the table itself, so "DEM table" and "DEM
    /// table fit" read it.
    std::vector<std::string>
    law_column(const std::string             &name,
               const std::filesystem::path   &file,
               const coupling::RheologyTable &t)
    {
      // q/p of these laws depends on (I, eta) only: unit grains, and
      // eta = fc/(p d) set by p = 1/eta (fc = 0 and p = 1 at eta = 0), as in
      // coupling::closed_form_table().
      coupling::RheologyParameters        prm{{1, 1, 1}, {}, {file}};
      std::unique_ptr<coupling::Rheology> cohesive, dry;
      try
        {
          cohesive                  = coupling::create_rheology(name, prm);
          prm.grains.adhesion_force = 0;
          dry                       = coupling::create_rheology(name, prm);
        }
      catch (const std::invalid_argument &e) // UnknownRheology included
        {
          throw coupling::OutputError("--law: " + std::string(e.what()));
        }
      std::vector<std::string> column;
      for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
        for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
          {
            const auto  &fields = t.point(i, j).fields;
            const double I      = fields.at("inertial_number").mean;
            const double eta    = fields.at("adhesion_index").mean;
            if (!(std::isfinite(I) && I >= 0 && std::isfinite(eta) && eta >= 0))
              {
                column.emplace_back("nan");
                continue;
              }
            const double p = eta > 0 ? 1 / eta : 1;
            const auto s = (eta > 0 ? cohesive : dry)->at_inertial_number(I, p);
            char       text[32];
            std::snprintf(text, sizeof text, "%.10g", s.shear_stress / p);
            column.emplace_back(text);
          }
      return column;
    }

    int
    export_csv(const TableOptions &o, const coupling::RheologyTable &t)
    {
      if (o.csv.empty())
        throw coupling::OutputError("export needs --csv FILE");
      refuse_existing(o.csv, o.force);
      std::string csv = coupling::table_csv(t);
      if (!o.law.empty())
        {
          const auto         column = law_column(o.law, o.table, t);
          std::istringstream in(csv);
          std::ostringstream out;
          std::string        line;
          std::getline(in, line);
          out << line << ",law_q_over_p\n";
          for (const auto &value : column)
            {
              std::getline(in, line);
              out << line << "," << value << "\n";
            }
          csv = out.str();
        }
      coupling::write_text_atomically(o.csv, csv);
      return 0;
    }

    int
    plot(const TableOptions &o, const coupling::RheologyTable &t)
    {
      const auto dir = o.output.empty() ?
                         std::filesystem::path("out") /
                           (o.table.stem().string() + "_figures") :
                         o.output;
      // A second writer is refused, as for every verb's output directory.
      const coupling::DirectoryLock   lock(dir,
                                         "cohflow table plot " +
                                           o.table.string());
      const coupling::OutputDirectory out(
        dir,
        o.force ? coupling::ExistingResults::overwrite :
                  coupling::ExistingResults::refuse);
      const auto problem = coupling::write_figures(t, out.path());
      if (!problem.empty())
        {
          std::cerr << "cohflow table: " << problem << std::endl;
          return 1;
        }
      std::cout << "figures in " << out.path().string() << std::endl;
      if (const auto missing = coupling::quantities_not_plotted(t);
          !missing.empty())
        {
          std::string names;
          for (const auto &q : missing)
            names += (names.empty() ? "" : ", ") + q;
          std::cerr << "cohflow table: note: '" << o.table.string()
                    << "' has no finite " << names
                    << " (NaN at every point): those panels say so instead "
                       "of a plot"
                    << std::endl;
        }
      return 0;
    }

    int
    fit(const TableOptions &o, coupling::RheologyTable t)
    {
      if (o.output.empty())
        throw coupling::OutputError("fit needs --output FILE.h5");
      refuse_existing(o.output, o.force);
      t.provenance.material = table_material(t); // recorded from now on
      coupling::calibrate(t, o.fit);
      coupling::write_table(o.output, t);
      std::cout << coupling::table_info(t);
      return 0;
    }

    /// A calibration with fewer cells, from the cells the table has
    /// (docs/accuracy.md, the pipeline study).
    int
    subsample(const TableOptions &o, const coupling::RheologyTable &t)
    {
      if (o.output.empty())
        throw coupling::OutputError("subsample needs --output FILE.h5");
      if (o.I_every < 1 || o.eta_every < 1)
        throw coupling::OutputError("--I-every and --eta-every must be >= 1");
      refuse_existing(o.output, o.force);
      auto sub = coupling::sub_table(
        t,
        kept_nodes(t.inertial_numbers(), o.I_values, o.I_every, "--I-values"),
        kept_nodes(
          t.adhesion_indices(), o.eta_values, o.eta_every, "--eta-values"));
      sub.provenance.material = table_material(t);
      coupling::calibrate(sub, o.fit);
      coupling::write_table(o.output, sub);
      std::cout << coupling::table_info(sub);
      return 0;
    }

    int
    upgrade(const TableOptions &o, const coupling::RheologyTable &t)
    {
      if (o.output.empty())
        throw coupling::OutputError("upgrade needs --output FILE.h5");
      refuse_existing(o.output, o.force);
      coupling::write_table(o.output, t);
      std::cout << "wrote " << o.output.string()
                << " (the same table, in HDF5's checksummed format)"
                << std::endl;
      return 0;
    }

    int
    closed_form(const TableOptions &o)
    {
      if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
        return 0;
      if (o.table.empty() || (std::filesystem::exists(o.table) && !o.force))
        {
          std::cerr << "cohflow table closed-form: "
                    << (o.table.empty() ?
                          "an output file is required" :
                          "'" + o.table.string() + "' exists; use --force")
                    << std::endl;
          return exit_user_error;
        }
      if (!(o.I_min > 0 && o.I_max > o.I_min && o.eta_max > 0 &&
            o.I_points >= 2 && o.eta_points >= 2 && o.relative_error >= 0))
        {
          std::cerr << "cohflow table closed-form: need 0 < I-min < I-max, "
                       "eta-max > 0, two or more points per axis and a "
                       "relative error >= 0"
                    << std::endl;
          return exit_user_error;
        }
      coupling::write_table(
        o.table,
        coupling::closed_form_table(
          {},
          coupling::spaced(o.I_min, o.I_max, o.I_points, true),
          coupling::spaced(0, o.eta_max, o.eta_points, false),
          o.relative_error));
      std::cout << "wrote " << o.table.string()
                << " (closed-form cohesive mu(I), paper coefficients; not "
                   "DEM data)"
                << std::endl;
      return 0;
    }
  } // namespace

  void
  add_table_command(CLI::App &cli, int &exit_code)
  {
    static TableOptions o; // lives as long as the parse
    auto               *table = cli.add_subcommand(
      "table",
      "inspect a rheology table: info, export --csv, plot, fit, subsample, "
                    "upgrade, closed-form");
    table->require_subcommand(1);

    auto *info = table->add_subcommand("info", "summarize a rheology table");
    info->add_option("table", o.table, "rheology table (.h5)");
    info->callback([&exit_code] {
      exit_code = with_table(o, [](const coupling::RheologyTable &t) {
        std::cout << coupling::table_info(t);
        if (!t.provenance.material)
          if (const auto m = table_material(t))
            std::cout << "  material (from its campaign parameters): "
                      << coupling::describe(*m) << "\n";
        return 0;
      });
    });

    auto *exp = table->add_subcommand("export", "write the table as CSV");
    exp->add_option("table", o.table, "rheology table (.h5)");
    exp->add_option("--csv", o.csv, "CSV file to write");
    exp->add_option("--law",
                    o.law,
                    "add a column law_q_over_p: q/p of this registered "
                    "rheology (e.g. 'cohesive mu(I)', the paper's closed "
                    "form; 'DEM table fit', the table's own fits) at each "
                    "point's measured I and eta");
    exp->add_flag("--force", o.force, "overwrite an existing CSV file");
    exp->callback([&exit_code] {
      exit_code = with_table(o, [](const coupling::RheologyTable &t) {
        return export_csv(o, t);
      });
    });

    auto *fig = table->add_subcommand("plot", "write the paper's figures");
    fig->add_option("table", o.table, "rheology table (.h5)");
    fig->add_option("-o,--output",
                    o.output,
                    "output directory (default: out/<table stem>_figures)");
    fig->add_flag("--force", o.force, "write into a non-empty directory");
    fig->callback([&exit_code] {
      exit_code = with_table(o, [](const coupling::RheologyTable &t) {
        return plot(o, t);
      });
    });

    auto *ft = table->add_subcommand(
      "fit",
      "fit the closed forms on the points the table has (also part-way "
      "through a campaign) and write the table with its fits");
    ft->add_option("table", o.table, "rheology table (.h5)");
    ft->add_option("-o,--output", o.output, "table to write (.h5)");
    ft->add_flag("--include-not-converged",
                 o.fit.include_not_converged,
                 "also fit points flagged not converged");
    ft->add_option("--maximum-alpha",
                   o.fit.alpha_max,
                   "upper end of the alpha scan of the collapse fit");
    ft->add_flag("--force", o.force, "overwrite an existing file");
    ft->callback([&exit_code] {
      exit_code = with_table(o, [](const coupling::RheologyTable &t) {
        return fit(o, t);
      });
    });

    auto *sub = table->add_subcommand(
      "subsample",
      "keep every k-th I and eta node of a table (and each axis' last), "
      "refit, and write it: what fewer DEM cells would have given");
    sub->add_option("table", o.table, "rheology table (.h5)");
    sub->add_option("-o,--output", o.output, "table to write (.h5)");
    sub->add_option("--I-every", o.I_every, "keep every k-th I node");
    sub->add_option("--eta-every", o.eta_every, "keep every k-th eta node");
    sub->add_option("--I-values", o.I_values, "keep these I nodes instead")
      ->delimiter(',');
    sub
      ->add_option("--eta-values", o.eta_values, "keep these eta nodes instead")
      ->delimiter(',');
    sub->add_flag("--include-not-converged",
                  o.fit.include_not_converged,
                  "also fit points flagged not converged");
    sub->add_flag("--force", o.force, "overwrite an existing file");
    sub->callback([&exit_code] {
      exit_code = with_table(o, [](const coupling::RheologyTable &t) {
        return subsample(o, t);
      });
    });

    auto *up = table->add_subcommand(
      "upgrade",
      "rewrite a table of HDF5's earliest format (no metadata checksums, "
      "refused by the other verbs) in the checksummed one; read it only if "
      "you trust it");
    up->add_option("table", o.table, "rheology table (.h5)");
    up->add_option("-o,--output", o.output, "table to write (.h5)");
    up->add_flag("--force", o.force, "overwrite an existing file");
    up->callback([&exit_code] {
      o.old_format = coupling::FormatWithoutChecksums::read;
      exit_code    = with_table(o, [](const coupling::RheologyTable &t) {
        return upgrade(o, t);
      });
    });

    auto *cf = table->add_subcommand(
      "closed-form",
      "write a table of the paper's closed-form law at grid points (for "
      "tests and scenes; not DEM data)");
    cf->add_option("table", o.table, "table to write (.h5)");
    cf->add_option("--I-min", o.I_min, "smallest I (log-spaced axis)");
    cf->add_option("--I-max", o.I_max, "largest I");
    cf->add_option("--I-points", o.I_points, "points on the I axis");
    cf->add_option("--eta-max", o.eta_max, "largest eta (linear from 0)");
    cf->add_option("--eta-points", o.eta_points, "points on the eta axis");
    cf->add_option("--relative-error",
                   o.relative_error,
                   "stated standard error of q/p and c/p, relative");
    cf->add_flag("--force", o.force, "overwrite an existing file");
    cf->callback([&exit_code] { exit_code = closed_form(o); });
  }
} // namespace cohflow::apps
