// The transfer function on the GPU (float) and the colour of a thick vertex
// for each colour method of DESIGN.md §3, shared by the compute shader and
// its C++ twin. The double original is engine/optics (transfer_function.h,
// segment_integral.h); this follows it: piecewise linear in s, clamped to
// the end values outside the breakpoints, segments split at every
// breakpoint the scalar crosses and composited front to back.
#ifndef CELLPROJ_TRANSFER_TABLE_H
#define CELLPROJ_TRANSFER_TABLE_H

#include "glsl_cpp.h"
#include "optics_piece.h"

CELLPROJ_SHARED_BEGIN

const int kMaxTransferNodes = 32;

// std140 and std430 alike (vec4 arrays): 32 * 16 + 8 * 16 + 16 = 656 bytes.
struct TransferTable {
  vec4 nodes[kMaxTransferNodes];        // r, g, b (not premultiplied), tau (per world unit)
  vec4 scalars[kMaxTransferNodes / 4];  // s of node i in scalars[i / 4][i % 4], non-decreasing
  ivec4 count;                          // x: number of nodes (1 .. kMaxTransferNodes)
};

CELLPROJ_FN float transferScalar(TransferTable table, int node) { return table.scalars[node / 4][node % 4]; }

// (r, g, b, tau) at s.
CELLPROJ_FN vec4 evaluateTransfer(TransferTable table, float s) {
  int count = table.count.x;
  if (!(s > transferScalar(table, 0))) return table.nodes[0];
  for (int node = 1; node < kMaxTransferNodes; ++node) {
    if (node >= count) break;
    float s1 = transferScalar(table, node);
    if (s < s1) {
      float s0 = transferScalar(table, node - 1);
      float w = s1 > s0 ? (s - s0) / (s1 - s0) : 1.0f;
      return mix(table.nodes[node - 1], table.nodes[node], w);
    }
  }
  return table.nodes[count - 1];
}

// The segment of `segmentLength` world units along which s runs linearly
// from sFront to sBack: split at every breakpoint strictly between them.
CELLPROJ_FN SegmentOptics integrateTransfer(TransferTable table, float sFront, float sBack, float segmentLength) {
  SegmentOptics total = transparentSegment();
  if (!(segmentLength > 0.0f)) return total;
  int count = table.count.x;
  bool rising = sBack >= sFront;
  float span = sBack - sFront;
  float previousS = sFront;
  vec4 previous = evaluateTransfer(table, sFront);
  for (int step = 0; step <= kMaxTransferNodes; ++step) {
    if (step > count) break;
    // The next breakpoint along the segment, or its end.
    float nextS = sBack;
    if (step < count) {
      int node = rising ? step : count - 1 - step;
      float b = transferScalar(table, node);
      bool between = rising ? (b > previousS && b < sBack) : (b < previousS && b > sBack);
      if (!between) continue;
      nextS = b;
    }
    vec4 next = evaluateTransfer(table, nextS);
    float fraction = abs(span) > 0.0f ? (nextS - previousS) / span : 1.0f;
    SegmentOptics piece = integrateLinearPiece(previous.w, next.w, vec3(previous), vec3(next), fraction * segmentLength);
    total = compositeFrontToBack(total, piece);
    previousS = nextS;
    previous = next;
    if (step >= count) break;
  }
  return total;
}

// Colour methods (DESIGN.md §3).
const int kColorAverage = 0;     // Shirley–Tuchman: mean colour, 1 - exp(-mean tau l) at the vertex
const int kColorPixelExp = 1;    // mean colour at the vertex; opacity per pixel from mean tau and l
const int kColorThickExact = 2;  // exact integral's colour / its opacity at the vertex; opacity as pixel-exp

// The colour attribute of a vertex whose ray runs through the cell from
// sFront to sBack over `thickness` world units: rgb not premultiplied; a =
// opacity (average) or mean tau (the others).
CELLPROJ_FN vec4 vertexColor(TransferTable table, int method, float sFront, float sBack, float thickness) {
  vec4 front = evaluateTransfer(table, sFront);
  vec4 back = evaluateTransfer(table, sBack);
  vec3 meanColor = 0.5f * (vec3(front) + vec3(back));
  float meanTau = 0.5f * (front.w + back.w);
  if (method == kColorAverage) return vec4(meanColor, 1.0f - exp(-meanTau * thickness));
  if (method == kColorThickExact && thickness > 0.0f) {
    SegmentOptics exact = integrateTransfer(table, sFront, sBack, thickness);
    if (exact.alpha > 1e-6f) return vec4(exact.rgb / exact.alpha, meanTau);
  }
  return vec4(meanColor, meanTau);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_TRANSFER_TABLE_H
