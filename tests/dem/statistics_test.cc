// Statistics against analytic results for synthetic series.

#include <dem/statistics.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace cohflow::dem;

namespace
{
  // x_t = phi x_{t-1} + e_t, e_t ~ N(0, 1), started in its stationary law.
  std::vector<double>
  ar1(std::size_t n, double phi, unsigned int seed)
  {
    std::mt19937_64                  rng(seed);
    std::normal_distribution<double> e(0.0, 1.0);
    std::vector<double>              x(n);
    x[0] = e(rng) / std::sqrt(1 - phi * phi);
    for (std::size_t t = 1; t < n; ++t)
      x[t] = phi * x[t - 1] + e(rng);
    return x;
  }
} // namespace

TEST(Statistics, MeanAndSampleStandardDeviation)
{
  const std::vector<double> x{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(mean(x), 2.5);
  EXPECT_DOUBLE_EQ(standard_deviation(x), std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(standard_deviation({7.0}), 0.0);
  EXPECT_TRUE(std::isnan(mean({})));
}

TEST(Statistics, ChiSquaredQuantileMatchesTables)
{
  // Tabulated 99% quantiles (Abramowitz & Stegun 26.8); Wilson-Hilferty is
  // within 1% at dof 1 and better above.
  EXPECT_NEAR(chi_squared_quantile_99(1), 6.6349, 0.01 * 6.6349);
  EXPECT_NEAR(chi_squared_quantile_99(5), 15.0863, 0.005 * 15.0863);
  EXPECT_NEAR(chi_squared_quantile_99(20), 37.5662, 0.001 * 37.5662);
}

TEST(Statistics, BlockingOfWhiteNoiseIsTheNaiveError)
{
  // Uncorrelated: the first level passes, se = s/sqrt(n) (n = 2^14).
  const auto           x = ar1(1 << 14, 0.0, 7);
  const BlockingResult b = blocking_standard_error(x);
  EXPECT_TRUE(b.converged);
  EXPECT_LE(b.level, 2u);
  const double naive = standard_deviation(x) / std::sqrt(double(x.size()));
  EXPECT_NEAR(b.standard_error / naive, 1.0, 0.1);
}

TEST(Statistics, BlockingOfAnAR1SeriesMatchesItsAnalyticError)
{
  // AR(1), phi = 0.9: var(mean) -> sigma_e^2 / ((1 - phi)^2 n), 19 times the
  // naive estimate. The blocked estimate at level k has a relative spread
  // of 1/sqrt(2 n_k); we accept 4 of those (plus 5% for the remaining
  // correlation bias of finite blocks).
  const double         phi = 0.9;
  const std::size_t    n   = std::size_t(1) << 17;
  const auto           x   = ar1(n, phi, 2024);
  const BlockingResult b   = blocking_standard_error(x);
  ASSERT_TRUE(b.converged);
  const double exact     = 1.0 / ((1 - phi) * std::sqrt(double(n)));
  const double n_blocks  = double(n >> b.level);
  const double tolerance = 4.0 / std::sqrt(2 * n_blocks) + 0.05;
  EXPECT_NEAR(b.standard_error / exact, 1.0, tolerance);
  EXPECT_LT(tolerance, 0.25); // the test has teeth
  const double naive = standard_deviation(x) / std::sqrt(double(n));
  EXPECT_GT(b.standard_error / naive, 3.5); // sqrt(19) = 4.36
  // Effective samples: n (1 - phi) / (1 + phi) = n / 19.
  EXPECT_NEAR(b.effective_samples / (n / 19.0), 1.0, 2 * tolerance);
}

TEST(Statistics, BlockingSaysWhenTheSeriesIsTooShort)
{
  // Correlation time ~1000 records, 512 records: no level can pass.
  const auto           x = ar1(512, 0.999, 3);
  const BlockingResult b = blocking_standard_error(x);
  EXPECT_FALSE(b.converged);
  EXPECT_FALSE(blocking_standard_error({1.0, 2.0, 3.0}).converged);
}

TEST(Statistics, ConstantSeriesHasZeroError)
{
  const BlockingResult b = blocking_standard_error(std::vector<double>(64, 3));
  EXPECT_TRUE(b.converged);
  EXPECT_DOUBLE_EQ(b.standard_error, 0);
}

TEST(Statistics, MserCutsAnExponentialTransient)
{
  // 5 exp(-t/50) falls below the noise of a 5-record batch mean
  // (0.1/sqrt(5) = 0.045) after t = 50 ln(5/0.045) = 235.
  std::mt19937_64                  rng(11);
  std::normal_distribution<double> e(0.0, 0.1);
  std::vector<double>              x(2000);
  for (std::size_t t = 0; t < x.size(); ++t)
    x[t] = 1 + 5 * std::exp(-double(t) / 50) + e(rng);
  const std::size_t d = mser_truncation(x);
  EXPECT_GT(d, 120u);
  EXPECT_LT(d, 400u);
  EXPECT_EQ(d % 5, 0u);
}

TEST(Statistics, SteadyWindowHonoursTheTransientStrainAndFlagsDrift)
{
  const std::size_t                n = 400;
  std::mt19937_64                  rng(5);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double>              strain(n), flat(n), drift(n);
  for (std::size_t t = 0; t < n; ++t)
    {
      strain[t] = 0.01 * (t + 1);
      flat[t]   = e(rng);
      drift[t]  = 0.05 * t + 0.1 * e(rng);
    }
  const SteadyWindow steady = steady_window(strain, {flat}, 1.0);
  EXPECT_TRUE(steady.reached);
  EXPECT_GE(strain[steady.first], 1.0);
  EXPECT_LT(steady.first, 99u + 60u); // MSER-5 trims little of white noise
  EXPECT_EQ(steady.first + steady.n, n);

  EXPECT_FALSE(steady_window(strain, {flat, drift}, 1.0).reached);
  EXPECT_FALSE(steady_window(strain, {flat}, 3.9).reached); // < 32 left
}

TEST(Statistics, RatioOfMeansAndItsDeltaMethodError)
{
  // num = 2 den exactly: R = 2 with no error.
  const std::vector<double> den{1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<double>       num;
  for (double d : den)
    num.push_back(2 * d);
  const SeriesStatistics exact = ratio_of_means(num, den);
  EXPECT_DOUBLE_EQ(exact.mean, 2);
  EXPECT_NEAR(exact.standard_error, 0, 1e-15);
  EXPECT_NEAR(exact.std, 0, 1e-15);

  // Independent noise, num ~ N(3, 0.3^2), den ~ N(10, 0.5^2): var(R) =
  // (0.3^2 + 0.3^2 * 0.5^2) / (10^2 n). Blocked-error spread at n = 2^14
  // is ~1%: 10% is a loose but meaningful bound.
  std::mt19937_64                  rng(9);
  std::normal_distribution<double> a(3.0, 0.3), b(10.0, 0.5);
  std::vector<double>              q(1 << 14), p(1 << 14);
  for (std::size_t t = 0; t < q.size(); ++t)
    {
      q[t] = a(rng);
      p[t] = b(rng);
    }
  const SeriesStatistics r = ratio_of_means(q, p);
  EXPECT_NEAR(r.mean, 0.3, 0.003);
  const double expected = std::sqrt((0.09 + 0.09 * 0.25) / (100.0 * q.size()));
  EXPECT_NEAR(r.standard_error / expected, 1, 0.1);
  EXPECT_THROW(ratio_of_means(q, den), std::invalid_argument);
}
