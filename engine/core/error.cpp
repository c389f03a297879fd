#include "engine/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace cellproj {

namespace {
std::string joinMessage(const std::string& file, const std::string& place, const std::string& problem) {
  std::string message = file;
  if (!place.empty()) message += ": " + place;
  message += ": " + problem;
  return message;
}
}  // namespace

InputError::InputError(const std::string& file, const std::string& place, const std::string& problem)
    : std::runtime_error(joinMessage(file, place, problem)), file_(file), place_(place), problem_(problem) {}

std::string atLine(uint64_t line) { return "line " + std::to_string(line); }
std::string atByte(uint64_t byteOffset) { return "byte " + std::to_string(byteOffset); }

void checkFailed(const char* expression, const char* file, int line, const std::string& detail) {
  std::fprintf(stderr, "cellproj: internal check failed at %s:%d: %s %s\n", file, line, expression, detail.c_str());
  std::abort();
}

}  // namespace cellproj
