// The MPVO sorter on graphs: a chain, a diamond, and a cycle it must break.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/sort/mpvo.h"

namespace cellproj {
namespace {

std::vector<uint32_t> sortGraph(uint32_t nodes, const std::vector<std::vector<uint32_t>>& out,
                                const std::vector<uint32_t>& fallback, MpvoStats* stats) {
  std::vector<uint32_t> offsets{0}, edges;
  for (const auto& list : out) {
    edges.insert(edges.end(), list.begin(), list.end());
    offsets.push_back(uint32_t(edges.size()));
  }
  MpvoSorter sorter;
  std::vector<uint32_t> order;
  auto make = [&] { return std::span<const uint32_t>(fallback); };
  *stats = sorter.sortBackToFront(nodes, offsets, edges, {}, fallbackOrder(make), &order);
  return order;
}

size_t position(const std::vector<uint32_t>& order, uint32_t node) {
  return size_t(std::find(order.begin(), order.end(), node) - order.begin());
}

TEST(Mpvo, EveryEdgeGoesBackToFront) {
  // 0 -> 1 -> 3, 0 -> 2 -> 3: 0 is behind everything, 3 in front.
  MpvoStats stats;
  const std::vector<uint32_t> order = sortGraph(4, {{1, 2}, {3}, {3}, {}}, {0, 1, 2, 3}, &stats);
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(order.front(), 0u);
  EXPECT_EQ(order.back(), 3u);
  EXPECT_EQ(stats.cycleBreaks, 0u);
  EXPECT_EQ(stats.edges, 4u);
}

TEST(Mpvo, AnAcyclicGraphNeverAsksForTheFallbackOrder) {
  std::vector<uint32_t> offsets{0, 2, 3, 4, 4}, edges{1, 2, 3, 3};
  MpvoSorter sorter;
  std::vector<uint32_t> order;
  int asked = 0;
  const std::vector<uint32_t> fallback{0, 1, 2, 3};
  auto make = [&] {
    ++asked;
    return std::span<const uint32_t>(fallback);
  };
  sorter.sortBackToFront(4, offsets, edges, {}, fallbackOrder(make), &order);
  EXPECT_EQ(asked, 0);
  EXPECT_EQ(order.size(), 4u);
}

TEST(Mpvo, ACycleIsBrokenAtTheFallbackOrdersFirstWaitingCellAndCounted) {
  // 0 -> 1 -> 2 -> 0, and 3 in front of 2: nothing is free until the
  // first waiting cell of the fallback order (1, the farthest) goes first.
  MpvoStats stats;
  const std::vector<uint32_t> order = sortGraph(4, {{1}, {2}, {0, 3}, {}}, {1, 0, 2, 3}, &stats);
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(stats.cycleBreaks, 1u);
  EXPECT_EQ(order[0], 1u);
  EXPECT_LT(position(order, 1), position(order, 2));
  EXPECT_LT(position(order, 2), position(order, 3));
  std::vector<uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<uint32_t>{0, 1, 2, 3}));
}

TEST(Mpvo, ACycleIsBrokenOnTheCycleNotDownstreamOfIt) {
  // 0 -> 1 -> 2 -> 0 and a chain 2 -> 3 -> 4 -> 5 waiting on it, the
  // chain farthest in the fallback order. Emitting the first waiting cell
  // (5) would break the order three times before reaching the cycle; the
  // walk back from 5 finds the cycle and breaks it once, and the chain
  // keeps its order.
  MpvoStats stats;
  const std::vector<uint32_t> order =
      sortGraph(6, {{1}, {2}, {0, 3}, {4}, {5}, {}}, {5, 4, 3, 0, 1, 2}, &stats);
  ASSERT_EQ(order.size(), 6u);
  EXPECT_EQ(stats.cycleBreaks, 1u);
  EXPECT_LT(position(order, 2), position(order, 3));
  EXPECT_LT(position(order, 3), position(order, 4));
  EXPECT_LT(position(order, 4), position(order, 5));
}

TEST(Mpvonc, DepthFirstPutsEveryCellAfterThoseBehindIt) {
  // Two separate chains (no face between them): 0 -> 1 and 2 -> 3. The
  // visits start at the exterior cells, farthest first: 3, then 1. Given
  // as the behind relation: 0 is behind 1, 2 behind 3.
  std::vector<uint32_t> offsets{0, 0, 1, 1, 2}, edges{0, 2};
  const std::vector<uint32_t> roots{3, 1};
  MpvoSorter sorter;
  std::vector<uint32_t> order;
  const MpvoStats stats = sorter.sortNonConvex(4, offsets, edges, roots, &order);
  EXPECT_EQ(order, (std::vector<uint32_t>{2, 3, 0, 1}));
  EXPECT_EQ(stats.cycleBreaks, 0u);
  // A cycle 0 -> 1 -> 2 -> 0 is closed once and every cell still comes out.
  std::vector<uint32_t> cycleOffsets{0, 1, 2, 3}, cycleEdges{2, 0, 1};
  const MpvoStats cyc = sorter.sortNonConvex(3, cycleOffsets, cycleEdges, std::vector<uint32_t>{0, 1, 2}, &order);
  EXPECT_EQ(cyc.cycleBreaks, 1u);
  std::vector<uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<uint32_t>{0, 1, 2}));
}

}  // namespace
}  // namespace cellproj
