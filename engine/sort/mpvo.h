// `sort = mpvo` (DESIGN.md §2 step 3; Williams 1992): the cells' visibility
// graph over shared faces, edges set by the arrows, in back-to-front
// topological order. For a cell A and its neighbour B across a face that A
// sees as a front face (the eye is outside A across it), B lies between
// the eye and A along every ray through the face, so A is drawn first: the
// edge A -> B. Cells with no cell behind them go first; each emitted cell
// releases those in front of it. Exact for a convex mesh whose cells are
// convex; a non-convex exterior can need edges across gaps that no face
// carries (SXMPVO, a later issue).
//
// Cycles (three cells each partly behind the next) stop the emission. From
// the waiting cell that comes first in a given fallback order (the centroid
// order, farthest first) the sort walks back along the cells it waits on
// until the walk meets itself, and emits that cell, which lies on a cycle:
// one break per cycle met, not one per cell waiting downstream of it. The
// break is counted. Never an endless loop: every break emits a cell, a walk
// visits each cell at most once, and a cursor walks the fallback order
// once in all.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace cellproj {

struct MpvoStats {
  uint64_t edges = 0;
  uint64_t cycleBreaks = 0;  // cells emitted while others still waited on them
};

// Every node once, the order cycle breaks follow (farthest first); asked
// for only when the graph holds a cycle, so that an acyclic graph costs no
// centroid sort. A non-owning reference to a callable (no allocation): the
// callable must outlive the sort.
struct FallbackOrder {
  void* context = nullptr;
  std::span<const uint32_t> (*make)(void*) = nullptr;
  std::span<const uint32_t> operator()() const { return make(context); }
};

template <class Callable>
FallbackOrder fallbackOrder(Callable& callable) {
  return {&callable, [](void* c) { return std::span<const uint32_t>((*static_cast<Callable*>(c))()); }};
}

// Reusable buffers: allocates nothing once they have grown.
class MpvoSorter {
 public:
  // nodes cells; out-edges of node k at edges[offsets[k] .. offsets[k+1])
  // (node indices in front of k); inDegree: per node the number of edges
  // into it, when the caller has it (else empty: counted here). order
  // receives every node once, back to front.
  MpvoStats sortBackToFront(uint32_t nodes, std::span<const uint32_t> offsets, std::span<const uint32_t> edges,
                            std::span<const uint32_t> inDegree, const FallbackOrder& fallback,
                            std::vector<uint32_t>* order);

  // `sort = mpvonc` (Williams 1992, the non-convex variant): depth-first
  // over the "behind" relation, so a cell is emitted after every cell
  // behind it; the visits start at `roots` (the exterior cells, farthest
  // first in centroid order), then at whatever is left, in index order
  // (rare: following front faces from any cell reaches the exterior). Where no face connects two parts of a non-convex
  // mesh the centroid order of the visits decides between them
  // (approximate). A cell met again while its own visit is open closes a
  // cycle: counted, and not followed. The graph is given as the behind
  // relation itself: behind[behindOffsets[k] .. behindOffsets[k+1]) are the
  // cells behind k (the reversed edges of sortBackToFront's graph).
  MpvoStats sortNonConvex(uint32_t nodes, std::span<const uint32_t> behindOffsets, std::span<const uint32_t> behind,
                          std::span<const uint32_t> roots, std::vector<uint32_t>* order);

 private:
  // The reversed graph (who is behind whom): behindOffsets_, behind_.
  void reverseEdges(uint32_t nodes, std::span<const uint32_t> offsets, std::span<const uint32_t> edges);

  std::vector<uint32_t> indegree_, ready_, walked_;
  std::vector<uint8_t> emitted_;
  // mpvonc: the reversed graph (who is behind whom) and the DFS stack.
  std::vector<uint32_t> behindOffsets_, behind_, cursor_;
  struct Open {
    uint32_t node, next, end;
  };
  std::vector<Open> dfs_;
};

}  // namespace cellproj
