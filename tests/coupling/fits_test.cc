#include <coupling/fits.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace cohflow::coupling;

namespace
{
  // The paper's values: mu1, mu2, I0 (eq. 6); k0, beta (eq. 8); alpha
  // (eq. 7); eta0 and our linear dilatancy b.
  constexpr double mu1 = 0.29, mu2 = 0.80, i0 = 0.19;
  constexpr double k0 = 0.02, beta = 6.4, alpha = 0.08;
  constexpr double nu_max0 = 0.82, eta0 = 150, b = 0.4;

  std::vector<double>
  log_spaced(double lo, double hi, int n)
  {
    std::vector<double> x;
    for (int k = 0; k < n; ++k)
      x.push_back(lo * std::pow(hi / lo, double(k) / (n - 1)));
    return x;
  }

  const std::vector<double> etas{5, 10, 15, 20};

  /// A paper-like grid with Gaussian noise of standard deviation sigma.
  template <typename Law>
  std::vector<FitPoint>
  synthetic(const std::vector<double> &eta_values,
            double                     sigma,
            unsigned                   seed,
            const Law                 &law)
  {
    std::mt19937_64                  rng(seed);
    std::normal_distribution<double> noise(0, sigma);
    std::vector<FitPoint>            points;
    for (double eta : eta_values)
      for (double i : log_spaced(1e-3, 0.35, 10))
        points.push_back({i, eta, law(i, eta) + noise(rng), sigma});
    return points;
  }

  std::vector<FitPoint>
  mu_points(unsigned seed)
  {
    return synthetic({0.0}, 0.005, seed, [](double i, double) {
      return mu_of_i(mu1, mu2, i0, i);
    });
  }

  std::vector<FitPoint>
  cohesion_points(unsigned seed)
  {
    return synthetic(etas, 0.005, seed, [](double i, double eta) {
      return cohesion_law(k0,
                          beta,
                          cohesive_inertial_number(i, eta, alpha),
                          eta);
    });
  }

  std::vector<FitPoint>
  packing_points(unsigned seed)
  {
    std::vector<double> all{0};
    all.insert(all.end(), etas.begin(), etas.end());
    return synthetic(all, 0.002, seed, [](double i, double eta) {
      return nu_max0 / (1 + eta / eta0) *
             (1 - b * cohesive_inertial_number(i, eta, alpha));
    });
  }

  /// |fit - true| < 3 sigma (a 0.3% false alarm per parameter for a
  /// Gaussian estimate) and a sigma that is positive and small against the
  /// value.
  void
  expect_recovered(const FitResult &fit, const std::string &name, double truth)
  {
    const auto &p = fit[name];
    EXPECT_GT(p.error, 0) << name;
    EXPECT_LT(p.error, 0.5 * std::abs(truth)) << name;
    EXPECT_LT(std::abs(p.value - truth), 3 * p.error)
      << name << " = " << p.value << " +- " << p.error << ", true " << truth;
  }

  /// Over many noise realisations the reported sigma must match the spread
  /// of the estimates: their ratio is within 25% of 1 for 100 seeds (the
  /// sampling error of a standard deviation from 100 samples is 7%; the
  /// rest allows for the nonlinearity of the model).
  template <typename Fit>
  void
  expect_calibrated_errors(const Fit &fit, const std::string &name, unsigned n)
  {
    double sum = 0, sum2 = 0, reported = 0;
    for (unsigned s = 0; s < n; ++s)
      {
        const FitResult f = fit(1000 + s);
        ASSERT_TRUE(f.ok) << f.message;
        sum += f[name].value;
        sum2 += f[name].value * f[name].value;
        reported += f[name].error;
      }
    const double spread = std::sqrt((sum2 - sum * sum / n) / (n - 1));
    EXPECT_NEAR(reported / n / spread, 1.0, 0.25)
      << name << ": mean reported sigma " << reported / n << ", spread "
      << spread;
  }
} // namespace

TEST(Fits, MuOfIRecoversThePaperParameters)
{
  const FitResult f = fit_mu_of_i(mu_points(42));
  ASSERT_TRUE(f.ok) << f.message;
  expect_recovered(f, "mu1", mu1);
  expect_recovered(f, "mu2", mu2);
  expect_recovered(f, "I0", i0);
  EXPECT_EQ(f.dof, 7u);
  // chi^2/dof of 7 dof: 99.8% of realisations lie in [0.1, 3].
  EXPECT_GT(f.reduced_chi_squared(), 0.1);
  EXPECT_LT(f.reduced_chi_squared(), 3.0);
}

TEST(Fits, MuOfIErrorsMatchTheScatterOfTheEstimates)
{
  const auto fit = [](unsigned s) { return fit_mu_of_i(mu_points(s)); };
  expect_calibrated_errors(fit, "mu1", 100);
  expect_calibrated_errors(fit, "I0", 100);
}

TEST(Fits, CohesionAtKnownAlpha)
{
  const FitResult f = fit_cohesion(cohesion_points(7), alpha);
  ASSERT_TRUE(f.ok) << f.message;
  expect_recovered(f, "k0", k0);
  expect_recovered(f, "beta", beta);
}

TEST(Fits, CollapseFindsAlpha)
{
  const FitResult f = fit_cohesion_collapse(cohesion_points(11), 1.0);
  ASSERT_TRUE(f.ok) << f.message;
  expect_recovered(f, "k0", k0);
  expect_recovered(f, "beta", beta);
  // alpha is weakly determined by c/p alone (it only rescales Ic between
  // eta values): the sane-sigma check is against 1, its search range.
  const auto &a = f["alpha"];
  EXPECT_GT(a.error, 0);
  EXPECT_LT(a.error, 1.0);
  EXPECT_LT(std::abs(a.value - alpha), 3 * a.error)
    << a.value << " +- " << a.error;
}

TEST(Fits, CollapseAtAlphaZeroGivesAUsableLaw)
{
  // Data with no rescaling of I (alpha = 0) on the paper's grid: the
  // estimate of alpha is then often below its error (consistent with 0,
  // or on the bound 0 itself), which is a bound, not an undetermined
  // parameter: the fit must be ok, give alpha within 3 sigma of 0 with a
  // finite sigma, say so, and recover k0 and beta.
  int consistent_with_zero = 0;
  for (unsigned seed = 1; seed <= 20; ++seed)
    {
      const auto points =
        synthetic(etas, 0.005, seed, [](double i, double eta) {
          return cohesion_law(k0, beta, i, eta);
        });
      const FitResult f = fit_cohesion_collapse(points, 1.0);
      ASSERT_TRUE(f.ok) << "seed " << seed << ": " << f.message;
      expect_recovered(f, "k0", k0);
      expect_recovered(f, "beta", beta);
      const auto &a = f["alpha"];
      EXPECT_LT(a.value, 3 * a.error);
      if (!(a.error < a.value))
        {
          ++consistent_with_zero;
          EXPECT_GT(a.error, 0);
          EXPECT_LT(a.error, 0.5);
          EXPECT_NE(f.message.find("alpha is consistent with 0"),
                    std::string::npos)
            << f.message;
        }
    }
  EXPECT_GT(consistent_with_zero, 0); // the case was exercised
}

TEST(Fits, CollapseErrorsMatchTheScatterOfTheEstimates)
{
  // Noise 10x smaller keeps alpha away from its bound 0, where the
  // estimate's distribution is truncated.
  const auto fit = [](unsigned s) {
    return fit_cohesion_collapse(
      synthetic(etas,
                0.0005,
                s,
                [](double i, double eta) {
                  return cohesion_law(k0,
                                      beta,
                                      cohesive_inertial_number(i, eta, alpha),
                                      eta);
                }),
      1.0);
  };
  expect_calibrated_errors(fit, "beta", 60);
  expect_calibrated_errors(fit, "alpha", 60);
}

TEST(Fits, PackingFractionOfACohesionlessTableFitsNuMaxAndB)
{
  // eta = 0 points only (a dry campaign): eta0 cannot be identified, the
  // fit must still give nu_max(0) and b and say why eta0 is missing (it
  // reported "did not converge" with all three parameters).
  const auto      points = synthetic({0.0}, 0.002, 3, [](double i, double) {
    return nu_max0 * (1 - b * i);
  });
  const FitResult f      = fit_packing_fraction(points, 0.0);
  ASSERT_TRUE(f.ok) << f.message;
  expect_recovered(f, "nu_max0", nu_max0);
  expect_recovered(f, "b", b);
  EXPECT_THROW(f["eta0"], std::out_of_range);
  EXPECT_NE(f.message.find("eta0 needs eta > 0 points"), std::string::npos);
}

TEST(Fits, PackingFraction)
{
  const FitResult f = fit_packing_fraction(packing_points(3), alpha);
  ASSERT_TRUE(f.ok) << f.message;
  expect_recovered(f, "nu_max0", nu_max0);
  expect_recovered(f, "eta0", eta0);
  expect_recovered(f, "b", b);
}

TEST(Fits, RefusesTooFewOrUnweightedPoints)
{
  auto p = mu_points(1);
  p.resize(3);
  EXPECT_FALSE(fit_mu_of_i(p).ok);
  EXPECT_NE(fit_mu_of_i(p).message.find("too few"), std::string::npos);
  p          = mu_points(1);
  p[2].sigma = 0;
  EXPECT_FALSE(fit_mu_of_i(p).ok);
  EXPECT_NE(fit_mu_of_i(p).message.find("standard error"), std::string::npos);
  EXPECT_FALSE(fit_mu_of_i({}).ok);
}

// A partial campaign can hold three cohesive points: enough for (k0, beta)
// at a fixed alpha, too few for the joint fit. The collapse fit must then
// report alpha as undetermined, not throw (it did: "no fitted parameter").
TEST(Fits, CollapseWithThreePointsLeavesAlphaUndetermined)
{
  // The case met: eta = 5 at the three largest I (the partial campaign).
  const auto            all = cohesion_points(11);
  std::vector<FitPoint> points(all.begin() + 7, all.begin() + 10);
  FitResult             f;
  ASSERT_NO_THROW(f = fit_cohesion_collapse(points, 1.0));
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.message.find("alpha is not determined"), std::string::npos)
    << f.message;
  EXPECT_TRUE(std::isnan(f["alpha"].error));
  EXPECT_TRUE(std::isfinite(f["k0"].value));
}

TEST(Fits, CalibrateATableUsesMeasuredValuesAndStoresTheFits)
{
  // Cells whose measured I is 20% below the target (walls slip) and whose
  // q/p follows (P4) with the paper's laws: the fits must find the laws
  // with the measured I, and would be biased with the targets.
  const std::vector<double>        targets = log_spaced(1e-3, 0.35, 8);
  RheologyTable                    t(targets, {0, 5, 10, 15, 20}, 1);
  std::mt19937_64                  rng(5);
  std::normal_distribution<double> noise(0, 1);
  const double                     se = 0.003;
  for (std::size_t i = 0; i < targets.size(); ++i)
    for (std::size_t j = 0; j < 5; ++j)
      {
        const double eta = t.adhesion_indices()[j], im = 0.8 * targets[i];
        const double s = mu_of_i(mu1, mu2, i0, im);
        const double c =
          cohesion_law(k0, beta, cohesive_inertial_number(im, eta, alpha), eta);
        RunRecord r;
        r.key                = {i, j, 0};
        r.status             = CellStatus::ok;
        r.steady_records     = 100;
        r.values["q_over_p"] = {s + c * std::sqrt(1 - s * s) + se * noise(rng),
                                0.05,
                                se};
        r.values["inertial_number"]  = {im, 0.01, 1e-4};
        r.values["adhesion_index"]   = {eta, 0.1, 1e-3};
        r.values["packing_fraction"] = {
          nu_max0 / (1 + eta / eta0) *
              (1 - b * cohesive_inertial_number(im, eta, alpha)) +
            0.002 * noise(rng),
          0.01,
          0.002};
        t.add_run(r);
      }
  const auto fits = calibrate(t);
  ASSERT_EQ(fits.size(), 3u);
  for (const auto &f : fits)
    EXPECT_TRUE(f.ok) << f.name << ": " << f.message;
  const auto mu = t.fit("mu_of_I");
  ASSERT_TRUE(mu.has_value());
  const auto get = [](const FitSummary &f, const std::string &n) {
    for (const auto &p : f.parameters)
      if (p.name == n)
        return p;
    return FittedParameter{n, NAN, NAN};
  };
  for (const auto &[name, truth] : std::vector<std::pair<std::string, double>>{
         {"mu1", mu1}, {"mu2", mu2}, {"I0", i0}})
    EXPECT_LT(std::abs(get(*mu, name).value - truth), 3 * get(*mu, name).error)
      << name;
  const auto coh = *t.fit("cohesion");
  for (const auto &[name, truth] : std::vector<std::pair<std::string, double>>{
         {"k0", k0}, {"beta", beta}, {"alpha", alpha}})
    EXPECT_LT(std::abs(get(coh, name).value - truth), 3 * get(coh, name).error)
      << name << " = " << get(coh, name).value << " +- "
      << get(coh, name).error;
  // c/p at eta = 0 is zero within its error by construction of (P4).
  const auto c00 = t.point(3, 0).fields.at("c_over_p");
  EXPECT_LT(std::abs(c00.mean), 3 * c00.standard_error);
  EXPECT_NEAR(c00.standard_error,
              se / std::sqrt(
                     1 - std::pow(mu_of_i(mu1, mu2, i0, 0.8 * targets[3]), 2)),
              1e-4);
}

TEST(Fits, FittedCoefficientsForTheContinuumLaw)
{
  RheologyTable t({0.01, 0.1}, {0, 5}, 1);
  EXPECT_THROW(fitted_coefficients(t), TableError); // no fits yet
  t.set_fits({{"mu_of_I",
               true,
               "",
               {{"mu1", 0.3, 0.01}, {"mu2", 0.7, 0.02}, {"I0", 0.2, 0.01}},
               1,
               10},
              {"cohesion", false, "did not converge", {}, 0, 10}});
  try
    {
      fitted_coefficients(t);
      ADD_FAILURE() << "a failed cohesion fit was accepted";
    }
  catch (const TableError &e)
    {
      EXPECT_NE(std::string(e.what()).find(
                  "'cohesion' fit of the table failed"),
                std::string::npos);
    }
  t.set_fits({t.fits()[0],
              {"cohesion",
               true,
               "",
               {{"k0", 0.03, 0.001}, {"beta", 5.0, 0.5}, {"alpha", 0.1, 0.05}},
               1,
               10}});
  const RheologyCoefficients c = fitted_coefficients(t);

  // A fit marked ok with a coefficient outside the parameter file's range
  // is refused, naming the fit and the coefficient.
  const auto refusal = [&](const std::string &name, double value) {
    RheologyTable bad  = t;
    auto          fits = t.fits();
    for (auto &f : fits)
      for (auto &p : f.parameters)
        if (p.name == name)
          p.value = value;
    bad.set_fits(fits);
    try
      {
        fitted_coefficients(bad);
      }
    catch (const TableError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal("mu1", std::nan("")),
            "the 'mu_of_I' fit of the table has mu1 = nan, outside [0, 1] "
            "(the range of Rheology/mu1)");
  EXPECT_EQ(refusal("mu2", 5),
            "the 'mu_of_I' fit of the table has mu2 = 5, outside [0, 1] "
            "(the range of Rheology/mu2)");
  EXPECT_EQ(refusal("I0", 0),
            "the 'mu_of_I' fit of the table has I0 = 0, outside (0, inf) "
            "(the range of Rheology/I0)");
  EXPECT_EQ(refusal("beta", -1),
            "the 'cohesion' fit of the table has beta = -1, outside [0, inf) "
            "(the range of Rheology/beta)");
  EXPECT_EQ(refusal("mu2", 0.2),
            "the 'mu_of_I' fit of the table has mu2 = 0.2 <= mu1 = 0.3 (mu2 "
            "must exceed mu1)");

  EXPECT_EQ(c.mu1, 0.3);
  EXPECT_EQ(c.I0, 0.2);
  EXPECT_EQ(c.beta, 5.0);
  EXPECT_EQ(c.alpha, 0.1);
}
