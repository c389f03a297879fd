// What the cellproj commands share on their command lines and in their
// reports.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace cellproj {

// An integer option's value in [low, high]; InputError (exit 2) naming the
// option otherwise.
inline long parseIntOption(const std::string& command, const std::string& option, const std::string& text,
                           long low, long high) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < low || n > high)
    throw InputError(command, "command line", concat(option, " needs ", low, " to ", high));
  return n;
}

inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace cellproj
