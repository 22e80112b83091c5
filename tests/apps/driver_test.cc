// The command-line driver: located parameter errors, the output rules and
// --print-parameters, exercised with a small verb defined here (the real
// verbs have their own regression cases through the `cohflow` binary).

#include <deal.II/base/mpi.h>
#include <deal.II/base/patterns.h>

#include <continuum/collective.h>
#include <dem/build_info.h>

#include <driver.h>
#include <gtest/gtest.h>
#include <info.h>
#include <interrupt.h>
#include <parameter_file.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace cohflow::apps;

namespace
{
  bool
  is_root()
  {
    return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  }

  // Under mpirun all ranks share rank 0's scratch directory.
  fs::path
  scratch_dir()
  {
    const std::string name =
      "cohflow_driver_" + std::to_string(getpid()) + "_" +
      ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return fs::temp_directory_path() /
           dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, name, 0);
  }

  void
  barrier()
  {
    MPI_Barrier(MPI_COMM_WORLD);
  }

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
    std::vector<std::string>
    owned_files() const override
    {
      return {"result.txt", "snapshot_*.vtu", "cells/"};
    }
    void
    declare_parameters(dealii::ParameterHandler &prm) const override
    {
      prm.enter_subsection("Sample");
      prm.declare_entry("Number of disks",
                        "100",
                        dealii::Patterns::Integer(10, 1000000),
                        "Number of disks.");
      prm.declare_entry(
        "Minimum diameter",
        "1",
        dealii::Patterns::Double(0, dealii::Patterns::Double::max_double_value),
        "Smallest diameter.");
      prm.declare_entry(
        "Maximum diameter",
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
    bool
    can_resume() const override
    {
      return true;
    }
    bool
    has_finished(const cohflow::coupling::OutputDirectory &out) const override
    {
      return finished_once_written && fs::exists(out.file("result.txt"));
    }
    bool
    stops_on_signal() const override
    {
      return stoppable;
    }
    int
    run(const RunContext &context) override
    {
      ++n_runs;
      saw_resuming = context.output.resuming();
      const auto lock =
        cohflow::coupling::read_lock_holder(context.output.file(lock_name));
      // Other ranks may look after rank 0 has finished and released it.
      const bool own = lock && lock->pid == getpid();
      held_lock      = own == is_root();
      if (is_root())
        std::ofstream(context.output.file("result.txt")) << n_disks << "\n";
      if (signal_in_run != 0)
        {
          raise(signal_in_run);
          return stop_requested() ? interrupted_exit_code() : 0;
        }
      if (throw_in_run) // on every rank, as all_ranks_or_none() throws
        throw cohflow::continuum::CollectiveError("probe failed");
      if (throw_alone_in_run)
        throw std::runtime_error("probe failed alone");
      return exit_code;
    }

    static constexpr const char *lock_name =
      cohflow::coupling::DirectoryLock::file_name;

    long   n_disks = 0;
    double d_min = 0, d_max = 0;
    int    n_runs       = 0;
    bool   saw_resuming = false;
    bool   held_lock    = false; ///< rank 0 held the lock, no other rank did
    bool   finished_once_written = false; ///< has_finished(): result.txt
    bool   stoppable             = false;
    int    signal_in_run         = 0; ///< raised in run() when not 0
    bool   throw_in_run          = false;
    bool   throw_alone_in_run    = false;
    int    exit_code             = 0;
  };

  struct DriverTest : ::testing::Test
  {
    fs::path dir = scratch_dir();

    void
    SetUp() override
    {
      if (is_root())
        {
          fs::remove_all(dir);
          fs::create_directories(dir);
        }
      barrier();
    }
    void
    TearDown() override
    {
      barrier();
      if (is_root())
        fs::remove_all(dir);
    }

    fs::path
    write_prm(const std::string &body)
    {
      const fs::path file = dir / "scene.prm";
      if (is_root())
        std::ofstream(file) << body;
      barrier();
      return file;
    }

    // Runs the probe verb; returns exit code, stores stderr in `messages`.
    int
    drive_probe(const fs::path &prm, bool force = false, bool resume = false)
    {
      DriverOptions options;
      options.parameter_file = prm;
      options.output         = dir / "out";
      options.force          = force;
      options.resume         = resume;
      options.quiet          = true;
      ::testing::internal::CaptureStderr();
      ::testing::internal::CaptureStdout();
      const int code = drive(verb, options);
      said           = ::testing::internal::GetCapturedStdout();
      messages       = ::testing::internal::GetCapturedStderr();
      barrier(); // rank 0 has written everything it will write
      return code;
    }

    ProbeVerb   verb;
    std::string messages; ///< stderr
    std::string said;     ///< stdout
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
  std::ifstream     used(dir / "out" / "parameters.prm");
  const std::string text{std::istreambuf_iterator<char>(used), {}};
  EXPECT_NE(text.find("Number of disks"), std::string::npos);
  EXPECT_NE(text.find("200"), std::string::npos);
}

// Messages are printed by rank 0 only; other ranks check exit codes and files.
#define EXPECT_MESSAGE(text)                                             \
  do                                                                     \
    {                                                                    \
      if (is_root())                                                     \
        {                                                                \
          EXPECT_NE(messages.find(text), std::string::npos) << messages; \
        }                                                                \
    }                                                                    \
  while (false)

TEST_F(DriverTest, TypoNamesFileLineAndEntry)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Number of disks  = 200\n"
                             "  set Minimum diamter  = 1\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_MESSAGE(prm.string());
  EXPECT_MESSAGE("Line <3>");
  EXPECT_MESSAGE("Minimum diamter");
  EXPECT_MESSAGE("subsection 'Sample'");
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, WrongTypeNamesEntryAndPattern)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Number of disks  = many\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_MESSAGE("Line <2>");
  EXPECT_MESSAGE("Number of disks");
  EXPECT_MESSAGE("Integer range 10...1000000");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, OutOfRangeSaysWhatIsAllowed)
{
  const auto prm = write_prm("subsection Sample\n"
                             "  set Minimum diameter = 1\n"
                             "  set Number of disks  = 5\n"
                             "end\n");
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_MESSAGE("Line <3>");
  EXPECT_MESSAGE("Integer range 10...1000000");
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
  EXPECT_MESSAGE(prm.string() + ":4");
  EXPECT_MESSAGE("'Sample/Maximum diameter'");
  EXPECT_MESSAGE("must be >= Minimum diameter");
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(DriverTest, MissingFileIsRefused)
{
  EXPECT_EQ(drive_probe(dir / "nowhere.prm"), 2);
  EXPECT_MESSAGE("does not exist");
}

TEST_F(DriverTest, ExistingResultsNeedForce)
{
  const auto prm = write_prm(good);
  ASSERT_EQ(drive_probe(prm), 0);
  EXPECT_EQ(drive_probe(prm), 2);
  EXPECT_MESSAGE("--force");
  EXPECT_EQ(verb.n_runs, 1);
  EXPECT_EQ(drive_probe(prm, /*force=*/true), 0);
  EXPECT_EQ(verb.n_runs, 2);
}

// --force removes the old run's files (what the verb owns, and
// parameters.prm) before the new run writes, and nothing else: a new run
// never sits beside an old run's snapshots or summary.
TEST_F(DriverTest, ForceRemovesWhatTheVerbOwnsAndNothingElse)
{
  const auto prm = write_prm(good);
  const auto out = dir / "out";
  ASSERT_EQ(drive_probe(prm), 0);
  if (is_root())
    {
      std::ofstream(out / "snapshot_00017.vtu") << "old\n";
      fs::create_directories(out / "cells");
      std::ofstream(out / "cells" / "cell.checkpoint") << "old\n";
      std::ofstream(out / "notes.txt") << "the user's\n";
      std::ofstream(out / "snapshot_notes.txt") << "the user's too\n";
    }
  barrier();
  verb.exit_code = 1; // the new run fails: nothing of the old one is left
  EXPECT_EQ(drive_probe(prm, /*force=*/true), 1);
  if (is_root())
    {
      EXPECT_FALSE(fs::exists(out / "snapshot_00017.vtu"));
      EXPECT_FALSE(fs::exists(out / "cells"));
      EXPECT_TRUE(fs::exists(out / "notes.txt"));
      EXPECT_TRUE(fs::exists(out / "snapshot_notes.txt"));
      EXPECT_TRUE(fs::exists(out / "result.txt")); // the new run's
      EXPECT_TRUE(fs::exists(out / "parameters.prm"));
    }
}

TEST_F(DriverTest, VerbKnowsWhetherItResumesOrOverwrites)
{
  const auto prm = write_prm(good);
  ASSERT_EQ(drive_probe(prm), 0);
  EXPECT_FALSE(verb.saw_resuming);
  ASSERT_EQ(drive_probe(prm, /*force=*/true), 0);
  EXPECT_FALSE(verb.saw_resuming); // --force restarts, it does not resume
  ASSERT_EQ(drive_probe(prm, /*force=*/false, /*resume=*/true), 0);
  EXPECT_TRUE(verb.saw_resuming);
  EXPECT_EQ(drive_probe(prm, /*force=*/true, /*resume=*/true), 2);
}

TEST_F(DriverTest, ResumeRefusesChangedParameters)
{
  ASSERT_EQ(drive_probe(write_prm(good)), 0);
  const auto changed = write_prm("subsection Sample\n"
                                 "  set Number of disks = 300\n"
                                 "end\n");
  EXPECT_EQ(drive_probe(changed, /*force=*/false, /*resume=*/true), 2);
  EXPECT_MESSAGE("the parameters differ");
  EXPECT_MESSAGE("Sample/Number of disks: 200 when the run started, 300 now");
  EXPECT_EQ(verb.n_runs, 1);
}

namespace
{
  std::string
  this_host()
  {
    char name[256] = {};
    gethostname(name, sizeof name - 1);
    return name;
  }

  /// Rank 0 writes the lock file of a run of process @p pid on this host
  /// into @p dir; all wait.
  void
  plant_lock(const fs::path &dir, long pid)
  {
    if (is_root())
      {
        fs::create_directories(dir);
        std::ofstream(dir / ProbeVerb::lock_name)
          << "pid " << pid << "\nhost " << this_host()
          << "\nsince 2026-01-01T00:00:00Z\ncommand cohflow probe other.prm\n";
      }
    barrier();
  }

  std::string
  read_text(const fs::path &file)
  {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), {}};
  }

  // pid 1 always runs; no pid is above Linux's largest pid_max (2^22).
  constexpr long live_pid = 1;
  constexpr long dead_pid = 99999999;
} // namespace

// The lock: a second writer is refused on every rank before it writes
// anything (also with --force), naming directory, pid and host.
TEST_F(DriverTest, SecondWriterIsRefusedBeforeWritingAnything)
{
  const auto out = dir / "out";
  plant_lock(out, live_pid);
  const std::string lock = read_text(out / ProbeVerb::lock_name);
  for (const bool force : {false, true})
    {
      EXPECT_EQ(drive_probe(write_prm(good), force), 2);
      EXPECT_MESSAGE("output directory '" + out.string() +
                     "' is in use by another run (pid 1 on host " +
                     this_host());
      EXPECT_MESSAGE("cohflow probe other.prm");
    }
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(out / "parameters.prm"));
  EXPECT_EQ(read_text(out / ProbeVerb::lock_name), lock); // not released
}

TEST_F(DriverTest, LockOfADeadRunIsTakenOverWithANote)
{
  plant_lock(dir / "out", dead_pid);
  EXPECT_EQ(drive_probe(write_prm(good)), 0) << messages;
  EXPECT_MESSAGE("note: took over the lock of '" + (dir / "out").string() +
                 "' left by pid " + std::to_string(dead_pid));
  EXPECT_EQ(verb.n_runs, 1);
  EXPECT_TRUE(verb.held_lock);
  EXPECT_FALSE(fs::exists(dir / "out" / ProbeVerb::lock_name));
}

// Rank 0 holds the lock while the verb runs; it is gone after a normal
// end, an error exit code, an exception and a signal.
TEST_F(DriverTest, LockIsHeldWhileRunningAndReleasedOnEveryExit)
{
  const auto lock = dir / "out" / ProbeVerb::lock_name;
  EXPECT_EQ(drive_probe(write_prm(good)), 0);
  EXPECT_TRUE(verb.held_lock);
  EXPECT_FALSE(fs::exists(lock));

  verb.exit_code = 3;
  EXPECT_EQ(drive_probe(write_prm(good), /*force=*/true), 3);
  EXPECT_FALSE(fs::exists(lock));

  // An error on every rank: exit 1 with its message.
  verb.exit_code    = 0;
  verb.throw_in_run = true;
  EXPECT_EQ(drive_probe(write_prm(good), /*force=*/true), 1);
  EXPECT_MESSAGE("cohflow: error: probe failed");
  EXPECT_FALSE(fs::exists(lock));
  verb.throw_in_run = false;

  // An error on one rank: serial, main() reports it; on several ranks it
  // stops them all with MPI_Abort, which this test process cannot outlive.
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1)
    {
      verb.throw_alone_in_run = true;
      EXPECT_THROW(drive_probe(write_prm(good), /*force=*/true),
                   std::runtime_error);
      ::testing::internal::GetCapturedStdout(); // drive_probe did not finish
      ::testing::internal::GetCapturedStderr();
      EXPECT_FALSE(fs::exists(lock));
      verb.throw_alone_in_run = false;
    }

  verb.stoppable     = true;
  verb.signal_in_run = SIGTERM;
  EXPECT_EQ(drive_probe(write_prm(good), /*force=*/true), 128 + SIGTERM);
  EXPECT_FALSE(fs::exists(lock));
}

// A verb that stops on signals sees the request and returns 128 + signo;
// the signal does not end the process.
TEST_F(DriverTest, SignalAsksAStoppableVerbToStop)
{
  verb.stoppable     = true;
  verb.signal_in_run = SIGINT;
  EXPECT_EQ(drive_probe(write_prm(good)), 130);
  EXPECT_MESSAGE("SIGINT: stopping at the next record boundary");
  EXPECT_EQ(verb.n_runs, 1);
  // The next run starts without the request.
  verb.signal_in_run = 0;
  EXPECT_EQ(drive_probe(write_prm(good), /*force=*/true), 0);
}

TEST_F(DriverTest, ResumeOfAMissingOrEmptyDirectoryIsRefused)
{
  const auto out = dir / "out";
  const auto prm = write_prm(good);
  EXPECT_EQ(drive_probe(prm, /*force=*/false, /*resume=*/true), 2);
  EXPECT_MESSAGE("nothing to resume: '" + out.string() +
                 "' does not exist; start the run with: cohflow probe " +
                 prm.string() + " --output " + out.string());
  EXPECT_FALSE(fs::exists(out));
  barrier(); // every rank has looked before rank 0 creates it
  if (is_root())
    fs::create_directories(out);
  barrier();
  EXPECT_EQ(drive_probe(prm, /*force=*/false, /*resume=*/true), 2);
  EXPECT_MESSAGE("nothing to resume: '" + out.string() + "' is empty");
  EXPECT_EQ(verb.n_runs, 0);
  EXPECT_FALSE(fs::exists(out / "parameters.prm"));
}

TEST_F(DriverTest, ResumeOfAFinishedRunRewritesNothing)
{
  verb.finished_once_written = true;
  const auto prm             = write_prm(good);
  ASSERT_EQ(drive_probe(prm), 0);
  const auto used    = dir / "out" / "parameters.prm";
  const auto written = fs::last_write_time(used);
  EXPECT_EQ(drive_probe(prm, /*force=*/false, /*resume=*/true), 0);
  if (is_root()) // only rank 0 prints
    {
      EXPECT_NE(said.find("nothing to resume: the run in '" +
                          (dir / "out").string() + "' is finished"),
                std::string::npos)
        << said;
    }
  EXPECT_EQ(verb.n_runs, 1);
  EXPECT_EQ(fs::last_write_time(used), written);
  EXPECT_FALSE(fs::exists(dir / "out" / ProbeVerb::lock_name));
}

namespace
{
  /// Removes the lines naming @p entry from @p file (rank 0; all wait).
  void
  forget_entry(const fs::path &file, const std::string &entry)
  {
    if (is_root())
      {
        std::ifstream in(file);
        std::string   line, kept;
        while (std::getline(in, line))
          if (line.find(entry) == std::string::npos)
            kept += line + "\n";
        in.close();
        std::ofstream(file) << kept;
      }
    barrier();
  }
} // namespace

// A run started by a code version without `Maximum diameter`: its
// parameters.prm lacks the entry. Resuming with the parameter at its
// default is the same run; with another value it is not.
TEST_F(DriverTest, ResumeAcceptsAParameterAddedSinceAtItsDefault)
{
  ASSERT_EQ(drive_probe(write_prm(good)), 0);
  const fs::path used = dir / "out" / "parameters.prm";
  forget_entry(used, "Maximum diameter");
  EXPECT_EQ(drive_probe(write_prm(good), /*force=*/false, /*resume=*/true), 0)
    << messages;
  EXPECT_EQ(verb.n_runs, 2);

  ASSERT_EQ(drive_probe(write_prm(good), /*force=*/true), 0);
  forget_entry(used, "Maximum diameter");
  const auto other = write_prm("subsection Sample\n"
                               "  set Number of disks  = 200\n"
                               "  set Maximum diameter = 5\n"
                               "end\n");
  EXPECT_EQ(drive_probe(other, /*force=*/false, /*resume=*/true), 2);
  EXPECT_MESSAGE("Sample/Maximum diameter: not a parameter when the run "
                 "started, 5 now");
}

TEST_F(DriverTest, PrintParametersDocumentsEveryEntry)
{
  DriverOptions options;
  options.print_parameters = true;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(drive(verb, options), 0);
  const std::string text = ::testing::internal::GetCapturedStdout();
  if (is_root()) // only rank 0 prints
    {
      EXPECT_NE(text.find("subsection Sample"), std::string::npos) << text;
      EXPECT_NE(text.find("# Smallest diameter."), std::string::npos) << text;
      EXPECT_NE(text.find(
                  "# Allowed: [Integer range 10...1000000 (inclusive)]"),
                std::string::npos)
        << text;
      EXPECT_NE(text.find("set Number of disks = 100"), std::string::npos)
        << text;
    }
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
  EXPECT_EQ(subsection_at_line(file, 3), (std::vector<std::string>{"A"}));
  EXPECT_TRUE(subsection_at_line(file, 2).empty());
  fs::remove(file);
}

// A parameter whose default changed what the code does (Numerics/Adhesion
// rule: gap tolerance before it existed, contact history now) is compared
// with its old value when the run that started predates it: a campaign
// begun under the old model cannot continue under the new default.
TEST(ParameterFile, ParameterAddedWithANewModelComparesWithTheOldValue)
{
  const std::string started  = "subsection Numerics\n"
                               "  set Time step = 0.002\n"
                               "end\n";
  const std::string defaults = "subsection Numerics\n"
                               "  set Time step = 0.001\n"
                               "  set Adhesion rule = contact history\n"
                               "end\n";
  const auto        with     = [](const std::string &rule) {
    return "subsection Numerics\n  set Time step = 0.002\n"
                      "  set Adhesion rule = " +
           rule + "\nend\n";
  };
  EXPECT_EQ(parameter_differences(started, with("gap tolerance"), defaults),
            "");
  EXPECT_EQ(parameter_differences(started, with("contact history"), defaults),
            "Numerics/Adhesion rule: not a parameter when the run started, "
            "contact history now");
}

TEST(Info, NamesEveryLibraryAndTheEngineInstructionSet)
{
  std::ostringstream out;
  print_info(out);
  const std::string text = out.str();
  // Each library on a line of its own, its name first.
  const std::string lines = '\n' + text;
  for (const std::string name : {"cohflow",
                                 "deal.II",
                                 "PETSc",
                                 "Trilinos",
                                 "p4est",
                                 "HDF5",
                                 "MPI",
                                 "Eigen",
                                 "compiler"})
    EXPECT_NE(lines.find('\n' + name + ' '), std::string::npos)
      << name << " missing in:\n"
      << text;
#ifdef COHFLOW_DEM_ARCH
  const std::string engine = COHFLOW_DEM_ARCH;
#else
  const std::string engine = "default";
#endif
  EXPECT_EQ(cohflow::dem::engine_instruction_set(), engine);
  EXPECT_NE(text.find("DEM engine " + engine + " instruction set"),
            std::string::npos)
    << text;
}
