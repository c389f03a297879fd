// Small math vocabulary shared by the engine. World coordinates are double
// (glm::dvec3); only camera-relative values become float on their way to
// the GPU (DESIGN.md §2 step 4).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace cellproj {

using Vec3 = glm::dvec3;

// Six times the signed volume of tetrahedron (a, b, c, d): positive when
// d lies on the side of triangle (a, b, c) that its right-handed normal
// (b - a) x (c - a) points to. Floating point; exact predicates are in
// engine/geom.
inline double tetVolume6(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return glm::dot(glm::cross(b - a, c - a), d - a);
}

// The median (the mean of the middle two for an even count; 0 for none),
// in O(n): frame times in bench, sweep and the frame report, quad warps in
// the geometry checks.
inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(middle), values.end());
  const double upper = values[middle];
  if (values.size() % 2) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + std::ptrdiff_t(middle));
  return 0.5 * (lower + upper);
}

// The smallest and largest finite values (NaN scalars mark the cells the
// scene loader leaves out); low > high when there are none.
struct FiniteRange {
  double low = std::numeric_limits<double>::infinity(), high = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(low <= high); }
};
inline FiniteRange finiteRange(std::span<const double> values) {
  FiniteRange range;
  for (double v : values)
    if (std::isfinite(v)) range.low = std::min(range.low, v), range.high = std::max(range.high, v);
  return range;
}

}  // namespace cellproj
