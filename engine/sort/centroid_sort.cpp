#include "engine/sort/centroid_sort.h"

#include <cmath>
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

void CentroidSorter::sortBackToFront(std::span<const float> depths, std::vector<uint32_t>* order) {
  const size_t n = depths.size();
  keys_.resize(n);
  keysScratch_.resize(n);
  indexScratch_.resize(n);
  order->resize(n);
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

}  // namespace cellproj
