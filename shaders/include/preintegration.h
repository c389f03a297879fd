// color = preintegrated (DESIGN.md §3): the integral of a segment looked up
// in a table over (s front, s back, length), after Röttger, Kraus and Ertl
// (2000) with a logarithmic length axis (Kraus: short segments are most of
// a frame and need the finest steps). Shared by the table's builder
// (shaders/preintegrate.comp, one invocation per entry, and its C++ twin)
// and the fragment stage's lookup (fragment_color.h).
//
// Each entry is integrateTransfer (transfer_eval.h, pixel-exact's integral)
// at a grid point: premultiplied rgb and alpha. The lookup interpolates the 8
// entries around (sf, sb, l) linearly; the error is the table's only one
// (stated and measured in tests/render: the resolution below).
//
// Axes: s over [sLow, sHigh], the range of the data's scalars (not the
// transfer function's: a segment's integral depends on where along it the
// scalar crosses each breakpoint, so an end beyond the last breakpoint
// cannot be clamped to it); length u = log(1 + l / l0) / log(1 + lMax / l0) in [0, 1], with lMax the
// longest segment a cell can hold (the largest cell's bounding-box
// diagonal, world units) and l0 = lMax / 1024. Longer segments (none inside
// one cell) are clamped to lMax.
//
// The entries are read through an accessor, preintegratedEntry(index)
// (GLSL: the shader defines it over its buffer before including this file;
// C++: the thread-local currentPreintegration, set by PreintegrationScope).
#ifndef CELLPROJ_PREINTEGRATION_H
#define CELLPROJ_PREINTEGRATION_H

#include "glsl_cpp.h"
#include "transfer_eval.h"

CELLPROJ_SHARED_BEGIN

// Table resolution: s front x s back x length (8 MB). The length axis has
// the most steps: it was the largest error (32 steps: 4.5e-4 mean on the
// blunt-fin grid, whose largest cell is far larger than its typical one;
// 128: 5.0e-5).
const int kPreintegratedScalars = 64;
const int kPreintegratedLengths = 128;
const int kPreintegratedEntries = kPreintegratedScalars * kPreintegratedScalars * kPreintegratedLengths;

// The table's axes (std430 and std140 alike, 16 bytes): sLow, sHigh, lMax, l0.
struct PreintegrationAxes {
  vec4 range;
};

CELLPROJ_FN PreintegrationAxes preintegrationAxes(float sLow, float sHigh, float lMax) {
  PreintegrationAxes axes;
  float high = sHigh > sLow ? sHigh : sLow + 1.0f;
  float longest = lMax > 0.0f ? lMax : 1.0f;
  axes.range = vec4(sLow, high, longest, longest / 1024.0f);
  return axes;
}

// Entry index of grid point (front, back, length).
CELLPROJ_FN int preintegratedIndex(int front, int back, int lengthStep) {
  return (lengthStep * kPreintegratedScalars + back) * kPreintegratedScalars + front;
}

CELLPROJ_FN float preintegratedScalar(PreintegrationAxes axes, int step) {
  return axes.range.x + (axes.range.y - axes.range.x) * (float(step) / float(kPreintegratedScalars - 1));
}

CELLPROJ_FN float preintegratedLength(PreintegrationAxes axes, int step) {
  float u = float(step) / float(kPreintegratedLengths - 1);
  float l0 = axes.range.w;
  return l0 * (exp(u * log(1.0f + axes.range.z / l0)) - 1.0f);
}

// The entry at `index`: rgb premultiplied, a = opacity.
CELLPROJ_FN vec4 preintegrateEntry(PreintegrationAxes axes, int index) {
  int front = index % kPreintegratedScalars;
  int back = (index / kPreintegratedScalars) % kPreintegratedScalars;
  int lengthStep = index / (kPreintegratedScalars * kPreintegratedScalars);
  SegmentOptics optics = integrateTransfer(preintegratedScalar(axes, front), preintegratedScalar(axes, back),
                                           preintegratedLength(axes, lengthStep));
  return vec4(optics.rgb, optics.alpha);
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
#include <vector>
namespace cellproj::glsl {
inline thread_local const std::vector<vec4>* currentPreintegration = nullptr;
inline vec4 preintegratedEntry(int index) { return (*currentPreintegration)[size_t(index)]; }
struct PreintegrationScope {
  explicit PreintegrationScope(const std::vector<vec4>& table) : previous(currentPreintegration) {
    currentPreintegration = &table;
  }
  ~PreintegrationScope() { currentPreintegration = previous; }
  const std::vector<vec4>* previous;
};
// The whole table on the CPU (the twin; the GPU builds its own with
// preintegrate.comp from the same code).
inline std::vector<vec4> preintegrationTable(const TransferTable& transfer, PreintegrationAxes axes) {
  TransferScope scope(transfer);
  std::vector<vec4> table(static_cast<size_t>(kPreintegratedEntries));
  for (int index = 0; index < kPreintegratedEntries; ++index) table[size_t(index)] = preintegrateEntry(axes, index);
  return table;
}
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// The segment's integral from the table: linear in each axis between the
// 8 entries around it.
CELLPROJ_FN vec4 lookupPreintegrated(PreintegrationAxes axes, float sFront, float sBack, float segmentLength) {
  float scale = float(kPreintegratedScalars - 1) / (axes.range.y - axes.range.x);
  float x = clamp((sFront - axes.range.x) * scale, 0.0f, float(kPreintegratedScalars - 1));
  float y = clamp((sBack - axes.range.x) * scale, 0.0f, float(kPreintegratedScalars - 1));
  float l0 = axes.range.w;
  float u = log(1.0f + max(segmentLength, 0.0f) / l0) / log(1.0f + axes.range.z / l0);
  float z = clamp(u, 0.0f, 1.0f) * float(kPreintegratedLengths - 1);
  int x0 = min(int(floor(x)), kPreintegratedScalars - 2);
  int y0 = min(int(floor(y)), kPreintegratedScalars - 2);
  int z0 = min(int(floor(z)), kPreintegratedLengths - 2);
  float fx = x - float(x0);
  float fy = y - float(y0);
  float fz = z - float(z0);
  vec4 nearSlice = mix(mix(preintegratedEntry(preintegratedIndex(x0, y0, z0)),
                      preintegratedEntry(preintegratedIndex(x0 + 1, y0, z0)), fx),
                  mix(preintegratedEntry(preintegratedIndex(x0, y0 + 1, z0)),
                      preintegratedEntry(preintegratedIndex(x0 + 1, y0 + 1, z0)), fx),
                  fy);
  vec4 farSlice = mix(mix(preintegratedEntry(preintegratedIndex(x0, y0, z0 + 1)),
                     preintegratedEntry(preintegratedIndex(x0 + 1, y0, z0 + 1)), fx),
                 mix(preintegratedEntry(preintegratedIndex(x0, y0 + 1, z0 + 1)),
                     preintegratedEntry(preintegratedIndex(x0 + 1, y0 + 1, z0 + 1)), fx),
                 fy);
  return mix(nearSlice, farSlice, fz);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_PREINTEGRATION_H
