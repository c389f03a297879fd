// What the per-pixel colour methods' walk (cell_walk.h) knows of a
// triangle's cell (WalkInputs), gathered once per vertex (walk_gather.h,
// blend.vert) and handed to the fragments as flat attributes; shared with
// the CPU twin. C++: the accessors walk_gather.h and cell_walk.h read
// through (walkRecord, walkPoint, splitWord) read the thread-local
// currentCellWalk, set by CellWalkScope.
#ifndef CELLPROJ_WALK_INPUTS_H
#define CELLPROJ_WALK_INPUTS_H

#include "cell_projection.h"
#include "glsl_cpp.h"
#include "zoo_faces.h"

#ifdef __cplusplus
#include <span>
#include <stdexcept>
namespace cellproj::glsl {
struct CellWalkSource {
  std::span<const vec4> points;
  std::span<const CellRecord> records;
  std::span<const uint> splitWords;
};
inline thread_local const CellWalkSource* currentCellWalk = nullptr;
inline const CellWalkSource& cellWalkSource() {
  if (!currentCellWalk) throw std::logic_error("walk_inputs.h: a per-pixel walk without its CellWalkScope");
  return *currentCellWalk;
}
inline CellRecord walkRecord(uint record) { return cellWalkSource().records[record]; }
inline vec4 walkPoint(uint index) { return cellWalkSource().points[index]; }
inline uint splitWord(uint index) { return cellWalkSource().splitWords[index]; }
struct CellWalkScope {
  explicit CellWalkScope(const CellWalkSource& source) : previous(currentCellWalk) { currentCellWalk = &source; }
  ~CellWalkScope() { currentCellWalk = previous; }
  CellWalkScope(const CellWalkScope&) = delete;
  CellWalkScope& operator=(const CellWalkScope&) = delete;
  const CellWalkSource* previous;
};
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// A cell's camera-space points (w: scalar), gathered once per vertex: in
// named fields picked by a select chain, not an indexed array (which
// lavapipe keeps in memory).
struct CellPoints {
  vec4 q0, q1, q2, q3, q4, q5, q6, q7;
};

CELLPROJ_FN vec4 cellPoint(CellPoints c, uint local) {
  vec4 low = local < 2u ? (local == 0u ? c.q0 : c.q1) : (local == 2u ? c.q2 : c.q3);
  vec4 high = local < 6u ? (local == 4u ? c.q4 : c.q5) : (local == 6u ? c.q6 : c.q7);
  return local < 4u ? low : high;
}

// The cell's local vertex's ndc (its camera-space point projected as the
// projection shaders project it, bit for bit).
CELLPROJ_FN vec2 cornerNdc(ProjectionParams params, CellPoints points, uint local) {
  return projectToNdc(params, vec3(cellPoint(points, local)));
}

// A tetrahedron as its barycentric planes, relative to its vertex 0:
// lambda_l(p) = dot(gradient_l, p - p0) + (l == 0 ? 1 : 0) is vertex l's
// barycentric coordinate (>= 0 inside); the scalar is s0 + dot(scalar,
// p - p0); range its corners' lowest and highest scalar. A flat
// tetrahedron's planes leave every ray outside. Camera space. Relative to
// a vertex, so that the scalar at the entry point comes from a short
// vector, not from the plane extrapolated to the eye.
struct TetraPlanes {
  vec3 gradient0, gradient1, gradient2, gradient3;
  vec3 scalar;
  vec4 origin;  // p0, and its scalar s0
  vec2 range;
  bool isFlat;
};

// Vertex pl's barycentric gradient, (a, b, c) the face opposite it; 0
// where the tetrahedron is flat.
CELLPROJ_FN vec3 barycentricGradient(vec3 pl, vec3 a, vec3 b, vec3 c) {
  vec3 n = cross(b - a, c - a);
  float h = dot(n, pl - a);
  return h == 0.0f ? vec3(0.0f) : n / h;
}

CELLPROJ_FN TetraPlanes tetraPlanes(vec4 q0, vec4 q1, vec4 q2, vec4 q3) {
  vec3 p0 = vec3(q0), p1 = vec3(q1), p2 = vec3(q2), p3 = vec3(q3);
  TetraPlanes t;
  t.gradient0 = barycentricGradient(p0, p1, p2, p3);
  t.gradient1 = barycentricGradient(p1, p0, p2, p3);
  t.gradient2 = barycentricGradient(p2, p0, p1, p3);
  t.gradient3 = barycentricGradient(p3, p0, p1, p2);
  // A gradient is 0 only where its vertex's height is (a flat tetrahedron).
  vec3 zero = vec3(0.0f);
  t.isFlat = t.gradient0 == zero || t.gradient1 == zero || t.gradient2 == zero || t.gradient3 == zero;
  // The scalar's gradient from the differences to vertex 0 (the
  // gradients sum to 0).
  t.scalar = (q1.w - q0.w) * t.gradient1 + (q2.w - q0.w) * t.gradient2 + (q3.w - q0.w) * t.gradient3;
  t.origin = q0;
  t.range = vec2(min(min(q0.w, q1.w), min(q2.w, q3.w)), max(max(q0.w, q1.w), max(q2.w, q3.w)));
  return t;
}

// The tetrahedron's span of the ray origin + t * direction: (tIn, sIn,
// tOut, sOut) with tIn >= 0, empty where tIn >= tOut. The scalar is
// clamped to the corners' range against a nearly flat tetrahedron's
// rounding.
CELLPROJ_FN vec4 planesSpan(TetraPlanes t, vec3 origin, vec3 direction) {
  float tIn = 0.0f;
  float tOut = 3.0e38f;
  bool empty = t.isFlat;
  vec3 fromVertex = origin - vec3(t.origin);
  for (int l = 0; l < 4; ++l) {
    vec3 gradient = l == 0 ? t.gradient0 : l == 1 ? t.gradient1 : l == 2 ? t.gradient2 : t.gradient3;
    // lambda_l along the ray: at + t * slope.
    float at = dot(gradient, fromVertex) + (l == 0 ? 1.0f : 0.0f);
    float slope = dot(gradient, direction);
    if (slope > 0.0f) tIn = max(tIn, -at / slope);
    if (slope < 0.0f) tOut = min(tOut, -at / slope);
    if (slope == 0.0f && at < 0.0f) empty = true;
  }
  if (empty || !(tIn < tOut)) return vec4(0.0f);
  float sIn = t.origin.w + dot(t.scalar, fromVertex + tIn * direction);
  float sOut = t.origin.w + dot(t.scalar, fromVertex + tOut * direction);
  return vec4(tIn, clamp(sIn, t.range.x, t.range.y), tOut, clamp(sOut, t.range.x, t.range.y));
}

// A tetrahedra-only frame's WalkInputs carry the tetrahedron's planes in
// place of its points (walkInputs), so that a fragment computes no plane:
// q0-q3 the gradients (w: 1 where flat), q4 the scalar's, q5 vertex 0 and
// its scalar, q6.xy the range.
CELLPROJ_FN CellPoints packTetraPlanes(TetraPlanes t) {
  CellPoints c;
  c.q0 = vec4(t.gradient0, t.isFlat ? 1.0f : 0.0f);
  c.q1 = vec4(t.gradient1, 0.0f);
  c.q2 = vec4(t.gradient2, 0.0f);
  c.q3 = vec4(t.gradient3, 0.0f);
  c.q4 = vec4(t.scalar, 0.0f);
  c.q5 = t.origin;
  c.q6 = vec4(t.range, 0.0f, 0.0f);
  c.q7 = vec4(0.0f);
  return c;
}

CELLPROJ_FN TetraPlanes unpackTetraPlanes(CellPoints c) {
  TetraPlanes t;
  t.gradient0 = vec3(c.q0);
  t.gradient1 = vec3(c.q1);
  t.gradient2 = vec3(c.q2);
  t.gradient3 = vec3(c.q3);
  t.isFlat = c.q0.w != 0.0f;
  t.scalar = vec3(c.q4);
  t.origin = c.q5;
  t.range = vec2(c.q6);
  return t;
}

// What a per-pixel fragment knows of its cell: the record's info, its
// camera-space points (w: scalar; in a tetrahedra-only frame its planes,
// packTetraPlanes), and the face its triangle lies in
// (faceCornerWord; kNoFace: the whole cell) with that face's projected
// corners (ndc: p0 p1 in corners01, p2 p3 in corners23, p3 = p0 for a
// triangle) and orientation. The vertex stage gathers it (walkInputs) and
// hands it on as flat attributes, so that a fragment reads no buffer for
// it and projects nothing (lavapipe makes a buffer read one load per lane:
// measured on the default shell, tets, raster 380 -> 340 ms).
struct WalkInputs {
  uvec4 info;
  uint face;
  float orientation;
  vec4 corners01;
  vec4 corners23;
  CellPoints points;
};

// What the methods that do not walk pass: no cell, the whole of it.
CELLPROJ_FN WalkInputs noWalkInputs() {
  WalkInputs inputs;
  inputs.info = uvec4(0u);
  inputs.face = kNoFace;
  inputs.orientation = 0.0f;
  inputs.corners01 = vec4(0.0f);
  inputs.corners23 = vec4(0.0f);
  vec4 zero = vec4(0.0f);
  inputs.points.q0 = zero;
  inputs.points.q1 = zero;
  inputs.points.q2 = zero;
  inputs.points.q3 = zero;
  inputs.points.q4 = zero;
  inputs.points.q5 = zero;
  inputs.points.q6 = zero;
  inputs.points.q7 = zero;
  return inputs;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_WALK_INPUTS_H
