#include "engine/sort/centroid_sort.h"

#include <cmath>
#include <algorithm>
#include <bit>
#include <cstring>

namespace cellproj {

uint32_t backToFrontKey(float depth) {
  if (std::isnan(depth)) return UINT32_MAX;
  uint32_t bits;
  std::memcpy(&bits, &depth, sizeof bits);
  // IEEE order as unsigned: flip all bits of negatives, the sign bit of
  // positives. Then invert, so the farthest comes first.
  const uint32_t ascending = (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
  return ~ascending;
}

void CentroidSorter::sortSerial(std::span<const float> depths, std::vector<uint32_t>* order) {
  // One thread: four LSD passes of 8 bits over the whole array (2 ms
  // faster than the partition below at 1 M keys in a frame, whose caches
  // the frame's other stages have filled).
  const size_t n = depths.size();
  // The keys and all four byte histograms in one pass.
  size_t counts[4][257] = {};
  for (size_t k = 0; k < n; ++k) {
    const uint32_t key = backToFrontKey(depths[k]);
    keys_[k] = key;
    (*order)[k] = uint32_t(k);
    ++counts[0][(key & 0xFFu) + 1];
    ++counts[1][((key >> 8) & 0xFFu) + 1];
    ++counts[2][((key >> 16) & 0xFFu) + 1];
    ++counts[3][(key >> 24) + 1];
  }
  // Four passes of 8 bits, least significant first; each pass is stable.
  uint32_t* keys = keys_.data();
  uint32_t* keysOut = keysScratch_.data();
  uint32_t* index = order->data();
  uint32_t* indexOut = indexScratch_.data();
  for (int pass = 0; pass < 4; ++pass) {
    const int shift = 8 * pass;
    size_t* count = counts[pass];
    if (n == 0 || count[1 + ((keys[0] >> shift) & 0xFFu)] == n) continue;  // every key has the same byte
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (size_t k = 0; k < n; ++k) {
      const size_t at = count[(keys[k] >> shift) & 0xFFu]++;
      keysOut[at] = keys[k];
      indexOut[at] = index[k];
    }
    std::swap(keys, keysOut);
    std::swap(index, indexOut);
  }
  if (index != order->data()) std::memcpy(order->data(), index, n * sizeof(uint32_t));
}

void CentroidSorter::sortBackToFront(std::span<const float> depths, std::vector<uint32_t>* order,
                                     ThreadPool* threads) {
  const size_t n = depths.size();
  keys_.resize(n);
  keysScratch_.resize(n);
  indexScratch_.resize(n);
  order->resize(n);
  if (!threads || threads->threads() == 1 || n < 65536) {
    sortSerial(depths, order);
    return;
  }
  // On threads, most significant digit first, then least: the keys are
  // partitioned by their top bits above the smallest key (up to 256
  // buckets across the keys' actual range, so that a narrow range of
  // depths still spreads), and each bucket, small enough to stay in cache,
  // is sorted by its low bits in 8-bit LSD passes. Both steps are stable,
  // so the order is the serial one. The partition runs a fixed range per
  // thread (its scatter is bound by memory); the buckets are taken by
  // whichever thread is free.
  const int ranges = threads->threads();
  rangeCounts_.resize(size_t(ranges) * (kBuckets + 1));
  rangeLow_.assign(size_t(ranges), UINT32_MAX);
  rangeHigh_.assign(size_t(ranges), 0);
  auto rangeBegin = [&](size_t r) { return n * r / size_t(ranges); };
  auto forRanges = [&](auto&& body) {
    threads->parallelFor(size_t(ranges), [&](size_t first, size_t last, int) {
      for (size_t r = first; r < last; ++r) body(r);
    });
  };
  forRanges([&](size_t r) {
    uint32_t low = UINT32_MAX, high = 0;
    for (size_t k = rangeBegin(r), end = rangeBegin(r + 1); k < end; ++k) {
      const uint32_t key = backToFrontKey(depths[k]);
      keys_[k] = key;
      // NaN's key (UINT32_MAX, no depth has it) is left out of the range:
      // NaNs have a bucket of their own, last.
      if (key == UINT32_MAX) continue;
      low = std::min(low, key);
      high = std::max(high, key);
    }
    rangeLow_[r] = low;
    rangeHigh_[r] = high;
  });
  const uint32_t least = *std::min_element(rangeLow_.begin(), rangeLow_.end());
  const uint32_t low = least == UINT32_MAX ? 0 : least;  // every depth NaN
  const uint32_t span = *std::max_element(rangeHigh_.begin(), rangeHigh_.end()) - low;
  const int bits = span == 0 ? 0 : 32 - std::countl_zero(span);
  const int shift = std::max(0, bits - kBucketBits);
  const auto bucket = [low, shift](uint32_t key) { return key == UINT32_MAX ? kBuckets : (key - low) >> shift; };
  // The partition, into the scratch arrays.
  forRanges([&](size_t r) {
    uint32_t* count = rangeCounts_.data() + r * (kBuckets + 1);
    std::fill_n(count, kBuckets + 1, 0u);
    for (size_t k = rangeBegin(r), end = rangeBegin(r + 1); k < end; ++k) ++count[bucket(keys_[k])];
  });
  // Bucket-major, range-minor: range r's keys of bucket b follow those of
  // the ranges before it.
  bucketFirst_.resize(kBuckets + 2);
  uint32_t at = 0;
  for (size_t b = 0; b <= kBuckets; ++b) {
    bucketFirst_[b] = at;
    for (size_t r = 0; r < size_t(ranges); ++r) {
      uint32_t& slot = rangeCounts_[r * (kBuckets + 1) + b];
      const uint32_t count = slot;
      slot = at;
      at += count;
    }
  }
  bucketFirst_[kBuckets + 1] = at;
  forRanges([&](size_t r) {
    uint32_t* next = rangeCounts_.data() + r * (kBuckets + 1);
    for (size_t k = rangeBegin(r), end = rangeBegin(r + 1); k < end; ++k) {
      const uint32_t slot = next[bucket(keys_[k])]++;
      keysScratch_[slot] = keys_[k] - low;  // the bucket sorts by the bits below its own
      indexScratch_[slot] = uint32_t(k);
    }
  });
  // Each bucket by the low `shift` bits of its keys above `low`, ending in
  // *order.
  const int passes = (shift + 7) / 8;
  auto sortBucket = [&](size_t b) {
    const uint32_t first = bucketFirst_[b], last = bucketFirst_[b + 1];
    uint32_t* keys = keysScratch_.data() + first;
    uint32_t* index = indexScratch_.data() + first;
    uint32_t* keysOut = keys_.data() + first;
    uint32_t* indexOut = order->data() + first;
    const size_t count = last - first;
    for (int pass = 0; pass < passes && count > 1 && b < kBuckets; ++pass) {
      const int digit = 8 * pass;
      const int width = std::min(8, shift - digit);
      const uint32_t mask = (1u << width) - 1u;
      uint32_t slots[257] = {};
      for (size_t k = 0; k < count; ++k) ++slots[((keys[k] >> digit) & mask) + 1];
      if (slots[1 + ((keys[0] >> digit) & mask)] == count) continue;  // one digit throughout
      for (int d = 0; d < 256; ++d) slots[d + 1] += slots[d];
      for (size_t k = 0; k < count; ++k) {
        const uint32_t slot = slots[(keys[k] >> digit) & mask]++;
        keysOut[slot] = keys[k];
        indexOut[slot] = index[k];
      }
      std::swap(keys, keysOut);
      std::swap(index, indexOut);
    }
    if (index != order->data() + first) std::memcpy(order->data() + first, index, count * sizeof(uint32_t));
  };
  threads->parallelFor(kBuckets + 1, [&](size_t first, size_t last, int) {
    for (size_t b = first; b < last; ++b) sortBucket(b);
  });
}

}  // namespace cellproj
