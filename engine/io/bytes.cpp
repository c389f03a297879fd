#include "engine/io/bytes.h"

#include <cerrno>
#include <cstdio>

namespace cellproj {

std::vector<uint8_t> readFileBytes(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) throw InputError(path, "", concat("cannot open: ", std::strerror(errno)));
  std::vector<uint8_t> bytes;
  uint8_t buffer[1 << 16];
  size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, file)) > 0) bytes.insert(bytes.end(), buffer, buffer + got);
  const bool failed = std::ferror(file);
  std::fclose(file);
  if (failed) throw InputError(path, "", "read error");
  return bytes;
}

}  // namespace cellproj
