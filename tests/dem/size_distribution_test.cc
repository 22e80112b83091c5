#include <dem/size_distribution.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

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

TEST(SizeDistribution, AreaFractionIsUniformOverDiametersAndMeansMatch)
{
  const SizeDistribution psd{1.0,
                             10.0,
                             SizeDistribution::Law::uniform_area_fraction};
  std::mt19937_64        rng(42);
  const std::size_t      n = 200000;
  const auto             d = psd.sample(n, rng);
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 1.0);
  EXPECT_LE(*std::max_element(d.begin(), d.end()), 10.0);

  // Closed forms of n(d) ~ d^-2 on [1, 10]: <d> = ln 10 / 0.9, <d^2> = 10.
  EXPECT_NEAR(psd.mean_diameter(), std::log(10.0) / 0.9, 1e-14);
  EXPECT_NEAR(psd.mean_square_diameter(), 10.0, 1e-12);
  // Sampling errors: std(d) = sqrt(10 - 2.56^2) = 1.9, /sqrt(n) = 0.004;
  // std(d^2) = sqrt(<d^4> - 100) = sqrt(370 - 100) = 16, /sqrt(n) = 0.04.
  double sum = 0, sum2 = 0, area_small = 0, area = 0;
  for (const double x : d)
    {
      sum += x;
      sum2 += x * x;
      area += x * x;
      if (x < 5.5)
        area_small += x * x;
    }
  EXPECT_NEAR(sum / n, psd.mean_diameter(), 0.02);
  EXPECT_NEAR(sum2 / n, psd.mean_square_diameter(), 0.2);
  // Equal area in the two halves of the diameter range: the large half is
  // 11 % of the particles carrying half of the area (std of the fraction
  // ~ 16 / (20 sqrt(n)) = 0.002).
  EXPECT_NEAR(area_small / area, 0.5, 0.01);
}

TEST(SizeDistribution, LawNamesRoundTripAndUnknownNamesAreListed)
{
  using Law = SizeDistribution::Law;
  for (const auto law : {Law::uniform_area, Law::uniform_area_fraction})
    EXPECT_EQ(cohflow::dem::value_named<Law>(cohflow::dem::name_of(law)), law);
  try
    {
      cohflow::dem::value_named<Law>("log-normal");
      FAIL() << "no exception";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("uniform area fraction"),
                std::string::npos);
    }
}
