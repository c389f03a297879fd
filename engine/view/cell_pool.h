// The cell pool of DESIGN.md §2 step 2 (the paper's §5): the renderable
// cells of a frame are the mesh's cells that are not subdivided plus, for
// each subdivided cell, a block of its tetrahedra from the split table
// (engine/mesh, the lowest-index diagonals: neighbours agree on every
// shared face). Blocks are pre-allocated, kMaxSplitTets tetrahedra each,
// and reused through a free list; per frame only the cells whose wanted
// state changed are subdivided or restored (the paper's `subdivided` /
// `oldsubdivided`), so a frame that changes nothing does no work beyond
// one pass over the flags and allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/methods.h"
#include "engine/core/thread_pool.h"
#include "engine/mesh/mesh.h"
#include "engine/mesh/zoo.h"

namespace cellproj {

// The `subdivide` modes (engine/core/methods.h) all work on one pool: none
// (every cell whole), problem (the problem cells and the cells reflex at
// their own edges split, the paper's method), faces (as problem, and every
// other quadrilateral taken as its two triangles), tets (every cell split).

struct PoolUpdate {
  uint64_t subdivided = 0;  // cells split this frame
  uint64_t restored = 0;    // cells whose block went back to the free list
};

class CellPool {
 public:
  // blockCapacity: blocks made up front (more are added, and counted in
  // allocations(), only when a frame needs them).
  CellPool(const Mesh& mesh, size_t blockCapacity);

  // wanted[cell] != 0: the cell is to be subdivided this frame. threads:
  // where the changed cells are looked for (null: the caller's thread);
  // they are then changed in cell order, so the blocks are the same
  // either way.
  PoolUpdate update(std::span<const uint8_t> wanted, ThreadPool* threads = nullptr);

  const std::vector<uint8_t>& subdivided() const { return subdivided_; }
  // The cells the last update subdivided or restored, in cell order.
  std::span<const uint32_t> changed() const { return {changed_.data(), changedCount_}; }
  size_t subdividedCount() const { return activeBlocks_; }
  // Tetrahedra of the active blocks.
  size_t tetCount() const { return activeTets_; }
  // Times the block storage grew (0 in steady state).
  uint64_t allocations() const { return allocations_; }

  struct Block {
    uint32_t cell = UINT32_MAX;  // UINT32_MAX: free
    uint8_t tetCount = 0;
    std::array<std::array<uint32_t, 4>, kMaxSplitTets> tets{};  // global point ids, positively oriented
  };
  // Every block, free ones included (cell == UINT32_MAX); the frame walks
  // them in order.
  const std::vector<Block>& blocks() const { return blocks_; }
  // The block of a subdivided cell (UINT32_MAX when whole).
  uint32_t blockOf(uint32_t cell) const { return blockOf_[cell]; }

 private:
  // update's: the changed cells, in order, and the scan's chunk sums.
  std::vector<uint32_t> changed_;
  size_t changedCount_ = 0;
  std::vector<uint64_t> chunkSums_;
  void subdivide(uint32_t cell);
  void restore(uint32_t cell);

  const Mesh& mesh_;
  std::vector<uint8_t> subdivided_;
  std::vector<uint32_t> blockOf_;  // per cell: its block, or UINT32_MAX
  std::vector<Block> blocks_;
  std::vector<uint32_t> freeBlocks_;
  size_t activeBlocks_ = 0, activeTets_ = 0;
  uint64_t allocations_ = 0;
};

}  // namespace cellproj
