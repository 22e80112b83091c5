#include <coupling/output_directory.h>

#include <gtest/gtest.h>

#include <fstream>

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  fs::path
  fresh_dir(const std::string &name)
  {
    const fs::path dir = fs::temp_directory_path() /
                         ("cohflow_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    return dir;
  }

  std::string
  read(const fs::path &file)
  {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), {}};
  }
} // namespace

TEST(OutputDirectory, RefusesExistingResultsUnlessForcedOrResumed)
{
  const fs::path dir = fresh_dir("refuse");
  {
    const OutputDirectory out(dir, ExistingResults::refuse);
    write_text_atomically(out.file("a.txt"), "first");
  }
  EXPECT_THROW(OutputDirectory(dir, ExistingResults::refuse), OutputError);
  EXPECT_NO_THROW(OutputDirectory(dir, ExistingResults::overwrite));
  const OutputDirectory resumed(dir, ExistingResults::resume);
  EXPECT_TRUE(resumed.resuming());
  EXPECT_EQ(read(dir / "a.txt"), "first");
  fs::remove_all(dir);
}

TEST(OutputDirectory, PreparedKeepsThePolicyAndTouchesNothing)
{
  const fs::path dir = fresh_dir("prepared");
  const auto     out = OutputDirectory::prepared(dir, ExistingResults::resume);
  EXPECT_TRUE(out.resuming());
  EXPECT_FALSE(
    OutputDirectory::prepared(dir, ExistingResults::overwrite).resuming());
  EXPECT_FALSE(fs::exists(dir));
}

TEST(OutputDirectory, FailedWriteLeavesTargetUntouchedAndNoTemporary)
{
  const fs::path        dir = fresh_dir("atomic");
  const OutputDirectory out(dir, ExistingResults::refuse);
  write_text_atomically(out.file("r.txt"), "good");
  EXPECT_THROW(write_atomically(out.file("r.txt"),
                                [](const fs::path &tmp) {
                                  std::ofstream(tmp) << "half";
                                  throw std::runtime_error("interrupted");
                                }),
               std::runtime_error);
  EXPECT_EQ(read(out.file("r.txt")), "good");
  std::size_t n_files = 0;
  for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir))
    ++n_files;
  EXPECT_EQ(n_files, 1u); // no temporary left behind
  fs::remove_all(dir);
}
