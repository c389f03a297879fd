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

// What a per-pixel fragment knows of its cell: the record's info, its
// camera-space points (w: scalar), and the face its triangle lies in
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
