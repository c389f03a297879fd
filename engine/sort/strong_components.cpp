#include "engine/sort/strong_components.h"

#include <algorithm>

namespace cellproj {

uint32_t StrongComponents::find(uint32_t nodes, std::span<const uint32_t> offsets, std::span<const uint32_t> edges) {
  constexpr uint32_t kUnvisited = UINT32_MAX;
  index_.assign(nodes, kUnvisited);
  low_.resize(nodes);
  component_.resize(nodes);
  onStack_.assign(nodes, 0);
  stack_.clear();
  size_.clear();
  uint32_t counter = 0;
  auto open = [&](uint32_t node) {
    index_[node] = low_[node] = counter++;
    stack_.push_back(node);
    onStack_[node] = 1;
    calls_.push_back({node, offsets[node]});
  };
  for (uint32_t root = 0; root < nodes; ++root) {
    if (index_[root] != kUnvisited) continue;
    open(root);
    while (!calls_.empty()) {
      Frame& call = calls_.back();
      const uint32_t node = call.node;
      if (call.next < offsets[node + 1]) {
        const uint32_t next = edges[call.next++];
        if (index_[next] == kUnvisited) {
          open(next);  // invalidates `call`
        } else if (onStack_[next]) {
          low_[node] = std::min(low_[node], index_[next]);
        }
        continue;
      }
      // Every edge of node followed: it roots a component when nothing
      // below it reached further up the stack.
      if (low_[node] == index_[node]) {
        const uint32_t id = uint32_t(size_.size());
        uint32_t count = 0, member;
        do {
          member = stack_.back();
          stack_.pop_back();
          onStack_[member] = 0;
          component_[member] = id;
          ++count;
        } while (member != node);
        size_.push_back(count);
      }
      calls_.pop_back();
      if (!calls_.empty()) low_[calls_.back().node] = std::min(low_[calls_.back().node], low_[node]);
    }
  }
  return uint32_t(size_.size());
}

}  // namespace cellproj
