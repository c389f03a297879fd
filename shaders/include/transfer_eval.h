// The transfer function evaluated in float, and the colour of a thick
// vertex for each colour method of DESIGN.md §3, shared by the compute
// shader and its C++ twin. The double original is engine/optics
// (transfer_function.h, segment_integral.h); this follows it: piecewise
// linear in s, clamped to the end values outside the breakpoints, segments
// split at every breakpoint the scalar crosses and composited front to back.
//
// The table is read through three accessors, so that no function copies it
// (a 656-byte struct passed by value is reloaded from the buffer at every
// call on lavapipe): transferCount(), transferNode(i) (r, g, b, tau) and
// transferScalar(i). GLSL: the shader defines them, after including
// transfer_table.h and declaring its buffer, before including this file.
// C++: they read the thread-local currentTransfer, which the overloads
// taking a TransferTable at the end set.
#ifndef CELLPROJ_TRANSFER_EVAL_H
#define CELLPROJ_TRANSFER_EVAL_H

#include "glsl_cpp.h"
#include "optics_piece.h"
#include "transfer_table.h"

#ifdef __cplusplus
namespace cellproj::glsl {
inline thread_local const TransferTable* currentTransfer = nullptr;
inline int transferCount() { return currentTransfer->count.x; }
inline vec4 transferNode(int node) { return currentTransfer->nodes[node]; }
inline float transferScalar(int node) { return currentTransfer->scalars[node / 4][node % 4]; }
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// (r, g, b, tau) at s.
CELLPROJ_FN vec4 evaluateTransfer(float s) {
  int count = transferCount();
  if (!(s > transferScalar(0))) return transferNode(0);
  for (int node = 1; node < kMaxTransferNodes; ++node) {
    if (node >= count) break;
    float s1 = transferScalar(node);
    if (s < s1) {
      float s0 = transferScalar(node - 1);
      float w = s1 > s0 ? (s - s0) / (s1 - s0) : 1.0f;
      return mix(transferNode(node - 1), transferNode(node), w);
    }
  }
  return transferNode(count - 1);
}

// The transfer function at s, from the node interval that holds it: above
// = the number of nodes whose scalar is <= s (0 .. count), as
// evaluateTransfer finds it.
CELLPROJ_FN vec4 transferInInterval(float s, int above, int count) {
  if (above <= 0) return transferNode(0);
  if (above >= count) return transferNode(count - 1);
  float s0 = transferScalar(above - 1);
  float s1 = transferScalar(above);
  float w = s1 > s0 ? (s - s0) / (s1 - s0) : 1.0f;
  return mix(transferNode(above - 1), transferNode(above), w);
}

// The segment of `segmentLength` world units along which s runs linearly
// from sFront to sBack: split at every breakpoint strictly between them,
// each piece integrated in quadrature steps (pieceStep, optics_piece.h) and
// composited front to back, until the light left is below kPieceOpaque. One
// pass over the nodes finds the breakpoints between the ends (the scalars
// are sorted); then one loop takes a step per iteration, within the
// current piece or into the next, so that a SIMD device runs as many
// iterations as its busiest lane needs steps, not as many pieces times as
// many steps (the pixel-exact fragment stage runs this per pixel). At a
// repeated scalar (a jump in the transfer function) the piece arriving
// takes the value on its own side and the next one starts from the other.
// The transmittance is that of the steps taken (below kPieceOpaque where
// they stopped early).
CELLPROJ_FN SegmentOptics integrateTransfer(float sFront, float sBack, float segmentLength) {
  SegmentOptics total = transparentSegment();
  if (!(segmentLength > 0.0f)) return total;
  int count = transferCount();
  float low = min(sFront, sBack);
  float high = max(sFront, sBack);
  int atOrBelowLow = 0;   // nodes with scalar <= low: the first node strictly above low
  int belowHigh = 0;      // nodes with scalar < high: one past the last strictly below high
  int atOrBelowHigh = 0;  // nodes with scalar <= high
  for (int node = 0; node < kMaxTransferNodes; ++node) {
    if (node >= count) break;
    float b = transferScalar(node);
    atOrBelowLow += b <= low ? 1 : 0;
    belowHigh += b < high ? 1 : 0;
    atOrBelowHigh += b <= high ? 1 : 0;
  }
  bool rising = sBack >= sFront;
  vec4 atLow = transferInInterval(low, atOrBelowLow, count);
  vec4 atHigh = transferInInterval(high, atOrBelowHigh, count);
  float span = sBack - sFront;
  int between = belowHigh - atOrBelowLow;  // breakpoints strictly inside (low, high)
  vec4 atBack = rising ? atHigh : atLow;
  // The current piece, from the front or the last breakpoint passed to
  // the next breakpoint or the back (u: the fraction of the segment from
  // its front); `piece` counts the breakpoints passed.
  int piece = 0;
  vec4 v0 = rising ? atLow : atHigh;
  float u1 = 1.0f;
  vec4 v1 = atBack;
  if (between > 0) {
    int node = rising ? atOrBelowLow : belowHigh - 1;
    u1 = clamp((transferScalar(node) - sFront) / span, 0.0f, 1.0f);
    v1 = transferNode(node);
  }
  LinearStretch stretch = linearStretch(v0, v1, 0.0f, u1);
  float u = 0.0f;
  // A loop that leaves at the end of its body: on a SIMD device (lavapipe)
  // a loop whose exit is tested first runs its body once more, for no lane.
  for (int k = 0; k < kMaxPieceSteps + kMaxTransferNodes; ++k) {
    PieceStep step = pieceStep(stretch, segmentLength, u, false);
    total = compositeFrontToBack(total, step.optics);
    u = step.end;
    if (!(u < stretch.to)) {
      // Into the next piece, which ends at the next breakpoint or at the
      // segment's back.
      piece += 1;
      float u0 = stretch.to;
      v0 = v1;
      u1 = 1.0f;
      v1 = atBack;
      if (piece < between) {
        int node = rising ? atOrBelowLow + piece : belowHigh - 1 - piece;
        u1 = clamp((transferScalar(node) - sFront) / span, u0, 1.0f);
        v1 = transferNode(node);
      }
      stretch = linearStretch(v0, v1, u0, u1);
    }
    if (piece > between || total.transmittance < kPieceOpaque) break;
  }
  return total;
}

// The colour attribute of a vertex whose ray runs through the cell from
// sFront to sBack over `thickness` world units: rgb not premultiplied; a =
// opacity (average) or mean tau (the others).
CELLPROJ_FN vec4 vertexColor(int method, float sFront, float sBack, float thickness) {
  vec4 front = evaluateTransfer(sFront);
  vec4 back = evaluateTransfer(sBack);
  vec3 meanColor = 0.5f * (vec3(front) + vec3(back));
  float meanTau = 0.5f * (front.w + back.w);
  if (method == kColorAverage) return vec4(meanColor, 1.0f - exp(-meanTau * thickness));
  if (method == kColorThickExact && thickness > 0.0f) {
    SegmentOptics exact = integrateTransfer(sFront, sBack, thickness);
    if (exact.alpha > 1e-6f) return vec4(exact.rgb / exact.alpha, meanTau);
  }
  return vec4(meanColor, meanTau);
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
namespace cellproj::glsl {
// The same with an explicit table (C++ callers: the twin and tests).
struct TransferScope {
  explicit TransferScope(const TransferTable& table) : previous(currentTransfer) { currentTransfer = &table; }
  ~TransferScope() { currentTransfer = previous; }
  const TransferTable* previous;
};
inline vec4 evaluateTransfer(const TransferTable& table, float s) {
  TransferScope scope(table);
  return evaluateTransfer(s);
}
inline SegmentOptics integrateTransfer(const TransferTable& table, float sFront, float sBack, float segmentLength) {
  TransferScope scope(table);
  return integrateTransfer(sFront, sBack, segmentLength);
}
inline vec4 vertexColor(const TransferTable& table, int method, float sFront, float sBack, float thickness) {
  TransferScope scope(table);
  return vertexColor(method, sFront, sBack, thickness);
}
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_TRANSFER_EVAL_H
