// `cohflow flow scene.prm`: a fully developed continuum flow (inclined
// plane, vertical chute, inclined channel) with the rheology chosen by name.
#include <continuum/shear_flow.h>
#include <coupling/rheology_registry.h>

#include <iostream>

#include "flow_parameters.h"
#include "parameter_file.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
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
        const auto           result =
          solver.run({context.output.path(), context.quiet, true});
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
