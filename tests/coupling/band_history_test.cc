// Where a shear run shears, window by window (coupling/band_history.h), on
// profiles whose answer is known.
#include <coupling/band_history.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

using namespace cohflow::coupling;

namespace
{
  /// @p records records 0.05 strain apart of a 40-bin profile v_x(y) over
  /// the unit gap, every bin holding solid.
  ShearTimeSeries
  series_of(const std::function<double(double)> &vx, std::size_t records)
  {
    const std::size_t   n = 40;
    std::vector<double> strain, y, v, w;
    for (std::size_t r = 0; r < records; ++r)
      {
        strain.push_back(0.05 * r);
        for (std::size_t b = 0; b < n; ++b)
          {
            const double yb = (b + 0.5) / n;
            y.push_back(yb);
            v.push_back(vx(yb));
            w.push_back(1);
          }
      }
    return ShearTimeSeries::from_arrays({"strain"}, {strain}, n, y, v, w);
  }
} // namespace

TEST(BandHistory, ALinearProfileIsShearedEverywhere)
{
  const auto h = band_history(series_of([](double y) { return y; }, 40), 0.5);
  ASSERT_EQ(h.windows.size(), 4u); // 40 records of 0.05: windows of 10
  for (const auto &w : h.windows)
    {
      EXPECT_NEAR(w.localization, 1, 1e-12);
      EXPECT_NEAR(w.sheared_fraction, 1, 1e-12);
    }
  EXPECT_NEAR(h.windows[0].strain, 0.225, 1e-12); // records 0 ... 0.45
}

TEST(BandHistory, ABandAtTheBottomWallIsFoundWithItsWidth)
{
  // All the shear in the bottom fifth: v = y / 0.2 below, 1 above.
  const auto h =
    band_history(series_of([](double y) { return std::min(1.0, y / 0.2); }, 20),
                 0.5);
  ASSERT_EQ(h.windows.size(), 2u);
  const auto &w = h.windows[0];
  // The band's rate is 5; the mean over the 38 interior bins (0.95 of
  // the gap, across which v rises by ~1) is ~1.05: a localization ~4.75.
  EXPECT_GT(w.localization, 3.5);
  EXPECT_LT(w.localization, 5.5);
  EXPECT_LT(w.peak_height, 0.2);
  EXPECT_NEAR(w.sheared_fraction, 0.2, 0.06);
  // No band above it: the local rate is 0 there.
  EXPECT_NEAR(h.rate[0][30], 0, 1e-12);
}

TEST(BandHistory, ASeriesWithoutProfileHasNoWindow)
{
  const auto s =
    ShearTimeSeries::from_arrays({"strain"}, {{0, 0.1}}, 0, {}, {}, {});
  EXPECT_TRUE(band_history(s, 0.5).windows.empty());
}
