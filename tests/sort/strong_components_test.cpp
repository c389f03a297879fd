#include "engine/sort/strong_components.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace cellproj {
namespace {

struct Graph {
  std::vector<uint32_t> offsets, edges;
};

Graph fromLists(const std::vector<std::vector<uint32_t>>& lists) {
  Graph g;
  g.offsets.push_back(0);
  for (const auto& out : lists) {
    g.edges.insert(g.edges.end(), out.begin(), out.end());
    g.offsets.push_back(uint32_t(g.edges.size()));
  }
  return g;
}

// Whether b is reachable from a (a breadth-first walk).
bool reaches(const Graph& g, uint32_t a, uint32_t b) {
  std::vector<uint8_t> seen(g.offsets.size() - 1, 0);
  std::vector<uint32_t> queue = {a};
  seen[a] = 1;
  for (size_t k = 0; k < queue.size(); ++k) {
    if (queue[k] == b) return true;
    for (uint32_t e = g.offsets[queue[k]]; e < g.offsets[queue[k] + 1]; ++e)
      if (!seen[g.edges[e]]) {
        seen[g.edges[e]] = 1;
        queue.push_back(g.edges[e]);
      }
  }
  return false;
}

TEST(StrongComponents, CyclesAreComponentsAndChainsAreNot) {
  // 0 -> 1 -> 2 -> 0 (a cycle), 2 -> 3 -> 4 (a chain), 4 <-> 5 (a 2-cycle),
  // 6 alone with an edge to itself.
  const Graph g = fromLists({{1}, {2}, {0, 3}, {4}, {5}, {4}, {6}});
  StrongComponents scc;
  const uint32_t count = scc.find(7, g.offsets, g.edges);
  EXPECT_EQ(count, 4u);
  EXPECT_EQ(scc.component(0), scc.component(1));
  EXPECT_EQ(scc.component(1), scc.component(2));
  EXPECT_EQ(scc.size(scc.component(0)), 3u);
  EXPECT_EQ(scc.size(scc.component(3)), 1u);
  EXPECT_NE(scc.component(3), scc.component(4));
  EXPECT_EQ(scc.component(4), scc.component(5));
  EXPECT_EQ(scc.size(scc.component(5)), 2u);
  EXPECT_EQ(scc.size(scc.component(6)), 1u);
  // Closed before every component with an edge into it.
  EXPECT_LT(scc.component(4), scc.component(3));
  EXPECT_LT(scc.component(3), scc.component(0));
}

TEST(StrongComponents, MatchMutualReachabilityOnRandomGraphs) {
  std::mt19937 rng(3);
  StrongComponents scc;  // reused: no state carried between graphs
  for (int trial = 0; trial < 30; ++trial) {
    const uint32_t nodes = 1 + rng() % 40;
    std::vector<std::vector<uint32_t>> lists(nodes);
    const uint32_t edgeCount = rng() % (3 * nodes);
    for (uint32_t e = 0; e < edgeCount; ++e) lists[rng() % nodes].push_back(rng() % nodes);
    const Graph g = fromLists(lists);
    const uint32_t count = scc.find(nodes, g.offsets, g.edges);
    uint32_t total = 0;
    for (uint32_t c = 0; c < count; ++c) total += scc.size(c);
    EXPECT_EQ(total, nodes);
    for (uint32_t a = 0; a < nodes; ++a)
      for (uint32_t b = 0; b < nodes; ++b)
        EXPECT_EQ(scc.component(a) == scc.component(b), reaches(g, a, b) && reaches(g, b, a))
            << "trial " << trial << " nodes " << a << ", " << b;
  }
}

TEST(StrongComponents, ALongChainNeedsNoRecursion) {
  // 200,000 nodes in one cycle: one component, found without a deep stack.
  const uint32_t nodes = 200000;
  std::vector<uint32_t> offsets(nodes + 1), edges(nodes);
  for (uint32_t k = 0; k < nodes; ++k) {
    offsets[k] = k;
    edges[k] = (k + 1) % nodes;
  }
  offsets[nodes] = nodes;
  StrongComponents scc;
  EXPECT_EQ(scc.find(nodes, offsets, edges), 1u);
  EXPECT_EQ(scc.size(0), nodes);
}

}  // namespace
}  // namespace cellproj
