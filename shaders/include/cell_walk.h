// The per-pixel colour methods (DESIGN.md §3): the pixel's ray through the
// triangle's cell, walked through the cell's own tetrahedra (a tetrahedron
// is its own; a zoo cell's are the one split of engine/mesh, which the
// `linear` reference and `tets` use), each tetrahedron's segment
// integrated in closed form through every breakpoint (pixel-exact) or
// looked up (preintegrated), front to back. Shared by blend.frag and the
// CPU twin.
//
// Why: the interpolant of the data inside a zoo cell is linear on each of
// its tetrahedra, not along the ray between the cell's entry and exit (the
// paper's §3 model: 1.1e-3 mean off on bluntfin, 6e-4 on the default
// shell, with entry and exit exact), and a warped face is the two
// triangles of its diagonal, not a plane. The walk is both, and needs no
// interpolated attribute (a piece's planes once did it for tetrahedra: the
// walk replaces them, one code path). The cell's front faces
// (cell_overlay.h emitFrontFaces) then only say which pixels it covers.
//
// Each vertex of a triangle carries the index of its cell record and the
// face it lies in (faceCornerWord, zoo_faces.h; RasterVertex.color). The
// vertex stage gathers what the walk needs (walkInputs, walk_gather.h:
// the cell's tetrahedra as seen along the camera's rays, RayTetra), the
// fragment counts the cell only where the pixel lies in that face's
// projection (coverage is conservative: cell_overlay.h emitFrontFaces)
// and reads no buffer.
#ifndef CELLPROJ_CELL_WALK_H
#define CELLPROJ_CELL_WALK_H

#include "cell_projection.h"
#include "glsl_cpp.h"
#include "optics_piece.h"
#include "preintegration.h"
#include "transfer_eval.h"
#include "walk_inputs.h"
#include "zoo_faces.h"

CELLPROJ_SHARED_BEGIN

// A span's optics (method: pixel-exact or preintegrated).
CELLPROJ_FN SegmentOptics spanOptics(int method, PreintegrationAxes axes, vec4 span, float rayLength) {
  float thickness = (span.z - span.x) * rayLength;
  if (!(span.x < span.z)) return transparentSegment();
  if (method == kColorPreintegrated) {
    vec4 looked = lookupPreintegrated(axes, span.y, span.w, thickness);
    SegmentOptics piece;
    piece.rgb = vec3(looked);
    piece.alpha = looked.w;
    piece.transmittance = 1.0f - looked.w;
    return piece;
  }
  return integrateTransfer(span.y, span.w, thickness);
}

// Twice the signed area of (a, b) seen from p: antisymmetric in a and b bit
// for bit (the same two products, subtracted the other way round; `precise`
// keeps the GPU from fusing one of them), so two faces that share an edge
// see a pixel on opposite sides of it, or both on it.
CELLPROJ_FN float edgeSide(vec2 a, vec2 b, vec2 p) {
  CELLPROJ_PRECISE float first = (a.x - p.x) * (b.y - p.y);
  CELLPROJ_PRECISE float second = (a.y - p.y) * (b.x - p.x);
  CELLPROJ_PRECISE float side = first - second;
  return side;
}

// The pixel on edge a -> b of a polygon of `orientation`: it belongs to
// the polygon on the edge's left for one direction of the edge only (the
// two faces of the edge run it both ways).
CELLPROJ_FN bool ownsEdgePixel(vec2 a, vec2 b, float side, float orientation) {
  if (orientation * side != 0.0f) return orientation * side > 0.0f;
  vec2 d = b - a;
  return d.y > 0.0f || (d.y == 0.0f && d.x > 0.0f);
}

// The pixel belongs to the triangle's face (kNoFace: to every triangle):
// it lies in the face's projected polygon, decided in float on the
// undilated corners (emitFrontFaces dilates what is drawn). Front faces
// that meet share corners bit for bit, so they partition the cell's
// projection exactly: each pixel counts each cell once. tetraOnly: every
// face is a triangle.
CELLPROJ_FN bool ownsPixel(WalkInputs inputs, bool tetraOnly, vec2 ndc) {
  if (inputs.face == kNoFace) return true;
  bool quad = !tetraOnly && (inputs.face >> 24u) != 255u;
  vec2 p0 = vec2(inputs.corners01);
  vec2 p1 = vec2(inputs.corners01.z, inputs.corners01.w);
  vec2 p2 = vec2(inputs.corners23);
  vec2 p3 = vec2(inputs.corners23.z, inputs.corners23.w);
  float orientation = inputs.orientation;
  bool inside = ownsEdgePixel(p0, p1, edgeSide(p0, p1, ndc), orientation) &&
                ownsEdgePixel(p1, p2, edgeSide(p1, p2, ndc), orientation);
  if (quad) {
    inside = inside && ownsEdgePixel(p2, p3, edgeSide(p2, p3, ndc), orientation) &&
             ownsEdgePixel(p3, p0, edgeSide(p3, p0, ndc), orientation);
  } else {
    inside = inside && ownsEdgePixel(p2, p0, edgeSide(p2, p0, ndc), orientation);
  }
  return inside;
}

// The nearer span first (an empty span, tIn >= tOut, counts as farthest).
CELLPROJ_FN bool spanBefore(vec4 a, vec4 b) {
  bool aEmpty = !(a.x < a.z);
  bool bEmpty = !(b.x < b.z);
  return !aEmpty && (bEmpty || a.x < b.x);
}

// Premultiplied (rgb, alpha) of the pixel's ray through the cell of
// `inputs` (method: pixel-exact or preintegrated), counted by the fragment
// of the front face the pixel lies in (ownsPixel) and transparent for the
// others. tetraOnly: the
// frame has no other cells (the stage then holds no code for them: lavapipe
// runs every side of a branch its lanes might take). A zoo cell's spans are
// kept in six variables and ordered by a fixed network, not in an indexed
// array (which lavapipe keeps in memory).
CELLPROJ_FN vec4 cellWalkColor(int method, bool tetraOnly, ProjectionParams params, vec2 ndc, WalkInputs inputs,
                               PreintegrationAxes axes) {
  vec4 transparent = vec4(0.0f);
  if (!ownsPixel(inputs, tetraOnly, ndc)) return transparent;
  vec4 reference = inputs.reference;
  float rayLength = length(rayDirection(params, ndc));
  vec4 a = rayTetraSpan(inputs.t0, reference, ndc);
  if (tetraOnly) {
    SegmentOptics one = spanOptics(method, axes, a, rayLength);
    return vec4(one.rgb, one.alpha);
  }
  uint tetCount = inputs.tetraCount;
  vec4 b = transparent, c = transparent, d = transparent, e = transparent, f = transparent;
  if (tetCount > 1u) {
    b = rayTetraSpan(inputs.t1, reference, ndc);
    if (tetCount > 2u) c = rayTetraSpan(inputs.t2, reference, ndc);
    if (tetCount > 3u) d = rayTetraSpan(inputs.t3, reference, ndc);
    if (tetCount > 4u) e = rayTetraSpan(inputs.t4, reference, ndc);
    if (tetCount > 5u) f = rayTetraSpan(inputs.t5, reference, ndc);
    // Front to back: an odd-even transposition network over the six.
    for (int pass = 0; pass < 3; ++pass) {
      vec4 t;
      if (spanBefore(b, a)) { t = a; a = b; b = t; }
      if (spanBefore(d, c)) { t = c; c = d; d = t; }
      if (spanBefore(f, e)) { t = e; e = f; f = t; }
      if (spanBefore(c, b)) { t = b; b = c; c = t; }
      if (spanBefore(e, d)) { t = d; d = e; e = t; }
    }
  }
  // The spans the ray crosses (few: the sorted ones before the first
  // empty), in a loop that leaves at the end of its body (one that tests
  // first runs its body once more, for no lane, on a SIMD device; a
  // do-while here drew wrong colours on lavapipe).
  int crossed = !(b.x < b.z) ? 1 : !(c.x < c.z) ? 2 : !(d.x < d.z) ? 3 : !(e.x < e.z) ? 4 : !(f.x < f.z) ? 5 : 6;
  SegmentOptics sum = transparentSegment();
  for (int k = 0; k < 6; ++k) {
    vec4 next = k == 0 ? a : k == 1 ? b : k == 2 ? c : k == 3 ? d : k == 4 ? e : f;
    sum = compositeFrontToBack(sum, spanOptics(method, axes, next, rayLength));
    if (k + 1 >= crossed) break;
  }
  return vec4(sum.rgb, sum.alpha);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_CELL_WALK_H
