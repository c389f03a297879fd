#include "engine/sort/mpvo.h"


namespace cellproj {

void MpvoSorter::reverseEdges(uint32_t nodes, std::span<const uint32_t> offsets, std::span<const uint32_t> edges) {
  // behind_[behindOffsets_[k] ..] are the cells behind k.
  behindOffsets_.assign(nodes + 1, 0);
  for (uint32_t target : edges) ++behindOffsets_[target + 1];
  for (uint32_t k = 0; k < nodes; ++k) behindOffsets_[k + 1] += behindOffsets_[k];
  behind_.resize(edges.size());
  cursor_.assign(behindOffsets_.begin(), behindOffsets_.end() - 1);
  for (uint32_t k = 0; k < nodes; ++k)
    for (uint32_t e = offsets[k]; e < offsets[k + 1]; ++e) behind_[cursor_[edges[e]]++] = k;
}

MpvoStats MpvoSorter::sortBackToFront(uint32_t nodes, std::span<const uint32_t> offsets,
                                      std::span<const uint32_t> edges, std::span<const uint32_t> inDegree,
                                      const FallbackOrder& makeFallback, std::vector<uint32_t>* order) {
  MpvoStats stats;
  stats.edges = edges.size();
  // indegree_: edges from cells not yet emitted. It reaches 0 once, when
  // the cell is queued (or is forced to 0 by a cycle break), so a cell is
  // queued once; with the queue empty, 0 means emitted.
  if (inDegree.size() == nodes) {
    indegree_.assign(inDegree.begin(), inDegree.end());
  } else {
    indegree_.assign(nodes, 0);
    for (uint32_t target : edges) ++indegree_[target];
  }
  ready_.clear();
  ready_.reserve(nodes);
  for (uint32_t k = 0; k < nodes; ++k)
    if (indegree_[k] == 0) ready_.push_back(k);
  order->clear();
  order->reserve(nodes);
  // The ready cells as a stack: the next cell released is emitted next, so
  // that the emission stays near where it was in the mesh (a queue sweeps
  // a wavefront over the whole mesh, and its memory).
  size_t cursor = 0;
  std::span<const uint32_t> fallback;
  bool stalled = false;
  uint32_t walk = 0;  // stamp of the current walk in walked_
  while (order->size() < nodes) {
    if (ready_.empty()) {
      // Every waiting cell waits on another: the graph holds a cycle. From
      // the first waiting cell of the fallback order (cells before the
      // cursor are emitted, so it only moves forward), follow the cells it
      // waits on, back to front, until the walk meets itself: that cell
      // lies on a cycle, and is emitted.
      if (!stalled) {
        fallback = makeFallback();
        reverseEdges(nodes, offsets, edges);
        walked_.assign(nodes, 0);
        stalled = true;
      }
      while (cursor < fallback.size() && indegree_[fallback[cursor]] == 0) ++cursor;
      if (cursor == fallback.size()) break;  // cannot happen: some cell waits
      ++walk;
      uint32_t node = fallback[cursor];
      while (walked_[node] != walk) {
        walked_[node] = walk;
        // A waiting cell has a cell behind it not yet emitted; where its
        // count says so but none is left (an edge counted twice), it waits
        // on nothing and is emitted.
        uint32_t e = behindOffsets_[node];
        const uint32_t end = behindOffsets_[node + 1];
        while (e < end && indegree_[behind_[e]] == 0) ++e;
        if (e == end) break;
        node = behind_[e];
      }
      indegree_[node] = 0;
      ready_.push_back(node);
      ++stats.cycleBreaks;
    }
    const uint32_t node = ready_.back();
    ready_.pop_back();
    order->push_back(node);
    for (uint32_t e = offsets[node]; e < offsets[node + 1]; ++e) {
      const uint32_t next = edges[e];
      if (indegree_[next] != 0 && --indegree_[next] == 0) ready_.push_back(next);
    }
  }
  return stats;
}

MpvoStats MpvoSorter::sortNonConvex(uint32_t nodes, std::span<const uint32_t> behindOffsets,
                                    std::span<const uint32_t> behind, std::span<const uint32_t> roots,
                                    std::vector<uint32_t>* order) {
  MpvoStats stats;
  stats.edges = behind.size();
  // 0 unvisited, 1 open (on the stack), 2 emitted.
  emitted_.assign(nodes, 0);
  order->clear();
  order->reserve(nodes);
  // Each open cell with the next and the end of its behind list.
  dfs_.clear();
  auto visit = [&](uint32_t root) {
    if (emitted_[root]) return;
    emitted_[root] = 1;
    dfs_.push_back({root, behindOffsets[root], behindOffsets[root + 1]});
    while (!dfs_.empty()) {
      Open& top = dfs_.back();
      if (top.next < top.end) {
        const uint32_t next = behind[top.next++];
        if (emitted_[next] == 1) {
          ++stats.cycleBreaks;
        } else if (emitted_[next] == 0) {
          emitted_[next] = 1;
          dfs_.push_back({next, behindOffsets[next], behindOffsets[next + 1]});
        }
        continue;
      }
      emitted_[top.node] = 2;
      order->push_back(top.node);
      dfs_.pop_back();
    }
  };
  for (uint32_t node : roots) visit(node);
  for (uint32_t node = 0; node < nodes; ++node) visit(node);
  return stats;
}

}  // namespace cellproj
