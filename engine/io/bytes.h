// Bounds-checked access to a file held in memory. Every read names the byte
// offset in the InputError it throws when the file is too short.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace cellproj {

// The whole file; InputError when it cannot be opened or read.
std::vector<uint8_t> readFileBytes(const std::string& path);

class ByteCursor {
 public:
  ByteCursor(const std::string& file, const uint8_t* data, size_t size) : file_(file), data_(data), size_(size) {}

  size_t offset() const { return offset_; }
  size_t size() const { return size_; }
  size_t remaining() const { return size_ - offset_; }
  const uint8_t* here() const { return data_ + offset_; }
  const std::string& file() const { return file_; }

  // Throws unless `bytes` more bytes exist; `what` says what was expected.
  void need(uint64_t bytes, const char* what) const {
    if (bytes > remaining())
      throw InputError(file_, atByte(offset_),
                       concat("file ends early: ", what, " needs ", bytes, " bytes, ", remaining(), " left"));
  }
  void seek(size_t offset) {
    if (offset > size_) throw InputError(file_, atByte(offset), "offset past the end of the file");
    offset_ = offset;
  }
  void skip(uint64_t bytes, const char* what) {
    need(bytes, what);
    offset_ += size_t(bytes);
  }
  template <typename T>
  T read(bool bigEndian, const char* what) {
    need(sizeof(T), what);
    T value;
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, data_ + offset_, sizeof(T));
    if (bigEndian != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__))
      for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(raw[k], raw[sizeof(T) - 1 - k]);
    std::memcpy(&value, raw, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }

 private:
  std::string file_;
  const uint8_t* data_;
  size_t size_;
  size_t offset_ = 0;
};

}  // namespace cellproj
