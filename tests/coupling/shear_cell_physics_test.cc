// Real plane-shear cells, small and short: the measurements and statistics
// on the engine's output must show the physics the paper reports.

#include <coupling/shear_recorder.h>
#include <coupling/shear_run.h>
#include <dem/shear_cell.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace cohflow;

namespace
{
  // 150 disks at I = 0.2 over 8 strain units (1 transient), records every
  // 0.02: 350 records after the transient, of which MSER must keep more
  // than half as steady; ~10 s of shearing per cell. With 5 strain units
  // the drift test (MSER cutting at its half-way limit) flagged 4 of 20
  // runs (seeds 1-10 in the two instruction sets: correlated pairs), with
  // 8 one of 20: a longer series makes a false drift rarer, not impossible.
  dem::ShearCellParameters
  small_cell(double eta)
  {
    dem::ShearCellParameters p;
    p.n_particles          = 150;
    p.seed                 = 7;
    p.inertial_number      = 0.2;
    p.adhesion_index       = eta;
    p.time_step            = 2e-3;
    p.compaction_time_step = 5e-3;
    p.compaction_tolerance = 1e-2;
    p.shear_strain         = 8;
    p.record_interval      = 0.02;
    return p;
  }

  coupling::ShearSummary
  run(const dem::ShearCellParameters &p)
  {
    dem::ShearCell cell(p);
    cell.prepare();
    coupling::ShearRecorder recorder(
      coupling::ShearRecorder::settings_for(cell,
                                            dem::MeasurementSettings(),
                                            std::lround(cell.height())),
      p.record_interval);
    recorder.start(cell);
    while (cell.strain() < p.shear_strain)
      {
        cell.advance();
        recorder.after_step(cell, cell.snapshot());
      }
    coupling::SummaryRules rules;
    rules.transient_strain = 1;
    return coupling::summarize(recorder.series(), rules);
  }

  void
  expect_sane_steady_shear(const coupling::ShearSummary &s)
  {
    EXPECT_TRUE(s.steady.reached); // implies more than 175 records kept
    for (const auto &q : s.quantities)
      EXPECT_TRUE(std::isfinite(q.stats.mean)) << q.name;
    // Linear profile over the control volume: homogeneous shear, no band.
    EXPECT_FALSE(s.band.shear_band);
    EXPECT_GT(s.band.r_squared, 0.95);
    // Mean stress balances sigma_n = 1 through the top wall; one record's
    // p fluctuates by ~50% and the run is short, hence 25%.
    EXPECT_NEAR(s["p"].mean, 1.0, 0.25);
    // The measured I is below the nominal one (wall slip) but not far.
    EXPECT_GT(s["inertial_number"].mean, 0.1);
    EXPECT_LE(s["inertial_number"].mean, 0.21);
    // Unconverged NLGS steps are counted, and rare.
    EXPECT_LT(s.nlgs_steps_not_converged,
              0.01 * s["nlgs_steps"].mean * s.steady.n);
  }
} // namespace

TEST(ShearCellPhysics, AdhesionRaisesQOverPAndLowersPackingFraction)
{
  const auto dry   = run(small_cell(0));
  const auto moist = run(small_cell(10));
  expect_sane_steady_shear(dry);
  expect_sane_steady_shear(moist);

  // Dry: q/p between the quasi-static friction mu1 ~ 0.29 of the paper's
  // fit and its mu2 ~ 0.8 (mu(0.1) = 0.47 there); dense: nu in [0.7, 0.85].
  const double qp_dry = dry["q_over_p"].mean;
  std::cout << "dry: q/p " << qp_dry << " +- " << dry["q_over_p"].standard_error
            << ", nu " << dry["packing_fraction"].mean << " +- "
            << dry["packing_fraction"].standard_error << ", Z "
            << dry["coordination"].mean << ", a_c " << dry["anisotropy"].mean
            << ", R2 " << dry.band.r_squared << "\n";
  std::cout << "eta 10: q/p " << moist["q_over_p"].mean << " +- "
            << moist["q_over_p"].standard_error << ", nu "
            << moist["packing_fraction"].mean << " +- "
            << moist["packing_fraction"].standard_error << ", Z "
            << moist["coordination"].mean << ", a_c "
            << moist["anisotropy"].mean << ", R2 " << moist.band.r_squared
            << "\n";
  EXPECT_GT(qp_dry, 0.25);
  EXPECT_LT(qp_dry, 0.7);
  EXPECT_GT(dry["packing_fraction"].mean, 0.7);
  EXPECT_LT(dry["packing_fraction"].mean, 0.85);
  // Anisotropy of a sheared packing: positive, below its maximum of 2.
  EXPECT_GT(dry["anisotropy"].mean, 0.1);
  EXPECT_LT(dry["anisotropy"].mean, 2);

  // eta = 10: the paper's fits give q/p 0.58 and a lower nu; we ask for the
  // direction, each by more than 2 combined standard errors.
  const double dq = moist["q_over_p"].mean - qp_dry;
  const double sq = std::hypot(moist["q_over_p"].standard_error,
                               dry["q_over_p"].standard_error);
  EXPECT_GT(dq, 2 * sq) << "q/p dry " << qp_dry << ", eta = 10 "
                        << moist["q_over_p"].mean;
  const double dnu =
    dry["packing_fraction"].mean - moist["packing_fraction"].mean;
  const double snu = std::hypot(moist["packing_fraction"].standard_error,
                                dry["packing_fraction"].standard_error);
  EXPECT_GT(dnu, 2 * snu) << "nu dry " << dry["packing_fraction"].mean
                          << ", eta = 10 " << moist["packing_fraction"].mean;
  // Adhesion keeps particles in contact: fewer float.
  EXPECT_LT(moist["floating_fraction"].mean, dry["floating_fraction"].mean);
}
