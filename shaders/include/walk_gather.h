// The gathering of WalkInputs (walk_inputs.h): once per vertex in
// blend.vert, and in the CPU twin. Reads the record and the frame's
// camera-space points through walkRecord(record) and walkPoint(index)
// (camera space xyz, w = scalar). GLSL: the shader defines both over its
// buffers before including this file. C++: CellWalkScope.
#ifndef CELLPROJ_WALK_GATHER_H
#define CELLPROJ_WALK_GATHER_H

#include "cell_projection.h"
#include "glsl_cpp.h"
#include "walk_inputs.h"
#include "zoo_faces.h"

CELLPROJ_SHARED_BEGIN

CELLPROJ_FN CellPoints cellPoints(CellRecord cell, bool tetra) {
  CellPoints c;
  c.q0 = walkPoint(cell.pointsLow.x);
  c.q1 = walkPoint(cell.pointsLow.y);
  c.q2 = walkPoint(cell.pointsLow.z);
  c.q3 = walkPoint(cell.pointsLow.w);
  c.q4 = vec4(0.0f);
  c.q5 = vec4(0.0f);
  c.q6 = vec4(0.0f);
  c.q7 = vec4(0.0f);
  if (tetra) return c;
  uint n = cell.info.x;
  c.q4 = walkPoint(cell.pointsHigh.x);
  if (n > 5u) c.q5 = walkPoint(cell.pointsHigh.y);
  if (n > 6u) c.q6 = walkPoint(cell.pointsHigh.z);
  if (n > 7u) c.q7 = walkPoint(cell.pointsHigh.w);
  return c;
}

// The walk's inputs for triangles of `record` in `face` (tetraOnly: the
// frame's cells are all tetrahedra, whose planes it then carries). Every corner is projected as the
// projection shaders project it, bit for bit, in one function, so that two
// faces that share an edge see the same corners.
CELLPROJ_FN WalkInputs walkInputs(ProjectionParams params, bool tetraOnly, uint record, uint face) {
  WalkInputs inputs = noWalkInputs();
  CellRecord cell = walkRecord(record);
  inputs.info = cell.info;
  inputs.face = face;
  CellPoints points = cellPoints(cell, tetraOnly || cell.info.x == 4u);
  inputs.points = tetraOnly ? packTetraPlanes(tetraPlanes(points.q0, points.q1, points.q2, points.q3)) : points;
  if (face == kNoFace) return inputs;
  bool quad = (face >> 24u) != 255u;
  vec2 p0 = cornerNdc(params, points, face & 255u);
  vec2 p1 = cornerNdc(params, points, (face >> 8u) & 255u);
  vec2 p2 = cornerNdc(params, points, (face >> 16u) & 255u);
  vec2 p3 = quad ? cornerNdc(params, points, face >> 24u) : p0;
  inputs.orientation = faceOrientation(p0, p1, p2, p3, quad);
  inputs.corners01 = vec4(p0, p1);
  inputs.corners23 = vec4(p2, p3);
  return inputs;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_WALK_GATHER_H
