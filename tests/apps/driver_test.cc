// The command-line driver: located parameter errors, the output rules and
// --print-parameters, exercised with a small verb defined here (the real
// verbs have their own regression cases through the `cohflow` binary).

#include <deal.II/base/patterns.h>

#include <driver.h>
#include <gtest/gtest.h>
#include <parameter_file.h>

#include <fstream>

namespace fs = std::filesystem;
using namespace cohflow::apps;

namespace
{
  // Declares one subsection like a real verb and writes one result file.
  class ProbeVerb : public Verb
  {
  public:
    std::string
    name() const override
    {
      return "probe";
    }
    std::string
    summary() const override
    {
      return "test verb";
    }
    void
    declare_parameters(dealii::ParameterHandler &prm) const override
    {
      prm.enter_subsection("Sample");
      prm.declare_entry("Number of disks",
                        "100",
                        dealii::Patterns::Integer(10, 1000000),
                        "Number of disks.");
      prm.declare_entry("Minimum diameter",
                        "1",
                        dealii::Patterns::Double(0, dealii::Patterns::Double::max_double_value),
                        "Smallest diameter.");
      prm.declare_entry("Maximum diameter",
                        "10",
                        dealii::Patterns::Double(0, dealii::Patterns::Double::max_double_value),
                        "Largest diameter.");
      prm.leave_subsection();
    }
    void
    parse_parameters(dealii::ParameterHandler &prm) override
    {
      prm.enter_subsection("Sample");
      n_disks = prm.get_integer("Number of disks");
      d_min   = prm.get_double("Minimum diameter");
      d_max   = prm.get_double("Maximum diameter");
      prm.leave_subsection();
      if (d_max < d_min)
        throw ParameterError({"Sample"},
                             "Maximum diameter",
                             "must be >= Minimum diameter (" +
                               std::to_string(d_min) + ")");
    }
    int
    run(const RunContext &context) override
    {
      ++n_runs;
      std::ofstream(context.output.file("result.txt")) << n_disks << "\n";
      return 0;
    }

    long   n_disks = 0;
    double d_min = 0, d_max = 0;
    int    n_runs = 0;
  };

  struct DriverTest : ::testing::Test
  {
    fs::path dir = fs::temp_directory_path() /
                   ("cohflow_driver_" + std::to_string(getpid()) + "_" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());

    void
    SetUp() override
    {
      fs::remove_all(dir);
      fs::create_directories(dir);
    }
    void
    TearDown() override
    {
      fs::remove_all(dir);
    }

    fs::path
    write_prm(const std::string &body)
    {
      const fs::path file = dir / "scene.prm";
      std::ofstream(file) << body;
      return file;
    }

    // Runs the probe verb; returns exit code, stores stderr in `messages`.
    int
    drive_probe(const fs::path &prm, bool force = false)
    {
      DriverOptions options;
      options.parameter_file = prm;
      options.output         = dir / "out";
      options.force          = force;
      options.quiet          = true;
      ::testing::internal::CaptureStderr();
      const int code = drive(verb, options);
      messages       = ::testing::internal::GetCapturedStderr();
      return code;
    }

    ProbeVerb   verb;
    std::string messages;
  };

  const std::string good = "# a scene\n"
                           "subsection Sample\n"
                           "  set Number of disks  = 200\n"
                           "  set Minimum diameter = 1\n"
                           "  set Maximum diameter = 10\n"
                           "end\n";
} // namespace

TEST_F(DriverTest, GoodFileRunsAndRecordsParameters)
{
  EXPECT_EQ(drive_probe(write_prm(good)), 0);
  EXPECT_EQ(verb.n_runs, 1);
  EXPECT_EQ(verb.n_disks, 200);
  EXPECT_TRUE(fs::exists(dir / "out" / "result.txt"));
  std::ifstream      used(dir / "out" / "parameters.prm");
  const std::string  text{std::istreambuf_iterator<char>(used), {}};
  EXPECT_NE(text.find("Number of disks"), std::string::npos);
  EXPECT_NE(text.find("200"), std::string::npos);
}

TEST_F(DriverTest, TypoNamesFileLineAndEntry)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Number of disks  = 200\n"
                             "  set Minimum diamter  = 1\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_NE(messages.find(prm.string()), std::string::npos) << messages;
  EXPECT_NE(messages.find("Line <3>"), std::string::npos) << messages;
  EXPECT_NE(messages.find("Minimum diamter"), std::string::npos) << messages;
  EXPECT_NE(messages.find("subsection 'Sample'"), std::string::npos)
    << messages;
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, WrongTypeNamesEntryAndPattern)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Number of disks  = many\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_NE(messages.find("Line <2>"), std::string::npos) << messages;
  EXPECT_NE(messages.find("Number of disks"), std::string::npos) << messages;
  EXPECT_NE(messages.find("Integer range 10...1000000"), std::string::npos)
    << messages;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, OutOfRangeSaysWhatIsAllowed)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Minimum diameter = 1\n"
                             "  set Number of disks  = 5\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_NE(messages.find("Line <3>"), std::string::npos) << messages;
  EXPECT_NE(messages.find("Integer range 10...1000000"), std::string::npos)
    << messages;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, InconsistentValuesAreLocatedAtParseTime)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Minimum diameter = 2\n"
                             "\n"
                             "  set Maximum diameter = 1.5\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_NE(messages.find(prm.string() + ":4"), std::string::npos)
    << messages;
  EXPECT_NE(messages.find("'Sample/Maximum diameter'"), std::string::npos)
    << messages;
  EXPECT_NE(messages.find("must be >= Minimum diameter"), std::string::npos)
    << messages;
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, MissingFileIsRefused)
{
  EXPECT_EQ(drive_probe(dir / "nowhere.prm"), 2);
  EXPECT_NE(messages.find("does not exist"), std::string::npos) << messages;
}

TEST_F(DriverTest, ExistingResultsNeedForce)
{
  const auto prm = write_prm(good);
  ASSERT_EQ(drive_probe(prm), 0);
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_NE(messages.find("--force"), std::string::npos) << messages;
  EXPECT_EQ(verb.n_runs, 1);
  EXPECT_EQ(drive_probe(prm, /*force=*/true), 0);
  EXPECT_EQ(verb.n_runs, 2);
}

TEST_F(DriverTest, PrintParametersDocumentsEveryEntry)
{
  DriverOptions options;
  options.print_parameters = true;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(drive(verb, options), 0);
  const std::string text = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(text.find("subsection Sample"), std::string::npos) << text;
  EXPECT_NE(text.find("# Smallest diameter."), std::string::npos) << text;
  EXPECT_NE(text.find("# Allowed: [Integer range 10...1000000 (inclusive)]"),
            std::string::npos)
    << text;
  EXPECT_NE(text.find("set Number of disks = 100"), std::string::npos) << text;
  EXPECT_EQ(verb.n_runs, 0);

  // The printed file is itself a valid parameter file.
  dealii::ParameterHandler prm;
  verb.declare_parameters(prm);
  EXPECT_NO_THROW(parse_parameter_file(prm, write_prm(text)));
}

TEST(ParameterFile, LocatesEntriesInNestedSubsections)
{
  const fs::path file =
    fs::temp_directory_path() / ("cohflow_loc_" + std::to_string(getpid()));
  std::ofstream(file) << "set Top = 1\n"
                         "subsection A # comment\n"
                         "  subsection B\n"
                         "    set x   = 1 # first\n"
                         "  end\n"
                         "  set x = 2\n"
                         "end\n";
  EXPECT_EQ(line_of_entry(file, {}, "Top"), 1u);
  EXPECT_EQ(line_of_entry(file, {"A", "B"}, "x"), 4u);
  EXPECT_EQ(line_of_entry(file, {"A"}, "x"), 6u);
  EXPECT_EQ(line_of_entry(file, {"A"}, "y"), 0u);
  EXPECT_EQ(subsection_at_line(file, 4), (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(subsection_at_line(file, 6), (std::vector<std::string>{"A"}));
  fs::remove(file);
}
