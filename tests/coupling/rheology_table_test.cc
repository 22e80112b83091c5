#include <coupling/hdf5.h>
#include <coupling/rheology_table.h>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <scratch.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  fs::path
  scratch(const std::string &name)
  {
    return cohflow::testing::scratch_file("table", name);
  }

  RunRecord
  run(std::size_t i, std::size_t j, std::size_t r, CellStatus status)
  {
    RunRecord x;
    x.key                    = {i, j, r};
    x.target_inertial_number = 0.01 * (i + 1);
    x.target_adhesion_index  = 5.0 * j;
    x.seed                   = 100 + 7 * i + j + r;
    x.status                 = status;
    x.wall_seconds           = 1.5;
    x.cpu_seconds            = 1.25;
    if (status == CellStatus::failed)
      {
        x.reason = "NLGS diverged";
        return x;
      }
    x.steady_records = 40 + i;
    for (const auto &q : measured_quantities())
      x.values[q] = {0.3 + 0.01 * i + 0.001 * j + 0.1 * r,
                     0.05,
                     0.004 + 1e-4 * r};
    return x;
  }

  /// 2 I x 2 eta x 2 replicas, one cell not run, one failed.
  RheologyTable
  sample_table()
  {
    RheologyTable t({0.01, 0.1}, {0, 10}, 2);
    t.provenance.campaign_parameters =
      "subsection Campaign\n  set Replicas = 2\nend\n";
    t.provenance.code_version = "0.1.0";
    t.provenance.git_revision = "abc123";
    t.provenance.created      = "2026-12-13T00:00:00Z";
    t.provenance.base_seed    = 100;
    t.add_run(run(0, 0, 0, CellStatus::ok));
    t.add_run(run(0, 0, 1, CellStatus::ok));
    t.add_run(run(1, 0, 0, CellStatus::not_converged));
    t.add_run(run(1, 0, 1, CellStatus::ok));
    t.add_run(run(0, 1, 0, CellStatus::shear_band));
    t.add_run(run(0, 1, 1, CellStatus::failed));
    t.add_run(run(1, 1, 1, CellStatus::ok)); // (1, 1, 0) not run
    t.set_cohesion(
      {{0, 0.1, 0.01}, {0.2, 0.1, 0.01}, {0.0, 0.1, 0.02}, {0.1, 0.2, 0.03}});
    t.set_fits({{"mu_of_I",
                 true,
                 "converged",
                 {{"mu1", 0.29, 0.01}, {"I0", 0.19, 0.02}},
                 1.1,
                 12}});
    return t;
  }

  std::string
  read_text(const fs::path &path)
  {
    std::ifstream      in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
} // namespace

TEST(RheologyTable, AggregatesReplicasAndStatus)
{
  const RheologyTable t = sample_table();
  const PointValues   p = t.point(0, 0);
  EXPECT_EQ(p.status, CellStatus::ok);
  EXPECT_EQ(p.n_replicas_used, 2u);
  EXPECT_EQ(p.n_samples, 80u);
  // Mean of the replica means; independent replicas: se = sqrt(sum se^2)/n.
  EXPECT_DOUBLE_EQ(p.fields.at("q_over_p").mean, 0.35);
  EXPECT_DOUBLE_EQ(p.fields.at("q_over_p").standard_error,
                   std::sqrt(0.004 * 0.004 + 0.0041 * 0.0041) / 2);
  EXPECT_EQ(t.point(1, 0).status, CellStatus::not_converged);
  // The worst replica decides; the failed one contributes no values.
  EXPECT_EQ(t.point(0, 1).status, CellStatus::failed);
  EXPECT_EQ(t.point(0, 1).n_replicas_used, 1u);
  EXPECT_EQ(t.point(1, 1).status, CellStatus::not_run);
  EXPECT_DOUBLE_EQ(t.point(1, 0).fields.at("c_over_p").mean, 0.0);
}

TEST(RheologyTable, RefusesDuplicateAndOutOfGridRuns)
{
  RheologyTable t = sample_table();
  EXPECT_THROW(t.add_run(run(0, 0, 0, CellStatus::ok)), std::invalid_argument);
  EXPECT_THROW(t.add_run(run(2, 0, 0, CellStatus::ok)), std::invalid_argument);
  EXPECT_THROW(t.add_run(run(0, 0, 2, CellStatus::ok)), std::invalid_argument);
  EXPECT_EQ(t.runs().size(), 7u);
  EXPECT_THROW(RheologyTable({0.1, 0.01}, {0}, 1), std::invalid_argument);
  EXPECT_THROW(RheologyTable({0.1}, {0}, 0), std::invalid_argument);
}

TEST(RheologyTable, WriteReadRoundTrip)
{
  const fs::path      path = scratch("round_trip.h5");
  const RheologyTable t    = sample_table();
  write_table(path, t);
  const RheologyTable back = read_table(path);
  EXPECT_TRUE(back.same_results(t));
  EXPECT_EQ(back.inertial_numbers(), t.inertial_numbers());
  ASSERT_EQ(back.runs().size(), t.runs().size());
  for (std::size_t k = 0; k < t.runs().size(); ++k) // order of addition kept
    {
      EXPECT_TRUE(back.runs()[k].same_result(t.runs()[k]));
      EXPECT_EQ(back.runs()[k].wall_seconds, t.runs()[k].wall_seconds);
      EXPECT_EQ(back.runs()[k].cpu_seconds, t.runs()[k].cpu_seconds);
    }
  EXPECT_EQ(back.runs()[5].reason, "NLGS diverged");
  EXPECT_EQ(back.provenance.campaign_parameters,
            t.provenance.campaign_parameters);
  EXPECT_EQ(back.provenance.git_revision, "abc123");
  EXPECT_EQ(back.provenance.base_seed, 100u);
  EXPECT_FALSE(back.provenance.modified.empty());
  const auto fit = back.fit("mu_of_I");
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->parameters.size(), 2u);
  EXPECT_EQ(fit->parameters[1].name, "I0");
  EXPECT_DOUBLE_EQ(fit->parameters[1].error, 0.02);
  EXPECT_EQ(fit->n_points, 12u);
  // The per-point datasets are written for readers other than this class.
  const auto file   = hdf5::File::open(path);
  const auto points = file.open_group("points");
  EXPECT_EQ(points.read_ints("status"), (std::vector<int>{0, 3, 1, 4}));
  EXPECT_EQ(points.open_group("q_over_p").shape("mean"),
            (std::vector<std::size_t>{2, 2}));
  EXPECT_DOUBLE_EQ(points.open_group("q_over_p").read_doubles("mean")[0], 0.35);
}

// A standard error (or std) that is negative or infinite is damage: the
// table is refused naming the cell and the quantity, instead of the error
// being squared into a plausible number or summed into an infinite one.
TEST(RheologyTable, RefusesNegativeOrInfiniteSpreads)
{
  for (const double bad : {-0.004, std::numeric_limits<double>::infinity()})
    {
      RheologyTable t = sample_table();
      RheologyTable damaged(t.inertial_numbers(), t.adhesion_indices(), 2);
      damaged.provenance = t.provenance;
      for (auto r : t.runs())
        {
          if (r.key.i_index == 1 && r.key.eta_index == 0 && r.key.replica == 1)
            r.values["q_over_p"].standard_error = bad;
          damaged.add_run(r);
        }
      const fs::path path = scratch("bad_spread.h5");
      write_table(path, damaged);
      try
        {
          read_table(path);
          FAIL() << "a standard error of " << bad << " was read";
        }
      catch (const TableError &e)
        {
          const std::string what = e.what();
          EXPECT_NE(what.find("cell_i001_eta000_r001/q_over_p"),
                    std::string::npos)
            << what;
          EXPECT_NE(what.find("standard error"), std::string::npos) << what;
          EXPECT_NE(what.find("bad_spread.h5"), std::string::npos) << what;
        }
    }
}

namespace
{
  /// read_table(@p p) is refused with @p what (and the file's name).
  void
  expect_refused(const fs::path &p, const std::string &what)
  {
    try
      {
        read_table(p);
        ADD_FAILURE() << "accepted " << p << " (" << what << ")";
      }
    catch (const TableError &e)
      {
        const std::string m = e.what();
        EXPECT_NE(m.find(p.string()), std::string::npos) << m;
        EXPECT_NE(m.find(what), std::string::npos) << m;
      }
  }
} // namespace

TEST(RheologyTable, RefusesMissingForeignCorruptAndTruncatedFiles)
{
  expect_refused(scratch("missing.h5"), "does not exist");

  const fs::path garbage = scratch("garbage.h5");
  std::ofstream(garbage) << "this is not an HDF5 file\n";
  expect_refused(garbage, "cannot read");

  const fs::path foreign = scratch("foreign.h5");
  {
    auto f = hdf5::File::create(foreign);
    f.create_group("axes");
    f.close();
  }
  expect_refused(foreign, "is not a cohflow rheology table file");

  const fs::path newer = scratch("newer.h5");
  {
    auto f = hdf5::File::create(newer);
    f.set_attribute("format", table_format);
    f.set_attribute("format_version", table_format_version + 1);
    f.close();
  }
  expect_refused(newer, "version");

  const fs::path real      = scratch("real.h5");
  const fs::path truncated = scratch("truncated.h5");
  write_table(real, sample_table());
  const std::string bytes = [&] {
    std::ifstream      in(real, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  std::ofstream(truncated, std::ios::binary)
    << bytes.substr(0, bytes.size() / 2);
  expect_refused(truncated, "cannot read");
}

TEST(RheologyTable, WriteIsAtomicAndLeavesNoTemporaryFiles)
{
  const fs::path path = scratch("atomic/table.h5");
  fs::create_directories(path.parent_path());
  write_table(path, sample_table());
  write_table(path, sample_table()); // rewrite in place
  std::size_t n = 0;
  for (const auto &e : fs::directory_iterator(path.parent_path()))
    {
      ++n;
      EXPECT_EQ(e.path().filename(), "table.h5");
    }
  EXPECT_EQ(n, 1u);
  EXPECT_NO_THROW(read_table(path));
}

TEST(RheologyTable, CsvExportHasOneLinePerPoint)
{
  const std::string        csv = table_csv(sample_table());
  std::istringstream       in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
    lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u); // header + 2 x 2 points
  EXPECT_EQ(lines[0].rfind("i_index,eta_index,target_inertial_number,"
                           "target_adhesion_index,status,n_replicas_used,"
                           "n_samples,q_over_p_mean,q_over_p_std,"
                           "q_over_p_standard_error,c_over_p_mean",
                           0),
            0u);
  const auto columns = [](const std::string &l) {
    return std::count(l.begin(), l.end(), ',') + 1;
  };
  // 7 key columns + 3 per field.
  EXPECT_EQ(columns(lines[0]), long(7 + 3 * table_fields().size()));
  for (const auto &l : lines)
    EXPECT_EQ(columns(l), columns(lines[0]));
  EXPECT_EQ(lines[1].rfind("0,0,0.01,0,ok,2,80,0.35,0.05,", 0), 0u);
  EXPECT_EQ(lines[2].rfind("0,1,0.01,10,failed,1,40,0.301,", 0), 0u);
  EXPECT_EQ(lines[4].rfind("1,1,0.1,10,not run,1,41,", 0), 0u);
}

TEST(RheologyTable, InfoNamesFitsAndProblemCells)
{
  const std::string info = table_info(sample_table());
  EXPECT_NE(info.find("2 I x 2 eta x 2 replicas = 8 cells; 7 run"),
            std::string::npos)
    << info;
  EXPECT_NE(info.find("mu1 = 0.29 +- 0.01"), std::string::npos) << info;
  EXPECT_NE(info.find("failed: NLGS diverged"), std::string::npos) << info;
  // The cost of every run (sample runs: 1.5 s wall, 1.25 s CPU).
  EXPECT_NE(info.find("cell_i000_eta000_r000 (I = 0.01, eta = 0): 1.5, 1.25"),
            std::string::npos)
    << info;
}

namespace
{
  /// Overwrites element @p k of the double dataset @p dataset of @p file
  /// (damage that keeps the file valid HDF5).
  void
  patch_double(const fs::path    &file,
               const std::string &dataset,
               std::size_t        k,
               double             value)
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    ASSERT_GE(d, 0) << dataset;
    const hid_t         space = H5Dget_space(d);
    std::vector<double> v(H5Sget_simple_extent_npoints(space));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    v.at(k) = value;
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
  }

  /// Replaces the integer attribute @p name of group @p group.
  void
  patch_int_attribute(const fs::path    &file,
                      const std::string &group,
                      const std::string &name,
                      long long          value)
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gopen2(f, group.c_str(), H5P_DEFAULT);
    ASSERT_GE(g, 0) << group;
    ASSERT_GE(H5Adelete(g, name.c_str()), 0) << group << " " << name;
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a     = H5Acreate2(
      g, name.c_str(), H5T_NATIVE_LLONG, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0);
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_LLONG, &value), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Gclose(g);
    H5Fclose(f);
  }

  /// A fresh copy of sample_table() on disk.
  fs::path
  written(const std::string &name)
  {
    const fs::path path = scratch(name);
    write_table(path, sample_table());
    return path;
  }
} // namespace

TEST(RheologyTable, RefusesValuesNoTableCanHold)
{
  for (const long long version : {0LL, -3LL})
    {
      const auto path = written("version.h5");
      patch_int_attribute(path, "/", "format_version", version);
      expect_refused(path,
                     "format version " + std::to_string(version) +
                       " of cohflow rheology table, which does not exist");
    }

  auto path = written("negative_axis.h5");
  patch_double(path, "/axes/inertial_number", 0, -0.01);
  expect_refused(path, "/axes/inertial_number: target -0.01 is not > 0");
  path = written("negative_eta.h5");
  patch_double(path, "/axes/adhesion_index", 0, -1);
  expect_refused(path, "/axes/adhesion_index: target -1 is not >= 0");

  // A run's mean q/p below zero ([mean, std, standard error]).
  path = written("negative_q_over_p.h5");
  patch_double(path, "/runs/cell_i001_eta000_r001/q_over_p", 0, -0.3);
  expect_refused(path,
                 "cell_i001_eta000_r001/q_over_p: mean -0.3 of a quantity "
                 "that is >= 0");

  path = written("status.h5");
  patch_int_attribute(path, "/runs/cell_i001_eta000_r001", "status", 42);
  expect_refused(path, "cell_i001_eta000_r001: invalid cell status 42");
}

TEST(RheologyTable, RefusesPointsThatDisagreeWithTheRuns)
{
  // /points is derived from /runs; the reader rebuilt it from the runs and
  // ignored damage there.
  auto path = written("points_mean.h5");
  patch_double(path, "/points/q_over_p/mean", 1, 0.77);
  expect_refused(path,
                 "/points/q_over_p/mean at (I index 0, eta index 1) disagrees "
                 "with the runs");
  // A point of a cell that was not run holds NaN: a number there too.
  path = written("points_not_run.h5");
  patch_double(path, "/points/packing_fraction/mean", 3, 0.5);
  expect_refused(path,
                 "/points/packing_fraction/mean at (I index 1, eta "
                 "index 1) disagrees");
  // The round trip itself passes the check.
  EXPECT_NO_THROW(read_table(written("intact.h5")));
}

TEST(RheologyTable, SubTableKeepsTheChosenNodesCellsAndCost)
{
  const RheologyTable t = sample_table();
  // Keep I = 0.1 only, both eta: the cells (1, *, *) become (0, *, *),
  // with their values and seeds; fits and c/p are not carried over.
  const RheologyTable sub = sub_table(t, {1}, {0, 1});
  EXPECT_EQ(sub.inertial_numbers(), std::vector<double>{0.1});
  EXPECT_EQ(sub.adhesion_indices(), (std::vector<double>{0, 10}));
  ASSERT_EQ(sub.runs().size(), 3u);
  for (const auto &r : sub.runs())
    {
      EXPECT_EQ(r.key.i_index, 0u);
      EXPECT_DOUBLE_EQ(r.target_inertial_number, 0.02); // cell (1, ...)
    }
  EXPECT_EQ(sub.point(0, 0).status, t.point(1, 0).status);
  EXPECT_DOUBLE_EQ(sub.point(0, 0).fields.at("q_over_p").mean,
                   t.point(1, 0).fields.at("q_over_p").mean);
  EXPECT_TRUE(sub.fits().empty());
  EXPECT_EQ(sub.provenance.base_seed, t.provenance.base_seed);
  EXPECT_DOUBLE_EQ(total_cpu_seconds(t), 7 * 1.25);
  EXPECT_DOUBLE_EQ(total_cpu_seconds(sub), 3 * 1.25);
  EXPECT_THROW(sub_table(t, {1, 0}, {0}), std::invalid_argument);
  EXPECT_THROW(sub_table(t, {2}, {0}), std::invalid_argument);
}

TEST(RheologyTable, EveryKthNodeKeepsBothEnds)
{
  EXPECT_EQ(every_kth_node(6, 2), (std::vector<std::size_t>{0, 2, 4, 5}));
  EXPECT_EQ(every_kth_node(5, 2), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(every_kth_node(3, 1), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(every_kth_node(4, 10), (std::vector<std::size_t>{0, 3}));
}

// Found by the table-reader fuzzer (tests/fuzz/): damaged dataset headers
// claiming 33 GB of doubles, and a storage size larger than the file. Each
// must be refused as corrupt before the reader allocates anything of that
// size.
// HDF5's earliest format has no metadata checksums: a damaged file of it
// can crash HDF5 (docs/robustness.md), so it is refused before HDF5 sees
// it, saying how to upgrade it; upgraded, it is the same table, and a
// table cohflow writes is of the checksummed format.
TEST(RheologyTable, RefusesTheFormatWithoutChecksumsAndUpgradesIt)
{
  const fs::path old_file = fs::path(COHFLOW_SOURCE_DIR) /
                            "tests/coupling/data/table_earliest_format.h5";
  ASSERT_EQ(hdf5::superblock_version(old_file), 0);
  try
    {
      (void)read_table(old_file);
      ADD_FAILURE() << "a table without checksums was read";
    }
  catch (const TableError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("no checksums"), std::string::npos) << what;
      EXPECT_NE(what.find("cohflow table upgrade"), std::string::npos) << what;
      EXPECT_NE(what.find(old_file.string()), std::string::npos) << what;
    }
  const auto     old_table = read_table(old_file, FormatWithoutChecksums::read);
  const fs::path upgraded  = scratch("upgraded.h5");
  write_table(upgraded, old_table);
  ASSERT_EQ(hdf5::superblock_version(upgraded), 2);
  const auto table = read_table(upgraded);
  EXPECT_EQ(table_csv(table), table_csv(old_table));
  EXPECT_EQ(table.fits().size(), old_table.fits().size());
}

// The superblock checksum cohflow recomputes (HDF5 1.10.8's file image
// leaves a stale one) is HDF5's: the file reopens. A flipped byte in the
// superblock, or in the root group's object header (where the attributes
// whose decoding crashed HDF5 live), is refused by HDF5, not decoded.
TEST(RheologyTable, IsRefusedByHDF5WhenItsMetadataAreDamaged)
{
  const fs::path file = scratch("damaged_metadata.h5");
  write_table(file, sample_table());
  ASSERT_NO_THROW((void)read_table(file));
  const std::string bytes = read_text(file);
  std::uint64_t     root  = 0; // superblock v2: its address at byte 36
  for (int k = 7; k >= 0; --k)
    root = (root << 8) | static_cast<unsigned char>(bytes[36 + k]);
  ASSERT_EQ(bytes.substr(root, 4), "OHDR");
  for (const std::uint64_t at : {std::uint64_t(21), root + 24})
    {
      std::string damaged = bytes;
      damaged[at] ^= 0x01;
      std::ofstream(file, std::ios::binary | std::ios::trunc) << damaged;
      EXPECT_THROW((void)read_table(file), TableError) << "byte " << at;
    }
}

// Format version 3 added tau/sigma_yy and the interval Z and floating
// fraction: a version-2 table (the shipped campaign's) reads, with those
// NaN and everything it has unchanged; a new table carries them.
TEST(RheologyTable, AVersion2TableReadsWithoutTheNewerQuantities)
{
  const auto  t      = read_table(fs::path(COHFLOW_SOURCE_DIR) /
                            "data/rheology/paper_np1000/table.h5");
  std::size_t with_q = 0;
  for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
    for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
      {
        const auto &f = t.point(i, j).fields;
        for (const char *newer : {"tau_over_sigma_yy",
                                  "coordination_interval",
                                  "floating_fraction_interval"})
          EXPECT_TRUE(std::isnan(f.at(newer).mean)) << newer;
        with_q += std::isfinite(f.at("q_over_p").mean) ? 1 : 0;
      }
  EXPECT_EQ(with_q, t.runs().size()); // one replica per cell, all run
  const fs::path path = scratch("version3.h5");
  write_table(path, sample_table());
  const auto back = read_table(path);
  EXPECT_DOUBLE_EQ(
    back.point(0, 0).fields.at("tau_over_sigma_yy").mean,
    sample_table().point(0, 0).fields.at("tau_over_sigma_yy").mean);
}

TEST(RheologyTable, RefusesADatasetLargerThanTheFile)
{
  for (const char *name : {"table_huge_shape.h5", "table_huge_storage.h5"})
    {
      const fs::path file =
        fs::path(COHFLOW_SOURCE_DIR) / "tests/coupling/data" / name;
      ASSERT_TRUE(fs::exists(file));
      try
        {
          // Tables of the format without checksums: `table upgrade`'s
          // reading still checks every dataset's size.
          (void)read_table(file, FormatWithoutChecksums::read);
          ADD_FAILURE() << name << ": a damaged table was read";
        }
      catch (const std::bad_alloc &)
        {
          ADD_FAILURE() << name << ": the reader tried to allocate it";
        }
      catch (const std::runtime_error &e)
        {
          EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos)
            << name << ": " << e.what();
        }
    }
}
