#include <coupling/hdf5.h>
#include <coupling/output_directory.h>

#include <gtest/gtest.h>
#include <scratch.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  fs::path
  scratch(const std::string &name)
  {
    return cohflow::testing::scratch_file("hdf5", name);
  }

  void
  write_tagged(const fs::path &path)
  {
    hdf5::File file = hdf5::File::create(path);
    file.set_attribute("format", "cohflow test");
    file.set_attribute("format_version", 1);
    file.close();
  }
} // namespace

TEST(Hdf5, RoundTripOfDatasetsAttributesAndGroups)
{
  const fs::path            path = scratch("round_trip.h5");
  const std::vector<double> x{0.1, -2.5e-300, 3.0, 1.0 / 3.0};
  const std::vector<int>    n{1, -2, 7};
  const std::vector<double> m{1, 2, 3, 4, 5, 6};
  const std::string         text = "subsection A\n  set b = 1 # comment\nend\n";
  {
    hdf5::File  file = hdf5::File::create(path);
    hdf5::Group g    = file.create_group("series");
    g.write("x", x);
    g.write("n", n);
    g.write_matrix("m", 2, 3, m);
    g.set_attribute("pi", 3.14159);
    g.set_attribute("count", 42);
    g.set_attribute("flag", true);
    file.set_attribute("parameters", text);
    file.set_attribute("empty", std::string());
    file.create_group("series/nested");
    file.close();
  }
  const hdf5::File  file = hdf5::File::open(path);
  const hdf5::Group g    = file.open_group("series");
  EXPECT_EQ(g.read_doubles("x"), x); // bit-exact
  EXPECT_EQ(g.read_ints("n"), n);
  EXPECT_EQ(g.read_doubles("m"), m);
  EXPECT_EQ(g.shape("m"), (std::vector<std::size_t>{2, 3}));
  EXPECT_DOUBLE_EQ(g.double_attribute("pi"), 3.14159);
  EXPECT_EQ(g.int_attribute("count"), 42);
  EXPECT_EQ(g.int_attribute("flag"), 1);
  EXPECT_EQ(file.string_attribute("parameters"), text);
  EXPECT_EQ(file.string_attribute("empty"), "");
  EXPECT_EQ(g.children(), (std::vector<std::string>{"m", "n", "nested", "x"}));
  EXPECT_TRUE(file.has("series"));
  EXPECT_FALSE(file.has("nothing"));
}

TEST(Hdf5, ErrorsNameTheFileAndTheObject)
{
  const fs::path path = scratch("errors.h5");
  write_tagged(path);
  const hdf5::File file = hdf5::File::open(path);
  try
    {
      file.open_group("missing");
      FAIL() << "no exception";
    }
  catch (const hdf5::Error &e)
    {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
    }
  EXPECT_THROW(file.double_attribute("format"), hdf5::Error); // a string
  EXPECT_THROW(file.read_doubles("nothing"), hdf5::Error);
}

TEST(Hdf5, RefusesCorruptTruncatedAndForeignFiles)
{
  const fs::path text = scratch("not_hdf5.h5");
  std::ofstream(text) << "time,q,p\n0,1,2\n";
  EXPECT_THROW(hdf5::File::open(text), hdf5::Error);
  EXPECT_THROW(hdf5::File::open(scratch("absent.h5")), hdf5::Error);

  // A real file cut in half: the superblock survives, the rest does not.
  const fs::path good = scratch("good.h5");
  {
    hdf5::File file = hdf5::File::create(good);
    file.set_attribute("format", "cohflow test");
    file.set_attribute("format_version", 1);
    file.write("data", std::vector<double>(4096, 1.5));
    file.close();
  }
  const fs::path cut = scratch("cut.h5");
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(good) / 2);
  EXPECT_THROW(
    {
      const hdf5::File f = hdf5::File::open(cut);
      f.read_doubles("data");
    },
    hdf5::Error);

  // Valid HDF5 but not ours, or ours from a newer version.
  const fs::path foreign = scratch("foreign.h5");
  hdf5::File::create(foreign).close();
  EXPECT_THROW(hdf5::File::open(foreign).require_format("cohflow test", 1),
               hdf5::Error);
  EXPECT_NO_THROW(hdf5::File::open(good).require_format("cohflow test", 1));
  try
    {
      hdf5::File::open(good).require_format("cohflow rheology table", 1);
      FAIL() << "no exception";
    }
  catch (const hdf5::Error &e)
    {
      EXPECT_NE(std::string(e.what()).find("is not a cohflow rheology table"),
                std::string::npos)
        << e.what();
    }
  EXPECT_THROW(hdf5::File::open(good).require_format("cohflow test", 0),
               hdf5::Error);
  fs::remove_all(good.parent_path());
}

// A full disk (/dev/full: every write fails with ENOSPC): close() reports
// it with the system's reason, and the process still ends cleanly. HDF5
// writing to the disk itself kept a file it could not flush open, and
// crashed at exit in its close callback (a separate process per test under
// ctest, so the crash fails this test).
TEST(Hdf5, FullDiskIsReportedAndLeavesNoFileOpen)
{
  hdf5::File file = hdf5::File::create("/dev/full");
  file.set_attribute("format", "cohflow test");
  file.write("data", std::vector<double>(4096, 1.5));
  try
    {
      file.close();
      FAIL() << "no exception";
    }
  catch (const OutputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)),
                std::string::npos)
        << e.what();
    }
  // Nothing of the failed file is left open: a new file works.
  const fs::path after = scratch("after_full_disk.h5");
  write_tagged(after);
  EXPECT_NO_THROW(hdf5::File::open(after).require_format("cohflow test", 1));
}
