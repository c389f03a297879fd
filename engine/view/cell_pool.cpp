#include "engine/view/cell_pool.h"

#include <algorithm>

#include "engine/core/error.h"

namespace cellproj {

CellPool::CellPool(const Mesh& mesh, size_t blockCapacity)
    : mesh_(mesh), subdivided_(mesh.cellCount(), 0), blockOf_(mesh.cellCount(), UINT32_MAX) {
  blocks_.resize(blockCapacity);
  // The free list never holds more than every block: reserved once.
  freeBlocks_.reserve(std::max<size_t>(blockCapacity, mesh.cellCount()));
  for (size_t k = blockCapacity; k-- > 0;) freeBlocks_.push_back(uint32_t(k));
}

PoolUpdate CellPool::update(std::span<const uint8_t> wanted, ThreadPool* threads) {
  CELLPROJ_CHECK(wanted.size() == subdivided_.size(), "pool update with ", wanted.size(), " flags for ",
                 subdivided_.size(), " cells");
  PoolUpdate result;
  // The changed cells in cell order (the pass over every flag is what a
  // frame costs here; the changes are few).
  ThreadPool serial(1);
  changed_.resize(wanted.size());
  auto differs = [&](size_t cell) { return uint64_t((wanted[cell] != 0) != (subdivided_[cell] != 0)); };
  const uint64_t changes = exclusiveScan(threads ? *threads : serial, wanted.size(), &chunkSums_, differs,
                                         [&](size_t cell, uint64_t at) {
                                           if (differs(cell)) changed_[at] = uint32_t(cell);
                                         });
  changedCount_ = changes;
  for (uint64_t k = 0; k < changes; ++k) {
    const uint32_t cell = changed_[k];
    if (wanted[cell] != 0) {
      subdivide(cell);
      ++result.subdivided;
    } else {
      restore(cell);
      ++result.restored;
    }
  }
  return result;
}

void CellPool::subdivide(uint32_t cell) {
  if (freeBlocks_.empty()) {
    // Grow by half again (amortised); the one allocation a frame may make.
    // Never more blocks than cells, so the free list's reserve holds.
    const size_t old = blocks_.size();
    const size_t grown = std::max(old + 1, std::min(std::max<size_t>(16, old + old / 2), subdivided_.size()));
    blocks_.resize(grown);
    for (size_t k = grown; k-- > old;) freeBlocks_.push_back(uint32_t(k));
    ++allocations_;
  }
  const uint32_t b = freeBlocks_.back();
  freeBlocks_.pop_back();
  Block& block = blocks_[b];
  const CellType type = mesh_.cellTypes[cell];
  auto ids = mesh_.cellVertices(cell);
  if (type == CellType::Tetra) {
    block.tetCount = 1;
    block.tets[0] = {ids[0], ids[1], ids[2], ids[3]};
  } else {
    const TetSplit& split = splitTable(type, diagonalMask(type, ids));
    CELLPROJ_CHECK(split.tetCount > 0, "cell ", cell, " has no split for its diagonals");
    block.tetCount = split.tetCount;
    for (int t = 0; t < split.tetCount; ++t)
      for (int k = 0; k < 4; ++k) block.tets[t][k] = ids[split.tets[t][k]];
  }
  block.cell = cell;
  blockOf_[cell] = b;
  subdivided_[cell] = 1;
  ++activeBlocks_;
  activeTets_ += block.tetCount;
}

void CellPool::restore(uint32_t cell) {
  const uint32_t b = blockOf_[cell];
  Block& block = blocks_[b];
  activeTets_ -= block.tetCount;
  block.cell = UINT32_MAX;
  block.tetCount = 0;
  freeBlocks_.push_back(b);
  blockOf_[cell] = UINT32_MAX;
  subdivided_[cell] = 0;
  --activeBlocks_;
}

}  // namespace cellproj
