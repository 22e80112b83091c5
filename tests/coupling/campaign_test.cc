#include <coupling/campaign.h>
#include <coupling/campaign_cell.h>
#include <coupling/figures.h>
#include <coupling/fits.h>

#include <gtest/gtest.h>
#include <scratch.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <random>
#include <thread>

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  fs::path
  scratch(const std::string &name)
  {
    return cohflow::testing::scratch_file("campaign", name);
  }

  /// A test double for the DEM: the paper's closed forms with noise drawn
  /// from the cell's seed (so the result depends on the task only), a
  /// measured I 10% below the target, and a failure at one grid point.
  class MicroModel
  {
  public:
    RunRecord
    operator()(const CellTask &t) const
    {
      ++calls;
      if (t.inertial_number == fail_at_i && t.adhesion_index == fail_at_eta)
        throw std::runtime_error("NLGS diverged (test double)");
      std::mt19937_64                  rng(t.seed);
      std::normal_distribution<double> noise(0, 1);
      const double i = 0.9 * t.inertial_number, eta = t.adhesion_index;
      const double s = mu_of_i(0.29, 0.8, 0.19, i);
      const double c =
        cohesion_law(0.02, 6.4, cohesive_inertial_number(i, eta, 0.08), eta);
      RunRecord r;
      r.status             = CellStatus::ok;
      r.steady_records     = 64;
      r.values["q_over_p"] = {s + c * std::sqrt(1 - s * s) + 0.004 * noise(rng),
                              0.05,
                              0.004};
      r.values["packing_fraction"] = {0.8 - 0.3 * i + 0.002 * noise(rng),
                                      0.01,
                                      0.002};
      const double ic              = cohesive_inertial_number(i, eta, 0.08);
      r.values["coordination"]     = {3.6 - 3 * std::sqrt(ic), 0.2, 0.01};
      r.values["anisotropy"]       = {0.1 + 0.6 * std::sqrt(ic), 0.05, 0.005};
      r.values["inertial_number"]  = {i, 0.01, 1e-4};
      r.values["adhesion_index"]   = {eta, 0.1, 1e-3};
      return r;
    }

    mutable std::atomic<int> calls{0};
    double                   fail_at_i = -1, fail_at_eta = -1;
  };

  RheologyTable
  grid(std::size_t replicas = 2)
  {
    RheologyTable t({0.001, 0.01, 0.05, 0.1, 0.3}, {0, 10}, replicas);
    t.provenance.base_seed = 17;
    return t;
  }

  CellRunner
  runner(const MicroModel &m)
  {
    return [&m](const CellTask &t) { return m(t); };
  }
} // namespace

TEST(Campaign, SeedsAndPendingCells)
{
  RheologyTable t = grid();
  EXPECT_EQ(pending_cells(t).size(), 20u);
  // Row-major (I, eta, replica): every cell its own seed.
  EXPECT_EQ(cell_seed(t, {0, 0, 0}), 17u);
  EXPECT_EQ(cell_seed(t, {0, 0, 1}), 18u);
  EXPECT_EQ(cell_seed(t, {0, 1, 0}), 19u);
  EXPECT_EQ(cell_seed(t, {4, 1, 1}), 36u);
  RunRecord r;
  r.key = {2, 1, 0};
  t.add_run(r);
  const auto p = pending_cells(t);
  EXPECT_EQ(p.size(), 19u);
  // Handed out from the largest I down, every eta at each I.
  EXPECT_EQ(p.front().key, (CellKey{4, 0, 0}));
  EXPECT_EQ(p[1].key, (CellKey{4, 0, 1}));
  EXPECT_EQ(p[2].key, (CellKey{4, 1, 0}));
  EXPECT_EQ(p[4].key, (CellKey{3, 0, 0}));
  EXPECT_EQ(p.back().key, (CellKey{0, 1, 1}));
  EXPECT_TRUE(std::none_of(p.begin(), p.end(), [](const CellTask &c) {
    return c.key == CellKey{2, 1, 0};
  }));
}

TEST(Campaign, ThreadsRunEveryCellOnceAndMatchSerial)
{
  MicroModel      serial_model, threaded_model;
  RheologyTable   serial = grid(), threaded = grid();
  std::size_t     persisted = 0, progress_calls = 0;
  CampaignOptions o;
  o.persist  = [&](const RheologyTable &) { ++persisted; };
  o.progress = [&](const CampaignProgress &p) {
    ++progress_calls;
    EXPECT_EQ(p.done_total, p.done_now);
    EXPECT_EQ(p.n_cells, 20u);
    ASSERT_NE(p.last, nullptr);
    EXPECT_GE(p.eta, 0);
  };
  const auto r1 = run_campaign(serial, runner(serial_model), o);
  o.threads     = 4;
  const auto r2 = run_campaign(threaded, runner(threaded_model), o);
  EXPECT_EQ(r1.ran, 20u);
  EXPECT_EQ(r2.ran, 20u);
  EXPECT_EQ(serial_model.calls, 20);
  EXPECT_EQ(threaded_model.calls, 20);
  EXPECT_EQ(persisted, 40u); // once per finished cell
  EXPECT_EQ(progress_calls, 40u);
  EXPECT_EQ(threaded.runs().size(), 20u);
  EXPECT_TRUE(threaded.same_results(serial));
  for (const auto &run : threaded.runs())
    EXPECT_EQ(run.seed, cell_seed(threaded, run.key));
}

TEST(Campaign, AFailedCellIsRecordedAndTheRestGoesOn)
{
  MicroModel m;
  m.fail_at_i       = 0.05;
  m.fail_at_eta     = 10;
  RheologyTable   t = grid();
  CampaignOptions o;
  o.threads    = 2;
  const auto r = run_campaign(t, runner(m), o);
  EXPECT_EQ(r.ran, 20u);
  EXPECT_EQ(r.failed, 2u); // both replicas of that point
  EXPECT_EQ(t.point(2, 1).status, CellStatus::failed);
  EXPECT_EQ(t.point(2, 1).n_replicas_used, 0u);
  EXPECT_EQ(t.point(3, 1).status, CellStatus::ok);
  for (const auto &run : t.runs())
    if (run.status == CellStatus::failed)
      EXPECT_EQ(run.reason, "NLGS diverged (test double)");
  // Not retried on resume: a failed cell is a finished cell.
  const auto again = run_campaign(t, runner(m), o);
  EXPECT_EQ(again.ran, 0u);
  EXPECT_EQ(m.calls, 20);
}

TEST(Campaign, InterruptedAndResumedEqualsUninterrupted)
{
  const fs::path file = scratch("resumed.h5");
  fs::remove(file);
  MicroModel      whole_model, part_model;
  RheologyTable   whole = grid();
  CampaignOptions o;
  o.threads = 3;
  run_campaign(whole, runner(whole_model), o);

  // Stop after 7 cells, persisting each to the file as the verb does; then
  // restart from the file alone, twice (the second finds nothing to do).
  o.persist = [&](const RheologyTable &t) { write_table(file, t); };
  {
    RheologyTable first = grid();
    o.max_cells         = 7;
    const auto r        = run_campaign(first, runner(part_model), o);
    EXPECT_EQ(r.ran, 7u);
    EXPECT_EQ(r.pending, 13u);
  }
  EXPECT_EQ(read_table(file).runs().size(), 7u);
  o.max_cells = 0;
  for (int session = 0; session < 2; ++session)
    {
      RheologyTable resumed = read_table(file);
      const auto    r       = run_campaign(resumed, runner(part_model), o);
      EXPECT_EQ(r.skipped, session == 0 ? 7u : 20u);
      EXPECT_EQ(r.ran, session == 0 ? 13u : 0u);
    }
  EXPECT_EQ(part_model.calls, 20); // nothing computed twice
  const RheologyTable final_table = read_table(file);
  EXPECT_TRUE(final_table.same_results(whole));

  // The fits on the campaign's table recover the micro-model's laws.
  RheologyTable fitted = final_table;
  const auto    fits   = calibrate(fitted);
  ASSERT_TRUE(fits[0].ok) << fits[0].message;
  EXPECT_NEAR(fits[0].parameters[0].value,
              0.29,
              3 * fits[0].parameters[0].error);
}

// A stop request (a signal, in the verb) hands out no more cells; a cell
// that stops early (CellInterrupted) is not recorded and stays pending; the
// resumed campaign gives the uninterrupted table.
TEST(Campaign, StopHandsOutNoMoreAndInterruptedCellsStayPending)
{
  MicroModel    whole_model, part_model;
  RheologyTable whole = grid();
  run_campaign(whole, runner(whole_model), {});

  std::atomic<int>  started{0};
  std::atomic<bool> stop{false};
  const CellRunner  stopping = [&](const CellTask &t) -> RunRecord {
    if (++started == 5)
      {
        stop = true; // as the signal handler would, while cells run
        throw CellInterrupted("stopped at strain 0.3");
      }
    return part_model(t);
  };
  CampaignOptions o;
  o.threads        = 1;
  o.stop_requested = [&] { return bool(stop); };
  RheologyTable t  = grid();
  const auto    r  = run_campaign(t, stopping, o);
  EXPECT_EQ(r.ran, 4u);
  EXPECT_EQ(r.failed, 0u);
  EXPECT_EQ(r.interrupted, 1u);
  EXPECT_EQ(r.pending, 16u);
  EXPECT_EQ(started, 5); // none handed out after the stop
  EXPECT_EQ(t.runs().size(), 4u);

  const auto resumed = run_campaign(t, runner(part_model), {});
  EXPECT_EQ(resumed.ran, 16u);
  EXPECT_EQ(part_model.calls, 20);
  EXPECT_TRUE(t.same_results(whole));

  // A stop while no cell is running: the next one is not handed out.
  MicroModel    counted;
  RheologyTable u  = grid();
  o.stop_requested = [&] { return counted.calls == 3; };
  EXPECT_EQ(run_campaign(u, runner(counted), o).ran, 3u);
  EXPECT_EQ(counted.calls, 3);
}

TEST(Campaign, RealShearCellGivesAPlausibleRecord)
{
  // 80 disks, strain 3 at I = 0.2: a test of the plumbing into the DEM, not
  // of physics (the shear-cell tests do that); a few seconds.
  ShearCellSetup s;
  s.cell.n_particles           = 80;
  s.cell.time_step             = 2e-3;
  s.cell.tolerance             = 1e-3;
  s.cell.compaction_time_step  = 5e-3;
  s.cell.compaction_max_sweeps = 200;
  s.cell.compaction_max_time   = 8;
  s.cell.shear_strain          = 3;
  s.cell.record_interval       = 0.05;
  s.rules.transient_strain     = 1;
  s.rules.min_records          = 16;
  s.estimated_height           = 9;
  const CellTask  task{{0, 0, 0}, 0.2, 5.0, 3};
  const RunRecord r = run_shear_cell(s, task);
  ASSERT_TRUE(r.has_values());
  EXPECT_GE(r.steady_records, 16u);
  for (const auto &q : measured_quantities())
    EXPECT_TRUE(std::isfinite(r.values.at(q).mean)) << q;
  // A dense sheared packing: q/p well inside (0, 1), nu of a dense 2D flow.
  EXPECT_GT(r.values.at("q_over_p").mean, 0.1);
  EXPECT_LT(r.values.at("q_over_p").mean, 1.0);
  EXPECT_GT(r.values.at("packing_fraction").mean, 0.6);
  // The measured eta is eta sigma_n / <p> (to rounding).
  EXPECT_NEAR(r.values.at("adhesion_index").mean * r.values.at("p").mean,
              5.0,
              1e-12);
  // <p> = sigma_n = 1 within 4 standard errors (2D plane shear: sigma_yy
  // balances the wall load, and p ~ sigma_yy with small normal stress
  // differences).
  EXPECT_NEAR(r.values.at("p").mean,
              1.0,
              4 * r.values.at("p").standard_error + 0.05);
  EXPECT_EQ(r.status == CellStatus::ok, r.reason.empty()) << r.reason;
  // Same task, same bits.
  EXPECT_TRUE(run_shear_cell(s, task).same_result(r));
}

TEST(Campaign, FiguresOfACalibratedTable)
{
  MicroModel    m;
  RheologyTable t({0.001, 0.003, 0.01, 0.03, 0.1, 0.3}, {0, 5, 10, 20}, 1);
  run_campaign(t, runner(m), {});
  calibrate(t);
  const fs::path dir = scratch("figures");
  ASSERT_EQ(write_figures(t, dir), "");
  for (const auto &name : figure_names())
    {
      ASSERT_TRUE(fs::exists(dir / name)) << name;
      EXPECT_GT(fs::file_size(dir / name), 10000u) << name; // not blank
      // gnuplot's output is kept only when it printed something: here it
      // must have printed nothing (no errors, no warnings).
      const fs::path log = dir / fs::path(name).replace_extension(".log");
      std::ifstream  in(log);
      std::string    text((std::istreambuf_iterator<char>(in)), {});
      EXPECT_FALSE(fs::exists(log)) << name << ": " << text;
    }
  // A failing gnuplot is reported, not thrown.
  EXPECT_NE(write_figures(t, dir, "false"), "");
}

TEST(Campaign, QOverPAxisFollowsTheHomogeneousCells)
{
  // A banded cell far above the flow curve (the shipped campaign's
  // I = 0.003, eta = 20 cell: q/p 2.0 against <= 0.67 elsewhere) must not
  // flatten fig. 3a/7: the axis follows the other cells and the figure
  // counts the banded cells above it.
  MicroModel m;
  const auto banded = [&m](const CellTask &t) {
    RunRecord r = m(t);
    if (t.inertial_number == 0.001 && t.adhesion_index == 20)
      {
        r.status                  = CellStatus::shear_band;
        r.values["q_over_p"].mean = 5.0;
      }
    return r;
  };
  RheologyTable t({0.001, 0.01, 0.1, 0.3}, {0, 20}, 1);
  run_campaign(t, banded, {});
  calibrate(t);
  const fs::path dir = scratch("figures_banded");
  ASSERT_EQ(write_figures(t, dir), "");
  std::ifstream gp(dir / "fig3a_q_over_p.gp");
  std::string   text((std::istreambuf_iterator<char>(gp)), {});
  EXPECT_NE(text.find("1 shear-band cell(s) above the axis"), std::string::npos)
    << text.substr(0, 800);
  const auto at = text.find("qpmax = ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stod(text.substr(at + 8)), 2.0); // not 1.4 x 5
}

TEST(Campaign, FiguresOfACohesionlessTable)
{
  // An eta = 0 campaign (data/scenes/studies/calibrate_area_fraction_eta0)
  // has no c/p rows: the cohesion panels say so instead of failing in
  // gnuplot (they did: "Non-numeric string", fig4 and fig6 not written).
  MicroModel    m;
  RheologyTable t({0.001, 0.01, 0.03, 0.1, 0.3}, {0}, 1);
  run_campaign(t, runner(m), {});
  calibrate(t);
  const fs::path dir = scratch("figures_dry");
  ASSERT_EQ(write_figures(t, dir), "");
  for (const auto &name : figure_names())
    EXPECT_TRUE(fs::exists(dir / name)) << name;
}

TEST(Campaign, AnUnwritableTableStopsTheCampaignCleanly)
{
  MicroModel      m;
  RheologyTable   t = grid();
  CampaignOptions o;
  o.threads        = 3;
  std::size_t seen = 0;
  o.persist        = [&](const RheologyTable &) {
    if (++seen == 2)
      throw std::runtime_error("disk full (test)");
  };
  // Cells of 20 ms, so that the main thread merges while workers run.
  const CellRunner slow = [&m](const CellTask &c) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return m(c);
  };
  EXPECT_THROW(run_campaign(t, slow, o), std::runtime_error);
  // Handing out stops at the failure: beyond the 2 merged cells, each of
  // the 3 workers may have one cell running and one finished but not yet
  // merged when the main thread sees the failure.
  EXPECT_LE(m.calls, 2 + 2 * 3);
  EXPECT_EQ(t.runs().size(), std::size_t(m.calls)); // nothing computed is lost
}
