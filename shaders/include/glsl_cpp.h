// The bridge that lets a header of shaders/include/ be both GLSL 450 and
// C++ (DESIGN.md §4: the math that runs on the GPU is written once).
//
// A shared header includes this file first, then wraps its body in
// CELLPROJ_SHARED_BEGIN / CELLPROJ_SHARED_END and marks each function
// CELLPROJ_FN. In GLSL those macros are empty. In C++ the body lands in
// namespace cellproj::glsl, where the GLSL vocabulary (vec3, exp, max, ...)
// names GLM's float types and functions, and CELLPROJ_FN is `inline` so that
// every translation unit may include the header.
//
// Rules for the shared part (both languages must accept it): no references,
// no `out`/`inout` parameters, structs returned by value and built field by
// field, no recursion, no templates, no overloading on argument type alone,
// float literals with an `f` suffix (C++ would otherwise compute in double
// what the GPU computes in float), and no GLSL built-in names (length,
// sample, ...) as variable names.
#ifndef CELLPROJ_GLSL_CPP_H
#define CELLPROJ_GLSL_CPP_H

#ifdef __cplusplus

#include <glm/glm.hpp>

namespace cellproj::glsl {

using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using ivec2 = glm::ivec2;
using ivec3 = glm::ivec3;
using ivec4 = glm::ivec4;
using uvec2 = glm::uvec2;
using uvec3 = glm::uvec3;
using uvec4 = glm::uvec4;
using mat3 = glm::mat3;
using mat4 = glm::mat4;
using uint = unsigned int;

using glm::abs;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::exp;
using glm::floatBitsToUint;
using glm::floor;
using glm::isinf;
using glm::isnan;
using glm::length;
using glm::log;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::sqrt;
using glm::uintBitsToFloat;
inline int bitCount(uint value) { return __builtin_popcount(value); }
inline int findLSB(uint value) { return value == 0u ? -1 : __builtin_ctz(value); }

}  // namespace cellproj::glsl

#define CELLPROJ_SHARED_BEGIN namespace cellproj::glsl {
#define CELLPROJ_SHARED_END }
#define CELLPROJ_FN inline
// GLSL's `precise` (no fused multiply-add); the C++ build fuses none
// (-ffp-contract=off, CMakeLists.txt).
#define CELLPROJ_PRECISE

#else  // GLSL

#define CELLPROJ_SHARED_BEGIN
#define CELLPROJ_SHARED_END
#define CELLPROJ_FN
#define CELLPROJ_PRECISE precise

#endif

#endif  // CELLPROJ_GLSL_CPP_H
