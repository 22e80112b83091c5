#include <dem/size_distribution.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

using cohflow::dem::SizeDistribution;

TEST(SizeDistribution, AreasAreUniformAndMeanMatchesClosedForm)
{
  const SizeDistribution psd{1.0, 10.0};
  std::mt19937_64        rng(42);
  const std::size_t      n = 200000;
  const auto             d = psd.sample(n, rng);
  ASSERT_EQ(d.size(), n);
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 1.0);
  EXPECT_LE(*std::max_element(d.begin(), d.end()), 10.0);

  // Mean diameter: sampling error ~ std(d)/sqrt(n) ~ 2.5/450 = 0.006.
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / n;
  EXPECT_NEAR(mean, psd.mean_diameter(), 0.03);
  EXPECT_NEAR(psd.mean_diameter(), 2.0 / 3.0 * 999.0 / 99.0, 1e-14);

  // Uniform areas: the fraction of d^2 below the midpoint of [1, 100] is 1/2
  // (binomial std 0.0011 at this n).
  const double d2_mid = 0.5 * (1.0 + 100.0);
  const double below =
    std::count_if(d.begin(), d.end(), [&](double x) { return x * x < d2_mid; });
  EXPECT_NEAR(below / n, 0.5, 0.005);
}

TEST(SizeDistribution, MonodisperseLimit)
{
  const SizeDistribution psd{2.0, 2.0};
  std::mt19937_64        rng(1);
  EXPECT_DOUBLE_EQ(psd.mean_diameter(), 2.0);
  EXPECT_DOUBLE_EQ(psd.sample(rng), 2.0);
}
