#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/sort/centroid_sort.h"

namespace cellproj {
namespace {

TEST(CentroidSort, MatchesAStableComparisonSortFarthestFirst) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> depth(-50.0f, 50.0f);
  CentroidSorter sorter;
  std::vector<uint32_t> order;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<float> depths(1000 + trial * 37);
    for (float& d : depths) d = depth(rng);
    for (size_t k = 0; k < depths.size(); k += 17) depths[k] = depths[0];  // ties
    sorter.sortBackToFront(depths, &order);
    std::vector<uint32_t> expected(depths.size());
    for (size_t k = 0; k < expected.size(); ++k) expected[k] = uint32_t(k);
    std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) { return depths[a] > depths[b]; });
    EXPECT_EQ(order, expected);
  }
}

TEST(CentroidSort, SignsZeroAndNan) {
  CentroidSorter sorter;
  std::vector<uint32_t> order;
  std::vector<float> depths{0.0f, -0.0f, 3.0f, -2.0f, std::nanf(""), 1e-30f, -1e30f, 1e30f};
  sorter.sortBackToFront(depths, &order);
  EXPECT_EQ(order.front(), 7u);  // 1e30 farthest
  EXPECT_EQ(order[1], 2u);
  EXPECT_EQ(order.back(), 4u);   // NaN last
  EXPECT_EQ(order[order.size() - 2], 6u);
}

}  // namespace
}  // namespace cellproj
