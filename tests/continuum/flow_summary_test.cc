// The summary's formats without solving anything: the scene's names for
// its quantities, no reference error where there is none, and JSON that
// stays JSON whatever the numbers are.
#include <continuum/flow_summary.h>

#include <gtest/gtest.h>
#include <scratch.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

using namespace cohflow;

namespace
{
  continuum::FlowSummary
  chute_summary()
  {
    continuum::FlowSummary s;
    s.scene            = "vertical chute";
    s.rheology         = "mu(I)";
    s.names            = {"centre velocity", "plug half-width"};
    s.surface_velocity = 0.43;
    s.plug_thickness   = 0.0099;
    s.reference        = "vertical chute closed form";
    s.diagnosis        = "a \"quoted\" note\nover two lines";
    return s;
  }

  /// Whether python3's JSON parser accepts @p text; skipped (true) where
  /// there is no python3.
  bool
  parses_as_json(const std::string &text, const std::string &name)
  {
    if (std::system("python3 -c '' > /dev/null 2>&1") != 0)
      return true;
    const auto file = cohflow::testing::scratch_file("flow_summary", name);
    std::ofstream(file) << text;
    const std::string command =
      "python3 -m json.tool '" + file.string() + "' > /dev/null 2>&1";
    return std::system(command.c_str()) == 0;
  }
} // namespace

TEST(FlowSummary, TextUsesTheSceneNamesAndOmitsAMissingError)
{
  auto              s        = chute_summary();
  const std::string no_error = s.to_text();
  EXPECT_NE(no_error.find("centre velocity 0.43 m/s, plug half-width 0.0099"),
            std::string::npos)
    << no_error;
  EXPECT_EQ(no_error.find("surface velocity"), std::string::npos);
  EXPECT_EQ(no_error.find("plug thickness"), std::string::npos);
  EXPECT_EQ(no_error.find("L2"), std::string::npos) << no_error;
  s.reference_l2_error = 7.8e-5;
  EXPECT_NE(s.to_text().find("relative L2 error 7.8e-05"), std::string::npos)
    << s.to_text();
}

TEST(FlowSummary, JsonHasNullWhereThereIsNoNumber)
{
  auto s = chute_summary();
  // The keys stay those of every scene; the names say what they are.
  const std::string json = s.to_json();
  EXPECT_NE(json.find("\"surface_velocity\": 0.43"), std::string::npos);
  EXPECT_NE(json.find("\"surface_velocity_name\": \"centre velocity\""),
            std::string::npos);
  EXPECT_NE(json.find("\"plug_thickness_name\": \"plug half-width\""),
            std::string::npos);
  EXPECT_NE(json.find("\"reference_l2_error\": null"), std::string::npos)
    << json;
  EXPECT_TRUE(parses_as_json(json, "no_error.json")) << json;
  // A stopped iteration's residual is not a number: null, not "nan".
  s.final_residual          = std::numeric_limits<double>::quiet_NaN();
  s.roundoff_floor          = std::numeric_limits<double>::infinity();
  s.reference_l2_error      = 1e-3;
  const std::string stopped = s.to_json();
  EXPECT_NE(stopped.find("\"final_residual\": null"), std::string::npos);
  EXPECT_NE(stopped.find("\"roundoff_floor\": null"), std::string::npos);
  EXPECT_NE(stopped.find("\"reference_l2_error\": 0.001"), std::string::npos);
  EXPECT_EQ(stopped.find(": nan"), std::string::npos) << stopped;
  EXPECT_EQ(stopped.find(": inf"), std::string::npos) << stopped;
  EXPECT_TRUE(parses_as_json(stopped, "stopped.json")) << stopped;
}

TEST(FlowSummary, JsonHasTheChutesOwnKeysBesideTheGenericOnes)
{
  // The chute's quantities under their names (centre_velocity,
  // plug_half_width, and the reference's), and the generic keys every
  // reader of summary.json uses, for every scene; a plane writes each key
  // once (its names are the generic ones).
  auto s                       = chute_summary();
  s.reference_surface_velocity = 0.435;
  s.reference_plug_thickness   = 0.00985;
  const std::string chute      = s.to_json();
  for (const char *key : {"\"centre_velocity\": 0.43",
                          "\"reference_centre_velocity\": 0.435",
                          "\"plug_half_width\": 0.0099",
                          "\"reference_plug_half_width\": 0.00985",
                          "\"surface_velocity\": 0.43",
                          "\"plug_thickness\": 0.0099"})
    EXPECT_NE(chute.find(key), std::string::npos) << key << "\n" << chute;
  EXPECT_TRUE(parses_as_json(chute, "chute.json")) << chute;
  continuum::FlowSummary plane;
  const std::string      json  = plane.to_json();
  const auto             count = [&](const std::string &key) {
    std::size_t n = 0;
    for (auto at = json.find(key); at != std::string::npos;
         at      = json.find(key, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count("\"surface_velocity\":"), 1u);
  EXPECT_EQ(count("\"plug_thickness\":"), 1u);
  EXPECT_EQ(json.find("centre_velocity"), std::string::npos);
}

TEST(FlowSummary, TextSaysHowThePlugWasFound)
{
  auto s                         = chute_summary();
  s.plug_method                  = "equilibrium";
  s.plug_thickness_from_solution = 0.00991;
  EXPECT_NE(s.to_text().find("plug half-width 0.0099 m (from the equilibrium "
                             "stress; the finite-element stress gives 0.00991 "
                             "m)"),
            std::string::npos)
    << s.to_text();
  s.plug_method = "finite-element stress";
  EXPECT_NE(s.to_text().find("0.0099 m (from the finite-element stress)"),
            std::string::npos)
    << s.to_text();
  s.regularization_error        = 8.1e-6;
  s.regularization_error_method = "1D";
  s.epsilon                     = 1e-3;
  EXPECT_NE(s.to_text().find("regularization error (epsilon = 0.001, no mesh "
                             "removes it): 8.1e-06 (1D)"),
            std::string::npos)
    << s.to_text();
  EXPECT_NE(s.to_json().find("\"regularization_error\": 8.1e-06"),
            std::string::npos);
}
