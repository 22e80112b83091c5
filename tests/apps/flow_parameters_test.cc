// `cohflow flow`'s parse-time refusals that need no solve: a law that does
// not read the grains' adhesion force, with a nonzero one; an initial guess
// off the scene's profile.
#include <deal.II/base/parameter_handler.h>

#include <flow_parameters.h>
#include <gtest/gtest.h>
#include <parameter_file.h>

#include <fstream>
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

// Nonlinear solver/Initial guess: a profile.csv of this scene's span, read
// and checked at parse time; every refusal names the entry and says why.
TEST(FlowParameters, AnInitialGuessIsAProfileOfThisScenesSpan)
{
  const auto file = [](const std::string &name, const std::string &text) {
    const std::string path = ::testing::TempDir() + name;
    std::ofstream(path) << text;
    return path;
  };
  const auto guess = [](const std::string &path, const std::string &scene) {
    return "subsection Scene\n  set Scene = " + scene +
           "\n  set Depth = 0.04\nend\n"
           "subsection Nonlinear solver\n  set Initial guess = " +
           path + "\nend\n";
  };
  const std::string plane =
    file("plane.csv", "z,u,p\n0,0,9\n0.02,1,5\n0.04,1.5,0\n");
  EXPECT_NO_THROW(parse(guess(plane, "inclined plane")));

  const auto refusal = [&](const std::string &text) {
    try
      {
        parse(text);
      }
    catch (const apps::ParameterError &e)
      {
        EXPECT_EQ(e.entry, "Initial guess");
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  EXPECT_NE(refusal(guess(plane, "inclined channel")).find("centre line"),
            std::string::npos);
  EXPECT_NE(refusal(
              guess(file("short.csv", "z,u\n0,0\n0.03,1\n"), "inclined plane"))
              .find("this scene's profile [0, 0.04]"),
            std::string::npos);
  EXPECT_NE(refusal(
              guess(file("bad.csv", "z,u\n0,0\n0.02,oops\n"), "inclined plane"))
              .find("line 3: 'oops' is not a finite number"),
            std::string::npos);
  EXPECT_NE(refusal(guess(file("back.csv", "z,u\n0,0\n0.04,1\n0.02,2\n"),
                          "inclined plane"))
              .find("line 4: z does not increase"),
            std::string::npos);
  EXPECT_NE(refusal(guess(file("other.csv", "a,b\n0,0\n"), "inclined plane"))
              .find("not a profile.csv"),
            std::string::npos);
  EXPECT_NE(refusal(guess("/nonexistent/guess.csv", "inclined plane"))
              .find("cannot be read"),
            std::string::npos);
}
