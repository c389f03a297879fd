// FNV-1a, 64 bits: a stable hash of bytes (the same on every machine and
// run, unlike std::hash), for cache keys. Not for adversarial input.
#pragma once

#include <cstdint>
#include <string_view>

namespace cellproj {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;

// `seed`: the hash so far, to continue it over more bytes.
constexpr uint64_t fnv1a64(std::string_view bytes, uint64_t seed = kFnvOffset) {
  uint64_t hash = seed;
  for (char c : bytes) {
    hash ^= uint8_t(c);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

}  // namespace cellproj
