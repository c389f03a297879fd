// Helpers for tests that write small input files.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace cellproj::testing {

// Writes `contents` to a fresh file in the test temp dir; returns its path.
// The name is prefixed with the running test's name: ctest runs tests in
// parallel processes that share the temp dir.
inline std::string writeTempFile(const std::string& name, const std::string& contents) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string prefix = test ? std::string(test->test_suite_name()) + "." + test->name() + "." : std::string();
  std::string safe = prefix;
  for (char& c : safe)
    if (c == '/') c = '_';
  const std::string path = ::testing::TempDir() + safe + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), std::streamsize(contents.size()));
  return path;
}

// Appends `value` big-endian (VTK legacy BINARY, PLOT3D big-endian).
template <typename T>
void appendBigEndian(std::string* out, T value) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  for (size_t k = 0; k < sizeof(T); ++k) out->push_back(char(raw[sizeof(T) - 1 - k]));
}

inline std::string dataPath(const std::string& relative) { return std::string(CELLPROJ_DATA_DIR) + "/" + relative; }

}  // namespace cellproj::testing
