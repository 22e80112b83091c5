#include <dem/neighbour_list.h>
#include <dem/size_distribution.h>

#include <gtest/gtest.h>

#include <random>

using namespace cohflow::dem;

namespace
{
  struct Disks
  {
    std::vector<double>        x, y, radius;
    std::vector<std::uint32_t> body;
    std::vector<std::uint8_t>  mobile;
  };

  /// Disks with diameters in [0.1, 1] (size ratio 10) at random places,
  /// overlapping or not: the search must not care. Every fifth disk is
  /// glued to its predecessor (a cluster); the first body is immobile.
  Disks
  random_disks(std::size_t n, double width, double height, std::uint64_t seed)
  {
    std::mt19937_64        rng(seed);
    const SizeDistribution psd{0.1, 1.0};
    const auto             uniform = [&] { return (rng() >> 11) * 0x1.0p-53; };
    Disks                  d;
    std::uint32_t          body = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        d.x.push_back(width * uniform());
        d.y.push_back(height * uniform());
        d.radius.push_back(0.5 * psd.sample(rng));
        if (k % 5 != 4 || k == 0)
          body = static_cast<std::uint32_t>(k);
        d.body.push_back(body);
      }
    d.mobile.assign(n, 1);
    d.mobile[0] = 0;
    return d;
  }
} // namespace

TEST(NeighbourList, CellListEqualsBruteForceWithPeriodicImages)
{
  for (const double margin : {0.0, 0.05, 0.3})
    {
      const auto            d = random_disks(1500, 20.0, 15.0, 7);
      const PairSearchInput in{
        d.x, d.y, d.radius, d.body, d.mobile, margin, 20.0};
      const auto cells = find_pairs_with_cell_list(in);
      const auto brute = find_pairs_brute_force(in);
      EXPECT_EQ(cells, brute) << "margin " << margin;
      EXPECT_GT(brute.size(), 1000u); // the comparison is not vacuous

      // Some pairs are found only through the periodic image.
      const auto across =
        std::count_if(brute.begin(), brute.end(), [&](auto p) {
          return std::abs(d.x[p.j] - d.x[p.i]) > 10.0;
        });
      EXPECT_GT(across, 0);
    }
}

TEST(NeighbourList, CellListEqualsBruteForceWithoutPeriodicity)
{
  const auto            d = random_disks(800, 12.0, 30.0, 3);
  const PairSearchInput in{d.x, d.y, d.radius, d.body, d.mobile, 0.1, 0.0};
  EXPECT_EQ(find_pairs_with_cell_list(in), find_pairs_brute_force(in));
}

TEST(NeighbourList, NarrowPeriodicCellHasNoDuplicates)
{
  // Width below three cells: the neighbour columns wrap onto each other.
  const auto            d = random_disks(100, 2.5, 10.0, 11);
  const PairSearchInput in{d.x, d.y, d.radius, d.body, d.mobile, 0.2, 2.5};
  EXPECT_EQ(find_pairs_with_cell_list(in), find_pairs_brute_force(in));
}

TEST(NeighbourList, ExcludesSameBodyAndImmobilePairs)
{
  const std::vector<double> x{0.0, 0.5, 1.0}, y{0, 0, 0}, r{0.3, 0.3, 0.3};
  const std::vector<std::uint32_t> body{0, 0, 1};
  const std::vector<std::uint8_t>  mobile{1, 0};
  const PairSearchInput            in{x, y, r, body, mobile, 0.0, 0.0};
  // (0,1) share a body, (0,2) are too far apart, (1,2) overlap.
  const auto pairs = find_pairs_with_cell_list(in);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], (DiskPair{1, 2}));

  const std::vector<std::uint8_t> none_mobile{0, 0};
  const PairSearchInput           frozen{x, y, r, body, none_mobile, 0.0, 0.0};
  EXPECT_TRUE(find_pairs_with_cell_list(frozen).empty());
}

TEST(NeighbourList, SearchCostIsLinearWithSizeRatioTen)
{
  // Same density, 4x more disks in a 2x wider and taller box: the distance
  // checks per disk stay about the same (cells of side d_max + margin hold
  // a few disks of any size). Random placement: +-10 % between samples.
  std::size_t checks_small = 0, checks_large = 0;
  const auto  small = random_disks(1000, 20.0, 15.0, 21);
  const auto  large = random_disks(4000, 40.0, 30.0, 22);
  find_pairs_with_cell_list(
    {small.x, small.y, small.radius, small.body, small.mobile, 0.1, 20.0},
    &checks_small);
  find_pairs_with_cell_list(
    {large.x, large.y, large.radius, large.body, large.mobile, 0.1, 40.0},
    &checks_large);
  const double per_disk_small = double(checks_small) / 1000;
  const double per_disk_large = double(checks_large) / 4000;
  EXPECT_NEAR(per_disk_large / per_disk_small, 1.0, 0.15);
  EXPECT_LT(per_disk_small, 100.0); // far from the 500 of brute force
}
