// Errors of cellproj (STYLE.md "three tiers"):
//  - InputError: the user's input (a file, a scene, a command line) is wrong.
//    what() is one line "FILE: PLACE: PROBLEM"; the binaries print it and
//    exit with code 2.
//  - std::runtime_error and friends: host failures (out of memory, Vulkan).
//  - CELLPROJ_CHECK: an invariant of the code itself; it prints both sides.
#pragma once

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cellproj {

class InputError : public std::runtime_error {
 public:
  // place: "line 12", "byte 4096", "key render.sort", or "" when the problem
  // concerns the file as a whole.
  InputError(const std::string& file, const std::string& place, const std::string& problem);
  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, place_, problem_;
};

std::string atLine(uint64_t line);
std::string atByte(uint64_t byteOffset);

// Builds a message from streamable parts: concat("bad count ", n).
template <typename... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

[[noreturn]] void checkFailed(const char* expression, const char* file, int line, const std::string& detail);

}  // namespace cellproj

// Invariant of the code (not of the input): aborts with both operands.
#define CELLPROJ_CHECK(cond, ...)                                                           \
  do {                                                                                        \
    if (!(cond)) ::cellproj::checkFailed(#cond, __FILE__, __LINE__, ::cellproj::concat(__VA_ARGS__)); \
  } while (0)
