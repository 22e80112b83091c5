// `cohflow flow`'s parse-time refusals that need no solve: a law that does
// not read the grains' adhesion force, with a nonzero one.
#include <deal.II/base/parameter_handler.h>

#include <flow_parameters.h>
#include <gtest/gtest.h>
#include <parameter_file.h>

#include <string>

using namespace cohflow;

namespace
{
  /// Parses @p text (.prm syntax) as `cohflow flow` does.
  void
  parse(const std::string &text)
  {
    dealii::ParameterHandler prm;
    apps::FlowParameters::declare_parameters(prm);
    prm.parse_input_from_string(text);
    apps::FlowParameters parameters;
    parameters.parse_parameters(prm);
  }

  std::string
  with(const std::string &model, double adhesion_force)
  {
    return "subsection Grains\n  set Adhesion force = " +
           std::to_string(adhesion_force) +
           "\nend\nsubsection Rheology\n  set Model = " + model +
           "\n  set Cohesion = 40\nend\n";
  }
} // namespace

TEST(FlowParameters, ALawWithoutAdhesionRefusesANonzeroAdhesionForce)
{
  for (const std::string model : {"mu(I)", "constant cohesion"})
    {
      try
        {
          parse(with(model, 1.0));
          ADD_FAILURE() << model << " with fc = 1 was accepted";
        }
      catch (const apps::ParameterError &e)
        {
          // Located at Rheology/Model, naming the entry that carries fc
          // and the two ways out.
          EXPECT_EQ(e.subsection, std::vector<std::string>{"Rheology"});
          EXPECT_EQ(e.entry, "Model");
          const std::string what = e.what();
          EXPECT_NE(what.find("Grains/Adhesion force = 1"), std::string::npos)
            << what;
          EXPECT_NE(what.find("use a cohesive model"), std::string::npos);
          EXPECT_NE(what.find("set Grains/Adhesion force = 0"),
                    std::string::npos);
        }
      EXPECT_NO_THROW(parse(with(model, 0.0))) << model;
    }
  // The laws that read fc take it.
  EXPECT_NO_THROW(parse(with("cohesive mu(I)", 1.0)));
}
