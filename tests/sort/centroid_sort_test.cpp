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

TEST(CentroidSort, ThreadsGiveTheSerialOrder) {
  // Above 64 Ki keys each thread sorts a range of each pass; the ranges'
  // slots must interleave so that the order is the stable one. Depths
  // from a narrow range with many ties, and NaNs, so that every byte pass
  // and the skipped ones are exercised.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> step(0, 70000);
  std::vector<float> depths(200003);
  for (float& d : depths) d = 10.0f + 1e-3f * float(step(rng));
  for (size_t k = 0; k < depths.size(); k += 101) depths[k] = std::nanf("");
  std::vector<uint32_t> serial, threaded;
  CentroidSorter one, two;
  one.sortBackToFront(depths, &serial);
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    two.sortBackToFront(depths, &threaded, &pool);
    EXPECT_EQ(threaded, serial) << threads << " threads";
  }
  std::vector<uint32_t> expected(depths.size());
  for (size_t k = 0; k < expected.size(); ++k) expected[k] = uint32_t(k);
  std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) {
    if (std::isnan(depths[a]) || std::isnan(depths[b])) return !std::isnan(depths[a]) && std::isnan(depths[b]);
    return depths[a] > depths[b];
  });
  EXPECT_EQ(serial, expected);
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
