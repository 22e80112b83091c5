// `cohflow flow scene.prm`: a fully developed continuum flow (inclined
// plane, vertical chute, inclined channel) with the rheology chosen by name.
#include <deal.II/base/mpi.h>

#include <continuum/shear_flow.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_registry.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include "flow_parameters.h"
#include "parameter_file.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    // The coverage of every rank: counts add up, ranges widen.
    coupling::QueryCoverage
    over_all_ranks(coupling::QueryCoverage c)
    {
      using namespace dealii::Utilities::MPI;
      const MPI_Comm comm = MPI_COMM_WORLD;
      for (auto *n : {&c.n_queries,
                      &c.n_inside,
                      &c.n_below_I,
                      &c.n_above_I,
                      &c.n_below_eta,
                      &c.n_above_eta,
                      &c.n_flagged,
                      &c.n_with_error})
        *n = sum(*n, comm);
      c.sum_relative_error = sum(c.sum_relative_error, comm);
      c.min_I              = min(c.min_I, comm);
      c.min_eta            = min(c.min_eta, comm);
      c.max_I              = max(c.max_I, comm);
      c.max_eta            = max(c.max_eta, comm);
      c.max_relative_error = max(c.max_relative_error, comm);
      return c;
    }

    // A law with a bounded domain (a table): coverage.json, and the same in
    // words appended to summary.txt and printed.
    void
    report_coverage(const coupling::Rheology    &law,
                    const std::filesystem::path &dir,
                    bool                         quiet)
    {
      const auto c = over_all_ranks(law.coverage());
      if (!c.tracked ||
          dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
        return;
      std::string text = c.to_text();
      if (const auto note = c.message(); !note.empty())
        text += "note: " + note + "\n";
      coupling::write_text_atomically(dir / "coverage.json", c.to_json());
      std::ostringstream summary;
      summary << std::ifstream(dir / "summary.txt").rdbuf();
      coupling::write_text_atomically(dir / "summary.txt",
                                      summary.str() + text);
      if (!quiet)
        std::cout << text;
    }

    class FlowVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "flow";
      }

      std::string
      summary() const override
      {
        return "continuum cohesive mu(I) flow: inclined plane, vertical "
               "chute, inclined channel";
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        FlowParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
        try
          {
            coupling::validate(parameters.rheology_parameters().grains,
                               parameters.rheology_parameters().coefficients);
          }
        catch (const std::invalid_argument &e)
          {
            throw ParameterError({"Rheology"}, "Model", e.what());
          }
      }

      int
      run(const RunContext &context) override
      {
        const auto law =
          coupling::create_rheology(parameters.rheology.model,
                                    parameters.rheology_parameters());
        continuum::ShearFlow solver(parameters.problem(), *law);
        // The reference profile and the flow-curve checks do not count as
        // queries (UncountedQueries): the coverage is the solver's.
        const auto result =
          solver.run({context.output.path(), context.quiet, true});
        report_coverage(*law, context.output.path(), context.quiet);
        if (!context.quiet)
          std::cout << "outputs in " << context.output.path().string()
                    << ": profile.png, profile.csv, summary.json, "
                       "summary.txt, solution.pvd"
                    << std::endl;
        return result.converged ? 0 : 1;
      }

    private:
      FlowParameters parameters;
    };
  } // namespace

  std::unique_ptr<Verb>
  make_flow_verb()
  {
    return std::make_unique<FlowVerb>();
  }
} // namespace cohflow::apps
