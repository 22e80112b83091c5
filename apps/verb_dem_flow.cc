// `cohflow dem-flow scene.prm`: a gravity-driven DEM flow (inclined plane
// or vertical chute, dem/gravity_flow.h) run to its steady state and
// time-averaged into coarse-grained profiles; --resume continues from the
// last checkpoint with identical results.

#include <iostream>

#include "dem_flow_run.h"
#include "interrupt.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    class DemFlowVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "dem-flow";
      }

      std::vector<std::string>
      owned_files() const override
      {
        return {"summary.json",
                "profile.csv",
                "series.csv",
                "run.log",
                "checkpoint.bin",
                "particles.pvd",
                "contacts.pvd",
                "particles_*.vtu",
                "contacts_*.vtp",
                "force_network.*",
                "velocity_profile.*"};
      }

      std::string
      summary() const override
      {
        return "gravity-driven DEM flow (inclined plane, vertical chute) to "
               "its steady state: coarse-grained profiles";
      }

      bool
      can_resume() const override
      {
        return true;
      }

      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        return std::filesystem::exists(output.file("summary.json")) &&
               !std::filesystem::exists(output.file("checkpoint.bin"));
      }

      bool
      stops_on_signal() const override
      {
        return true;
      }

      bool
      serial() const override
      {
        return true;
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        DemFlowParameters::declare_parameters(prm);
      }

      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
      }

      int
      run(const RunContext &context) override
      {
        try
          {
            DemFlowRun run(parameters,
                           context.output.path(),
                           context.output.resuming(),
                           context.quiet);
            if (run.execute(context.parameters_text))
              return run.runner().status() ==
                         coupling::GravityFlowStatus::done ?
                       0 :
                       1;
            std::cerr << "cohflow dem-flow: interrupted at t = "
                      << run.runner().cell().flow_time() << " t0";
            if (parameters.run.checkpoint_interval > 0)
              std::cerr << "; continue with: "
                        << resume_command("dem-flow",
                                          context.parameter_file,
                                          context.output.path());
            std::cerr << std::endl;
            return interrupted_exit_code();
          }
        catch (const coupling::OutputError &e)
          {
            std::cerr << "cohflow: " << e.what() << std::endl;
            return 2;
          }
      }

    private:
      DemFlowParameters parameters;
    };
  } // namespace

  std::unique_ptr<Verb>
  make_dem_flow_verb()
  {
    return std::make_unique<DemFlowVerb>();
  }
} // namespace cohflow::apps
