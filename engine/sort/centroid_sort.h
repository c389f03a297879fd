// `sort = centroid` (DESIGN.md §3): cells back to front by the depth of
// their centroids, distance to the eye in perspective, distance along the
// view axis in orthographic. A linear-time LSD radix sort over 32-bit keys
// made from the float depths, not a comparison sort.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/thread_pool.h"

namespace cellproj {

// Reusable buffers: sorting allocates nothing once they have grown.
class CentroidSorter {
 public:
  // order receives the indices 0 .. depths.size()-1, farthest first (back
  // to front). Equal depths keep index order (the sort is stable, so the
  // order is the same on any number of threads). NaN depths go last.
  // threads: where the keys are made and each pass's histograms and
  // scatter run, a fixed range per thread (null: the caller's thread).
  void sortBackToFront(std::span<const float> depths, std::vector<uint32_t>* order, ThreadPool* threads = nullptr);

 private:
  void sortSerial(std::span<const float> depths, std::vector<uint32_t>* order);
  static constexpr int kBucketBits = 8;
  static constexpr size_t kBuckets = size_t(1) << kBucketBits;
  std::vector<uint32_t> keys_, keysScratch_, indexScratch_;
  // Per range: its keys' least and greatest, its count per bucket, then
  // its first slot per bucket (ranges x (kBuckets + 1), the last bucket
  // NaN's); each bucket's first slot.
  std::vector<uint32_t> rangeLow_, rangeHigh_, rangeCounts_, bucketFirst_;
};

// The radix key of a float: unsigned order equals the float order, with
// larger depths giving smaller keys (farthest first).
uint32_t backToFrontKey(float depth);

}  // namespace cellproj
