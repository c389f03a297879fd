// Strongly connected components of a directed graph (Tarjan 1972, O(V+E),
// iterative: no recursion however long a chain). The visibility graph's
// components of more than one node are its cycles: `subdivide = problem`
// subdivides the whole cells on them (cell_frame.cpp), since a cycle has no
// back-to-front order and MPVO can only break it somewhere.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace cellproj {

// Reusable buffers: allocates nothing once they have grown.
class StrongComponents {
 public:
  // nodes nodes; out-edges of node k at edges[offsets[k] .. offsets[k+1]).
  // Returns the number of components; component(k) is node k's, numbered
  // in the order Tarjan closes them (a component before every component
  // with an edge into it), size(c) its node count.
  uint32_t find(uint32_t nodes, std::span<const uint32_t> offsets, std::span<const uint32_t> edges);
  uint32_t component(uint32_t node) const { return component_[node]; }
  uint32_t size(uint32_t component) const { return size_[component]; }

 private:
  struct Frame {
    uint32_t node, next;  // the node being visited, its next edge
  };
  std::vector<uint32_t> index_, low_, stack_, component_, size_;
  std::vector<uint8_t> onStack_;
  std::vector<Frame> calls_;
};

}  // namespace cellproj
