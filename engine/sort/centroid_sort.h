// `sort = centroid` (DESIGN.md §3): cells back to front by the depth of
// their centroids, distance to the eye in perspective, distance along the
// view axis in orthographic. A linear-time LSD radix sort over 32-bit keys
// made from the float depths, not a comparison sort.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace cellproj {

// Reusable buffers: sorting allocates nothing once they have grown.
class CentroidSorter {
 public:
  // order receives the indices 0 .. depths.size()-1, farthest first (back
  // to front). Equal depths keep index order (the sort is stable). NaN
  // depths go last.
  void sortBackToFront(std::span<const float> depths, std::vector<uint32_t>* order);

 private:
  std::vector<uint32_t> keys_, keysScratch_, indexScratch_;
};

// The radix key of a float: unsigned order equals the float order, with
// larger depths giving smaller keys (farthest first).
uint32_t backToFrontKey(float depth);

}  // namespace cellproj
