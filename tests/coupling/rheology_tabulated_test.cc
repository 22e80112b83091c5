// The "DEM table" law (coupling/rheology_tabulated.h) against known answers:
// tables generated from the closed-form law, hand-made monotone and constant
// tables.
#include <coupling/rheology_analytic.h>
#include <coupling/rheology_registry.h>
#include <coupling/rheology_tabulated.h>

#include <gtest/gtest.h>
#include <scratch.h>

#include <cmath>
#include <fstream>
#include <functional>

using namespace cohflow::coupling;

namespace
{
  constexpr double d = 1e-3, fc = 1.0; // grains of the flow scenes

  GrainProperties
  grains(double adhesion_force = fc)
  {
    return {d, 2500, adhesion_force};
  }

  // Pressure at which eta = fc/(p d).
  double
  pressure_for_eta(double eta)
  {
    return fc / (eta * d);
  }

  // q/p of the closed-form law at (I, eta): the reference of the tables.
  double
  exact_q_over_p(double I, double eta)
  {
    static const auto wet =
      create_rheology("cohesive mu(I)", {{1, 1, 1}, {}, {}});
    static const auto dry =
      create_rheology("cohesive mu(I)", {{1, 1, 0}, {}, {}});
    const double p = eta > 0 ? 1 / eta : 1;
    return (eta > 0 ? wet : dry)->at_inertial_number(I, p).shear_stress / p;
  }

  TabulatedRheology
  paper_table_law(std::vector<double> I,
                  std::vector<double> eta,
                  OutOfRangePolicy    policy,
                  double              relative_error = 0.01)
  {
    return TabulatedRheology(grains(),
                             closed_form_table({}, I, eta, relative_error),
                             policy,
                             "closed_form_test.h5");
  }

  // A table with one replica per point and the given q/p, se and status.
  RheologyTable
  hand_table(
    const std::vector<double>                                 &I,
    const std::vector<double>                                 &eta,
    const std::function<double(double, double)>               &q,
    double                                                     se,
    const std::function<CellStatus(std::size_t, std::size_t)> &status =
      [](std::size_t, std::size_t) { return CellStatus::ok; })
  {
    RheologyTable t(I, eta, 1);
    for (std::size_t i = 0; i < I.size(); ++i)
      for (std::size_t j = 0; j < eta.size(); ++j)
        {
          RunRecord r;
          r.key    = {i, j, 0};
          r.status = status(i, j);
          if (r.status != CellStatus::failed)
            r.values["q_over_p"] = {q(I[i], eta[j]), se, se};
          t.add_run(r);
        }
    return t;
  }

  // Largest |interpolated - exact| of q/p on a fine grid inside the table.
  double
  max_interpolation_error(const TabulatedRheology   &law,
                          double                     I_min,
                          double                     I_max,
                          const std::vector<double> &etas)
  {
    double error = 0;
    for (double eta : etas)
      for (double I : spaced(I_min, I_max, 400, true))
        error = std::max(error,
                         std::abs(law.sample(I, eta).q_over_p -
                                  exact_q_over_p(I, eta)));
    return error;
  }
} // namespace

// (1) Interpolation error against the closed form under grid refinement.
// In ln I: Steffen's slopes are the parabola through three nodes (second
// order), so the Hermite cubic is third order for smooth monotone data.
// In eta: linear, second order. Measured orders are printed.
TEST(TabulatedRheology, InterpolationErrorFallsAtTheExpectedOrderInLnI)
{
  std::vector<double> errors;
  for (std::size_t n : {5, 9, 17, 33, 65})
    {
      const auto law = paper_table_law(spaced(1e-3, 0.5, n, true),
                                       {0, 5},
                                       OutOfRangePolicy::error);
      errors.push_back(max_interpolation_error(law, 1e-3, 0.5, {0, 5}));
    }
  for (std::size_t k = 1; k < errors.size(); ++k)
    {
      const double order = std::log2(errors[k - 1] / errors[k]);
      std::cout << "ln I refinement " << k << ": max error " << errors[k]
                << ", order " << order << std::endl;
      // Third order: measured 2.75, 3.41, 3.42, 3.29 (the coarsest grid,
      // 5 nodes over 2.7 decades, is pre-asymptotic).
      EXPECT_GT(order, 2.6) << k;
      EXPECT_LT(order, 3.6) << k;
    }
}

TEST(TabulatedRheology, InterpolationErrorFallsAtSecondOrderInEta)
{
  // 257 nodes in ln I: that error (~1e-9) is far below the eta error.
  const auto          I = spaced(1e-3, 0.5, 257, true);
  std::vector<double> errors;
  for (std::size_t n : {3, 5, 9, 17, 33})
    {
      const auto law =
        paper_table_law(I, spaced(0, 20, n, false), OutOfRangePolicy::error);
      errors.push_back(
        max_interpolation_error(law, 1e-3, 0.5, spaced(0.1, 19.9, 97, false)));
    }
  for (std::size_t k = 1; k < errors.size(); ++k)
    {
      const double order = std::log2(errors[k - 1] / errors[k]);
      std::cout << "eta refinement " << k << ": max error " << errors[k]
                << ", order " << order << std::endl;
      // Measured 1.70, 1.83, 1.93, 1.91: the 3-row grid (h = 10) is not
      // yet asymptotic (Ic = I/sqrt(1 + alpha eta) varies on that scale).
      EXPECT_GT(order, k == 1 ? 1.5 : 1.8) << k;
      EXPECT_LT(order, 2.3) << k;
    }
}

// (2) Monotone data stay monotone, without overshoot between the nodes,
// even across a step (where an interpolating spline rings).
TEST(MonotoneCubic, MonotoneDataStayMonotoneWithoutOvershoot)
{
  const std::vector<double> x = {0, 1, 2, 2.5, 3, 4, 6, 7};
  for (const std::vector<double> &y :
       {std::vector<double>{0, 0, 0.1, 1, 1, 1.01, 3, 3},
        std::vector<double>{5, 4, 4, 1, 0.9, 0.9, -2, -2.1}})
    {
      const MonotoneCubic f(x, y);
      const double        sign     = y.back() > y.front() ? 1 : -1;
      double              previous = y.front();
      for (double s : spaced(0, 7, 2001, false))
        {
          const auto [v, dv] = f.value_and_derivative(s);
          const auto [k, t]  = f.locate(s);
          EXPECT_GE(sign * (v - previous), -1e-14) << s;
          EXPECT_GE(sign * dv, -1e-14) << s;
          EXPECT_GE(v, std::min(y[k], y[k + 1]) - 1e-14) << s;
          EXPECT_LE(v, std::max(y[k], y[k + 1]) + 1e-14) << s;
          previous = v;
        }
      for (std::size_t k = 0; k < x.size(); ++k)
        EXPECT_NEAR(f.value_and_derivative(x[k]).first, y[k], 1e-14);
    }
  // Flat stretches stay flat (slopes 0 at both of their nodes).
  const MonotoneCubic step(x, {0, 0, 0, 1, 1, 1, 1, 1});
  EXPECT_EQ(step.value_and_derivative(1.5).first, 0);
  EXPECT_EQ(step.value_and_derivative(5).first, 1);
}

// ... and so does a table row: q/p increasing in I with a sharp rise.
TEST(TabulatedRheology, MonotoneRowsGiveAMonotoneFlowCurve)
{
  const auto I   = spaced(1e-3, 1, 10, true);
  const auto law = TabulatedRheology(
    grains(0),
    hand_table(
      I, {0}, [](double i, double) { return i < 0.03 ? 0.3 : 0.6; }, 0.01),
    OutOfRangePolicy::error,
    "step.h5");
  EXPECT_TRUE(law.non_monotone_rows().empty());
  const auto check = law.check_flow_curve(100, 1e-3, 1, 2000);
  EXPECT_TRUE(check.monotone) << check.message();
  for (double i : spaced(1e-3, 1, 500, true))
    {
      const double q = law.sample(i, 0).q_over_p;
      EXPECT_GE(q, 0.3 - 1e-14);
      EXPECT_LE(q, 0.6 + 1e-14);
    }
}

// (3) The out-of-range policies: each behaves as documented, and every
// query is counted.
TEST(TabulatedRheology, OutOfRangePoliciesBehaveAndAreCounted)
{
  const auto   I    = spaced(1e-3, 0.5, 9, true);
  const auto   eta  = spaced(1, 20, 5, false);
  const double p_in = pressure_for_eta(5), p_high_eta = pressure_for_eta(40),
               p_low_eta = pressure_for_eta(0.5);

  auto error = paper_table_law(I, eta, OutOfRangePolicy::error);
  EXPECT_NO_THROW(error.at_inertial_number(0.1, p_in));
  for (auto [i, p] : {std::pair{1e-5, p_in},
                      std::pair{0.0, p_in},
                      std::pair{0.8, p_in},
                      std::pair{0.1, p_high_eta},
                      std::pair{0.1, p_low_eta}})
    try
      {
        error.at_inertial_number(i, p);
        FAIL() << "I = " << i << ", p = " << p << " must be refused";
      }
    catch (const TableRangeError &e)
      {
        EXPECT_NE(std::string(e.what()).find("closed_form_test.h5"),
                  std::string::npos)
          << e.what();
      }
  QueryCoverage c = error.coverage();
  EXPECT_TRUE(c.tracked);
  EXPECT_EQ(c.n_queries, 6u);
  EXPECT_EQ(c.n_inside, 1u);
  EXPECT_EQ(c.n_below_I, 2u);
  EXPECT_EQ(c.n_above_I, 1u);
  EXPECT_EQ(c.n_above_eta, 1u);
  EXPECT_EQ(c.n_below_eta, 1u);
  EXPECT_EQ(c.min_I, 0);
  EXPECT_EQ(c.max_I, 0.8);
  EXPECT_NEAR(c.max_eta, 40, 1e-12);
  EXPECT_NEAR(c.min_eta, 0.5, 1e-12);
  EXPECT_NEAR(c.fraction_inside(), 1. / 6, 1e-15);
  EXPECT_NE(c.message().find("closed_form_test.h5"), std::string::npos);
  error.reset_coverage();
  EXPECT_EQ(error.coverage().n_queries, 0u);

  // clamp: the value at the nearest covered point, dtau/dI = 0 when I is
  // clamped (the table says nothing about the slope out there).
  auto       clamp  = paper_table_law(I, eta, OutOfRangePolicy::clamp);
  const auto at_min = clamp.at_inertial_number(1e-3, p_in);
  const auto below  = clamp.at_inertial_number(1e-6, p_in);
  EXPECT_DOUBLE_EQ(below.shear_stress, at_min.shear_stress);
  EXPECT_EQ(below.dtau_dI, 0);
  EXPECT_DOUBLE_EQ(clamp.yield_stress(p_in), at_min.shear_stress);
  // Above eta_max: q/p of the eta = 20 row, at this pressure.
  EXPECT_DOUBLE_EQ(clamp.at_inertial_number(0.1, p_high_eta).shear_stress,
                   p_high_eta * clamp.sample(0.1, 20).q_over_p);
  EXPECT_NE(clamp.at_inertial_number(0.1, p_high_eta).dtau_dI, 0);
  EXPECT_EQ(clamp.coverage().n_queries, 5u);
  EXPECT_EQ(clamp.coverage().n_inside, 1u);
  EXPECT_NE(clamp.coverage().message().find("clamp"), std::string::npos);

  // closed form: the table's fitted law (here the generating coefficients).
  auto       closed = paper_table_law(I, eta, OutOfRangePolicy::closed_form);
  const auto exact  = create_rheology("cohesive mu(I)", {grains(), {}, {}});
  for (auto [i, p] : {std::pair{1e-6, p_in},
                      std::pair{0.9, p_in},
                      std::pair{0.1, p_high_eta}})
    {
      const auto a = closed.at_inertial_number(i, p);
      const auto b = exact->at_inertial_number(i, p);
      EXPECT_EQ(a.shear_stress, b.shear_stress);
      EXPECT_EQ(a.dtau_dI, b.dtau_dI);
    }
  EXPECT_EQ(closed.coverage().n_queries, 3u);
  EXPECT_EQ(closed.coverage().n_inside, 0u);

  // closed form without fits: refused at construction, naming the table.
  try
    {
      TabulatedRheology(grains(),
                        hand_table(
                          I, eta, [](double, double) { return 0.5; }, 0.01),
                        OutOfRangePolicy::closed_form,
                        "nofits.h5");
      FAIL();
    }
  catch (const TableError &e)
    {
      EXPECT_NE(std::string(e.what()).find("nofits.h5"), std::string::npos);
    }
}

// (4) dtau/dI against central differences, and continuous across nodes.
TEST(TabulatedRheology, DerivativeMatchesFiniteDifferencesAndIsContinuous)
{
  const auto I = spaced(1e-3, 0.5, 9, true);
  const auto law =
    paper_table_law(I, spaced(0, 20, 5, false), OutOfRangePolicy::error);
  for (double eta : {0.5, 5.0, 12.0})
    for (double i : {2e-3, 0.013, 0.1, 0.3})
      {
        const double p = pressure_for_eta(eta), h = 1e-6 * i;
        const double fd = (law.at_inertial_number(i + h, p).shear_stress -
                           law.at_inertial_number(i - h, p).shear_stress) /
                          (2 * h);
        // Truncation h^2 tau''' / 6 and round-off 1e-16 tau / h are both
        // below 1e-8 relative for a cubic on these intervals.
        EXPECT_NEAR(law.at_inertial_number(i, p).dtau_dI,
                    fd,
                    1e-7 * std::abs(fd))
          << eta << ' ' << i;
      }
  // C1 in I: the one-sided slopes at every interior node agree.
  for (std::size_t k = 1; k + 1 < I.size(); ++k)
    {
      const double p    = pressure_for_eta(7);
      const double left = law.at_inertial_number(I[k] * (1 - 1e-12), p).dtau_dI;
      const double right =
        law.at_inertial_number(I[k] * (1 + 1e-12), p).dtau_dI;
      EXPECT_NEAR(left, right, 1e-8 * std::abs(left)) << k;
    }
  // The Newton quantities derived in the base class follow.
  const double p = pressure_for_eta(5), gd = 20, eps = 1e-3, h = 1e-5 * gd;
  const auto   v = law.viscosity(gd, p, eps);
  EXPECT_NEAR(v.dviscosity_drate,
              (law.viscosity(gd + h, p, eps).viscosity -
               law.viscosity(gd - h, p, eps).viscosity) /
                (2 * h),
              1e-6 * std::abs(v.dviscosity_drate));
}

// (5) Error propagation: constant q/p with a uniform relative standard
// error r. At a node the answer is that node: r. At the middle of an
// interval in ln I (on a row) two nodes weigh 1/2: r sqrt(2)/2. At the
// centre of a cell four nodes weigh 1/4: r/2.
TEST(TabulatedRheology, PropagatesAUniformRelativeStandardError)
{
  const double r = 0.02, q = 0.5;
  const auto   I = spaced(1e-3, 1, 4, true); // 1e-3, 1e-2, 0.1, 1
  const auto   law =
    TabulatedRheology(grains(),
                      hand_table(
                        I, {2, 4, 6}, [&](double, double) { return q; }, r * q),
                      OutOfRangePolicy::error,
                      "uniform.h5");
  const double mid = std::sqrt(1e-2 * 0.1); // middle in ln I
  EXPECT_NEAR(law.sample(0.1, 4).standard_error / q, r, 1e-14);
  EXPECT_NEAR(law.sample(mid, 4).standard_error / q, r / std::sqrt(2), 1e-14);
  EXPECT_NEAR(law.sample(mid, 5).standard_error / q, r / 2, 1e-14);
  // Reported over the queries: max r (a node), mean of the three.
  law.at_inertial_number(0.1, pressure_for_eta(4));
  law.at_inertial_number(mid, pressure_for_eta(4));
  law.at_inertial_number(mid, pressure_for_eta(5));
  const auto c = law.coverage();
  EXPECT_EQ(c.n_with_error, 3u);
  EXPECT_NEAR(c.max_relative_error, r, 1e-14);
  EXPECT_NEAR(c.mean_relative_error(),
              r * (1 + 1 / std::sqrt(2) + 0.5) / 3,
              1e-14);

  // The generated closed-form table: relative error r at its nodes.
  const auto gen = paper_table_law(I, {2, 4, 6}, OutOfRangePolicy::error, r);
  EXPECT_NEAR(gen.sample(0.1, 4).standard_error / gen.sample(0.1, 4).q_over_p,
              r,
              1e-14);
}

// Strong adhesion: the closed form's q/p decreases with I at large eta
// (the existing eta = 30 check); the table's rows say so, and the law's
// flow-curve scan agrees.
TEST(TabulatedRheology, DetectsRowsThatDecreaseWithI)
{
  const auto law = paper_table_law(spaced(1e-3, 0.5, 17, true),
                                   {0, 5, 10, 30, 50},
                                   OutOfRangePolicy::error);
  ASSERT_FALSE(law.non_monotone_rows().empty());
  for (const auto &row : law.non_monotone_rows())
    {
      EXPECT_GE(row.adhesion_index, 30);
      EXPECT_FALSE(row.check.monotone);
      EXPECT_LT(row.check.min_slope, 0);
    }
  EXPECT_NE(law.table_note().find("non-monotone"), std::string::npos);
  EXPECT_NE(law.coverage().message().find("non-monotone"), std::string::npos);
  EXPECT_FALSE(law.check_flow_curve(pressure_for_eta(30), 1e-3, 0.5).monotone);
  EXPECT_TRUE(law.check_flow_curve(pressure_for_eta(5), 1e-3, 0.5).monotone);
}

// Usable but flagged points (not converged, shear band) are interpolated
// and counted; failed points are holes the row interpolates across.
TEST(TabulatedRheology, FlaggedPointsAreCountedAndFailedPointsAreHoles)
{
  const auto I = spaced(1e-3, 1, 7, true);
  auto       q = [](double i, double) { return 0.3 + 0.2 * i; };
  const auto table =
    hand_table(I, {0, 10}, q, 0.001, [](std::size_t i, std::size_t j) {
      if (j == 1 && i == 3)
        return CellStatus::failed;
      if (j == 0 && i == 5)
        return CellStatus::shear_band;
      return CellStatus::ok;
    });
  const TabulatedRheology law(grains(),
                              table,
                              OutOfRangePolicy::error,
                              "holes.h5");
  const auto              hole = law.sample(I[3], 10);
  EXPECT_FALSE(hole.flagged);
  // q is linear in I, so the cubic over the hole stays close to it.
  EXPECT_NEAR(hole.q_over_p, q(I[3], 10), 1e-3);
  EXPECT_TRUE(law.sample(I[5], 0).flagged);
  EXPECT_TRUE(law.sample(I[5], 5).flagged);
  EXPECT_FALSE(law.sample(I[1], 5).flagged);
  law.at_inertial_number(I[5], pressure_for_eta(5));
  EXPECT_EQ(law.coverage().n_flagged, 1u);

  // A row with fewer than two usable points is dropped and said so.
  const auto sparse =
    hand_table(I, {0, 10}, q, 0.001, [](std::size_t i, std::size_t j) {
      return j == 1 && i > 0 ? CellStatus::failed : CellStatus::ok;
    });
  const TabulatedRheology one_row(grains(),
                                  sparse,
                                  OutOfRangePolicy::error,
                                  "sparse.h5");
  EXPECT_EQ(one_row.adhesion_index_range(), std::make_pair(0.0, 0.0));
  EXPECT_NE(one_row.table_note().find("not used (eta = 10)"),
            std::string::npos);
}

// Through the registry, from a file; clear errors naming a missing or
// foreign file.
TEST(TabulatedRheology, RegistryReadsTheTableFileAndNamesBadFiles)
{
  const auto path = cohflow::testing::scratch_file("tabulated", "paper.h5");
  write_table(path,
              closed_form_table(
                {}, spaced(1e-3, 0.5, 9, true), spaced(0, 20, 5, false), 0.01));
  RheologyParameters prm{grains(), {}, {path, OutOfRangePolicy::clamp}};
  const auto         law = create_rheology("DEM table", prm);
  EXPECT_EQ(law->name(), "DEM table");
  EXPECT_TRUE(law->cohesive());
  EXPECT_NEAR(law->at_inertial_number(0.1, pressure_for_eta(5)).shear_stress /
                pressure_for_eta(5),
              exact_q_over_p(0.1, 5),
              2e-3); // interpolation error of this coarse grid (test 1)
  EXPECT_EQ(law->coefficients().beta, RheologyCoefficients().beta);

  auto expect_refused = [&](const std::filesystem::path &file) {
    prm.table.file = file;
    try
      {
        create_rheology("DEM table", prm);
        FAIL() << file;
      }
    catch (const TableError &e)
      {
        EXPECT_NE(std::string(e.what()).find(file.filename().string()),
                  std::string::npos)
          << e.what();
      }
  };
  expect_refused(cohflow::testing::scratch_file("tabulated", "missing.h5"));
  const auto foreign =
    cohflow::testing::scratch_file("tabulated", "foreign.h5");
  std::ofstream(foreign) << "not a table\n";
  expect_refused(foreign);
  prm.table.file.clear();
  EXPECT_THROW(create_rheology("DEM table", prm), TableError);
}

// "DEM table fit" is the closed-form cohesive law with the table's fitted
// coefficients: with a table whose fits are known (closed_form_table writes
// its generating coefficients as the fits) it must equal "cohesive mu(I)"
// with those coefficients to the last bit, and refuse a table without fits
// naming the file.
TEST(TabulatedRheology, FittedLawOfATableIsTheClosedFormWithItsCoefficients)
{
  RheologyCoefficients c;
  c.mu1 = 0.25, c.mu2 = 0.6, c.I0 = 0.1, c.k0 = 0.03, c.beta = 3, c.alpha = 0;
  const auto path = cohflow::testing::scratch_file("tabulated", "fitted.h5");
  write_table(path,
              closed_form_table(
                c, spaced(1e-3, 0.5, 5, true), spaced(0, 20, 3, false), 0.01));
  const auto fitted =
    create_rheology("DEM table fit",
                    {grains(), {}, {path, OutOfRangePolicy::clamp}});
  const auto direct = create_rheology("cohesive mu(I)", {grains(), c, {}});
  EXPECT_NE(fitted->name().find(path.string()), std::string::npos);
  EXPECT_TRUE(fitted->cohesive());
  for (const double I : {1e-4, 0.01, 0.3, 2.0})
    for (const double eta : {0.5, 5.0, 40.0})
      {
        const double p = pressure_for_eta(eta);
        const auto   a = fitted->at_inertial_number(I, p);
        const auto   b = direct->at_inertial_number(I, p);
        EXPECT_EQ(a.shear_stress, b.shear_stress) << I << " " << eta;
        EXPECT_EQ(a.dtau_dI, b.dtau_dI) << I << " " << eta;
      }

  RheologyTable no_fits(spaced(1e-3, 0.5, 5, true), {0, 10}, 1);
  const auto    bare = cohflow::testing::scratch_file("tabulated", "bare.h5");
  write_table(bare, no_fits);
  try
    {
      create_rheology("DEM table fit",
                      {grains(), {}, {bare, OutOfRangePolicy::clamp}});
      FAIL() << "no exception";
    }
  catch (const TableError &e)
    {
      EXPECT_NE(std::string(e.what()).find("bare.h5"), std::string::npos)
        << e.what();
    }
  EXPECT_THROW(create_rheology("DEM table fit", {grains(), {}, {}}),
               TableError);
}

// Diagnostics are not queries: the flow-curve scan and the semi-analytic
// reference leave the count alone (coverage describes what a solver asked),
// nested pauses included.
TEST(TabulatedRheology, DiagnosticsAreNotCounted)
{
  const auto law = paper_table_law(spaced(1e-3, 0.5, 9, true),
                                   spaced(0, 20, 5, false),
                                   OutOfRangePolicy::clamp);
  law.check_flow_curve_at_adhesion_index(5); // nests check_flow_curve
  semi_analytic_profile(law,
                        inclined_plane_layer(0.04, 0.4363, 1500, 9.81),
                        50);
  EXPECT_EQ(law.coverage().n_queries, 0u);
  law.at_inertial_number(0.1, pressure_for_eta(5));
  EXPECT_EQ(law.coverage().n_queries, 1u);
}
