// The shear-run history, its steady summary and the result files (HDF5,
// JSON, VTU/VTP/PVD, picture) on synthetic records.

#include <coupling/hdf5.h>
#include <coupling/picture.h>
#include <coupling/profile_plot.h>
#include <coupling/shear_output.h>
#include <coupling/shear_recorder.h>
#include <coupling/shear_run.h>
#include <coupling/vtu.h>

#include <gtest/gtest.h>
#include <scratch.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace cohflow;
using namespace cohflow::coupling;

namespace
{
  fs::path
  scratch_dir()
  {
    return cohflow::testing::scratch_directory("shear_out");
  }

  // A record with sigma = [[p, -tau], [-tau, p]] (q = tau) and a velocity
  // profile v_x = rate (y - 5) + bump(y) on 20 bins of [0, 10].
  dem::CellMeasurement
  synthetic(double t, double p, double tau, double rate, double bump)
  {
    dem::CellMeasurement m;
    m.time = t;
    m.stress << p, -tau, -tau, p;
    m.invariants     = dem::invariants(m.stress);
    m.gap            = {0, 10};
    m.control_volume = {2, 8};
    for (int b = 0; b < 20; ++b)
      {
        const double y = 0.25 + 0.5 * b;
        m.profile.y.push_back(y);
        m.profile.vx.push_back(rate * (y - 5) + (y > 5 ? bump * (y - 5) : 0));
        m.profile.weight.push_back(1.0);
      }
    m.profile_fit      = dem::fit_profile(m.profile, m.control_volume);
    m.packing_fraction = 0.8 - 0.01 * p;
    return m;
  }

  // 600 records over 30 strain units; the first ones relax from q/p = 1 to
  // the steady 0.4 (records 1 strain unit apart are uncorrelated).
  ShearTimeSeries
  synthetic_run(double bump = 0)
  {
    std::mt19937_64                  rng(17);
    std::normal_distribution<double> noise(0.0, 0.02);
    ShearTimeSeries                  series;
    for (int r = 0; r < 600; ++r)
      {
        const double strain = 0.05 * (r + 1);
        const double p      = 1 + noise(rng);
        const double ratio  = 0.4 + 0.6 * std::exp(-strain / 0.3);
        const auto m = synthetic(r * 0.5, p, ratio * p + noise(rng), 0.1, bump);
        NamedValues values = record_columns(strain, m);
        values.emplace_back("nlgs_steps_not_converged", 0.0);
        series.append(values, m);
      }
    return series;
  }

  std::string
  read(const fs::path &file)
  {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
} // namespace

TEST(ShearRun, SummaryDiscardsTheTransientAndAveragesTheSteadyState)
{
  const ShearTimeSeries series = synthetic_run();
  const ShearSummary    s      = summarize(series, SummaryRules());
  EXPECT_TRUE(s.steady.reached);
  // The transient exp(-strain/0.3) is below the noise (0.02) after ~1.
  EXPECT_GE(s.steady_strain_start, 1.0);
  EXPECT_LT(s.steady_strain_start, 3.0);
  // q/p: ratio of means; noise 0.02 on q over ~560 records: se ~ 1e-3.
  EXPECT_NEAR(s["q_over_p"].mean, 0.4, 5e-3);
  EXPECT_GT(s["q_over_p"].standard_error, 3e-4);
  EXPECT_LT(s["q_over_p"].standard_error, 3e-3);
  EXPECT_NEAR(s.q_over_p_mean_of_ratios, 0.4, 5e-3);
  EXPECT_NEAR(s.q_over_p_of_mean_stress, 0.4, 5e-3);
  EXPECT_NEAR(s["p"].mean, 1.0, 5e-3);
  EXPECT_NEAR(s["p"].std, 0.02, 3e-3);
  EXPECT_NEAR(s.profile_fit.slope, 0.1, 1e-12);
  EXPECT_FALSE(s.band.shear_band);
  EXPECT_TRUE(s.errors_converged);
  EXPECT_TRUE(s.warnings().empty());
  EXPECT_THROW(s["no such quantity"], std::out_of_range);
}

TEST(ShearRun, ABandInTheMeanProfileIsFlagged)
{
  // The upper half shears 11 times faster than the lower half.
  const ShearSummary s = summarize(synthetic_run(1.0), SummaryRules());
  EXPECT_TRUE(s.band.shear_band);
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_NE(s.warnings()[0].find("shear band"), std::string::npos);
}

TEST(ShearRun, TooShortARunIsNotSteady)
{
  ShearTimeSeries short_run;
  for (int r = 0; r < 30; ++r)
    {
      const auto m = synthetic(r, 1, 0.4, 0.1, 0);
      short_run.append(record_columns(0.05 * (r + 1), m), m);
    }
  const ShearSummary s = summarize(short_run, SummaryRules());
  EXPECT_FALSE(s.steady.reached);
  EXPECT_FALSE(s.warnings().empty());
}

TEST(ShearRun, CheckpointRoundTripIsExact)
{
  const ShearTimeSeries series = synthetic_run();
  std::stringstream     buffer;
  series.save(buffer);
  ShearTimeSeries restored;
  restored.load(buffer);
  EXPECT_TRUE(restored == series);
  std::stringstream garbage("not a checkpoint at all");
  EXPECT_THROW(restored.load(garbage), std::runtime_error);
}

TEST(ShearRun, RecordsMustKeepTheirColumns)
{
  ShearTimeSeries series;
  const auto      m = synthetic(0, 1, 0.4, 0.1, 0);
  series.append(record_columns(0.1, m), m);
  NamedValues other = record_columns(0.2, m);
  other[3].first    = "renamed";
  EXPECT_THROW(series.append(other, m), std::invalid_argument);
}

TEST(ShearRun, ResumeRefusesRecordsOfAnotherBuild)
{
  // A series with record_columns() only: the recorder's solver columns are
  // missing, as in a checkpoint of a build that did not have them.
  ShearTimeSeries series;
  const auto      m = synthetic(0, 1, 0.4, 0.1, 0);
  series.append(record_columns(0.1, m), m);
  std::stringstream buffer;
  series.save(buffer);
  ShearRecorder recorder(dem::MeasurementSettings(), 0.1);
  try
    {
      recorder.load(buffer);
      FAIL() << "no exception";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("missing: p_instant"),
                std::string::npos)
        << e.what();
    }
}

TEST(ShearOutput, Hdf5FileHoldsSeriesSummaryAndProvenance)
{
  const fs::path        file   = scratch_dir() / "shear.h5";
  const ShearTimeSeries series = synthetic_run();
  const ShearSummary    s      = summarize(series, SummaryRules());
  RunProvenance         prov;
  prov.parameters = "subsection Shear\n  set Inertial number = 0.1\nend\n";
  prov.nominal    = {{"inertial_number", 0.1}, {"n_particles", 300}};
  prov.solver     = {{"mean_sweeps_per_step", 42.5}};
  prov.effects    = {"walls", "adhesion"};
  write_shear_hdf5(file, series, s, prov);

  EXPECT_TRUE(read_shear_series(file) == series);
  const hdf5::File h5 = hdf5::File::open(file);
  EXPECT_EQ(h5.string_attribute("parameters"), prov.parameters);
  EXPECT_FALSE(h5.string_attribute("code_version").empty());
  EXPECT_DOUBLE_EQ(h5.open_group("nominal").double_attribute("n_particles"),
                   300);
  const hdf5::Group q = h5.open_group("summary").open_group("q_over_p");
  EXPECT_DOUBLE_EQ(q.double_attribute("mean"), s["q_over_p"].mean);
  EXPECT_DOUBLE_EQ(q.double_attribute("standard_error"),
                   s["q_over_p"].standard_error);
  EXPECT_EQ(h5.open_group("summary").int_attribute("shear_band"), 0);

  // A foreign HDF5 file and a non-HDF5 file are refused by name.
  const fs::path foreign = scratch_dir() / "foreign.h5";
  hdf5::File::create(foreign).close();
  EXPECT_THROW(read_shear_series(foreign), hdf5::Error);
  std::ofstream(scratch_dir() / "text.h5") << "{}";
  EXPECT_THROW(read_shear_series(scratch_dir() / "text.h5"), hdf5::Error);
}

TEST(ShearOutput, JsonSummaryHasEveryQuantityAndNoNaN)
{
  const ShearTimeSeries series = synthetic_run(1.0);
  const ShearSummary    s      = summarize(series, SummaryRules());
  RunProvenance         prov;
  prov.nominal           = {{"inertial_number", 0.1}};
  const std::string json = shear_summary_json(s, prov);
  for (const char *key : {"\"q_over_p\"",
                          "\"packing_fraction\"",
                          "\"coordination\"",
                          "\"anisotropy\"",
                          "\"shear_band\": true",
                          "\"steady_state_reached\": true",
                          "\"inertial_number\": 0.1"})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_EQ(json.find("inf"), std::string::npos);
}

namespace
{
  // Three disks, one wall disk; contact 0-1 across the periodic boundary.
  dem::Snapshot
  tiny_snapshot()
  {
    dem::Snapshot s;
    s.cell_width = 10;
    s.position   = {{0.3, 2}, {9.3, 2}, {0.3, 3}, {5, 0.5}};
    s.velocity   = {{1, 0}, {2, 0}, {3, 0}, {0, 0}};
    s.radius     = {0.5, 0.5, 0.5, 0.5};
    s.omega      = {0.1, 0.2, 0.3, 0};
    s.is_wall    = {false, false, false, true};
    dem::ContactRecord a, b;
    a.i = 0, a.j = 1, a.normal = {-1, 0}, a.branch = {-1, 0}, a.f_n = 2;
    b.i = 0, b.j = 2, b.normal = {0, 1}, b.branch = {0, 1}, b.f_n = -0.5;
    s.contacts = {a, b};
    return s;
  }

  std::size_t
  count(const std::string &text, const std::string &what)
  {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos;
         at      = text.find(what, at + 1))
      ++n;
    return n;
  }
} // namespace

TEST(ShearOutput, VtuAndVtpDescribeDisksAndContacts)
{
  const dem::Snapshot s   = tiny_snapshot();
  const std::string   vtu = particles_vtu(s);
  EXPECT_NE(vtu.find("NumberOfPoints=\"4\" NumberOfCells=\"4\""),
            std::string::npos);
  for (const char *name : {"radius", "velocity", "omega", "wall"})
    EXPECT_NE(vtu.find("Name=\"" + std::string(name) + "\""),
              std::string::npos);
  const std::string vtp = contacts_vtp(s);
  EXPECT_NE(vtp.find("NumberOfPoints=\"4\""), std::string::npos);
  EXPECT_NE(vtp.find("NumberOfLines=\"2\""), std::string::npos);
  EXPECT_NE(vtp.find("Name=\"normal_force\""), std::string::npos);
  EXPECT_NE(vtp.find("-0.5"), std::string::npos);
  EXPECT_EQ(count(vtu, "<DataArray"), count(vtu, "</DataArray>"));

  PvdCollection pvd;
  pvd.add(0.0, "particles_00000.vtu");
  pvd.add(1.5, "particles_00001.vtu");
  EXPECT_EQ(count(pvd.text(), "<DataSet "), 2u);
  EXPECT_NE(pvd.text().find("timestep=\"1.5\""), std::string::npos);

  const auto names = write_snapshot_files(scratch_dir(), s, 7);
  EXPECT_EQ(names.first, "particles_00007.vtu");
  EXPECT_EQ(read(scratch_dir() / names.second), vtp);
}

TEST(ShearOutput, PictureDataDrawsPeriodicImagesAndTensionSeparately)
{
  const dem::Snapshot  s = tiny_snapshot();
  const PictureOptions o;
  const std::string    data = force_picture_data(s, o);
  // Blocks: free disks, walls, the compressive class, the tensile class.
  EXPECT_EQ(count(data, "\n\n\n"), 4u);
  // The contact across x = 0 is drawn twice (it and its image).
  std::istringstream in(data);
  std::string        line;
  std::size_t        n_lines = 0;
  while (std::getline(in, line))
    n_lines += !line.empty();
  // 3 free disks + 2 images (x - r < 0), 1 wall, 2 + 1 contact segments.
  EXPECT_EQ(n_lines, 3u + 2u + 1u + 3u);
}

TEST(ShearOutput, PictureIsRenderedByGnuplot)
{
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot not installed";
  const fs::path png = scratch_dir() / "network.png";
  const auto     why = write_force_picture(png, tiny_snapshot());
  ASSERT_EQ(why, "");
  EXPECT_EQ(read(png).substr(1, 3), "PNG");
  EXPECT_TRUE(fs::exists(scratch_dir() / "network.gp"));

  PictureOptions broken;
  broken.gnuplot = "/nonexistent/gnuplot";
  EXPECT_NE(write_force_picture(scratch_dir() / "other.png",
                                tiny_snapshot(),
                                broken),
            "");
  EXPECT_FALSE(fs::exists(scratch_dir() / "other.png"));
}

namespace
{
  /// A banded profile (at rest below y = 6, sheared above) with one
  /// empty bin.
  ShearSummary
  banded_summary()
  {
    ShearSummary s;
    for (int k = 0; k < 10; ++k)
      {
        const double y = k + 0.5;
        s.profile.y.push_back(y);
        s.profile.vx.push_back(y < 6 ? 0.0 : 0.4 * (y - 6));
        s.profile.weight.push_back(k == 4 ? 0.0 : 1.0);
      }
    s.control_volume = {1.0, 9.0};
    s.profile_fit    = dem::fit_profile(s.profile, s.control_volume);
    s.band           = dem::detect_shear_band(s.profile, s.control_volume);
    return s;
  }
} // namespace

TEST(ShearOutput, ProfilePlotDataSkipsEmptyBins)
{
  std::istringstream  in(profile_plot_data(banded_summary()));
  std::string         line;
  std::vector<double> ys;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#')
      ys.push_back(std::stod(line));
  EXPECT_EQ(ys,
            (std::vector<double>{0.5, 1.5, 2.5, 3.5, 5.5, 6.5, 7.5, 8.5, 9.5}));
}

TEST(ShearOutput, ProfilePlotIsRenderedAndNamesTheBand)
{
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot not installed";
  const ShearSummary s = banded_summary();
  ASSERT_TRUE(s.band.shear_band);
  const fs::path png = scratch_dir() / "profile.png";
  ASSERT_EQ(write_profile_plot(png, s, "test"), "");
  EXPECT_EQ(read(png).substr(1, 3), "PNG");
  EXPECT_NE(read(scratch_dir() / "profile.gp").find("SHEAR BAND"),
            std::string::npos);
  EXPECT_NE(write_profile_plot(scratch_dir() / "other_profile.png",
                               s,
                               "test",
                               "/nonexistent/gnuplot"),
            "");
  EXPECT_FALSE(fs::exists(scratch_dir() / "other_profile.png"));
}
