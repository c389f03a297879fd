// The gathering of WalkInputs (walk_inputs.h): once per vertex in
// blend.vert, and in the CPU twin. Reads the record, the frame's
// camera-space points and the zoo's split table through walkRecord(record),
// walkPoint(index) (camera space xyz, w = scalar) and splitWord(index)
// (splitTableWords, engine/render/cell_frame.h). GLSL: the shader defines
// them over its buffers before including this file. C++: CellWalkScope.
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

// The cell's local tetrahedron `word` (4 local vertices, a byte each).
CELLPROJ_FN RayTetra cellRayTetra(ProjectionParams params, vec4 reference, CellPoints points, uint word) {
  return rayTetra(params, reference, cellPoint(points, word & 255u), cellPoint(points, (word >> 8u) & 255u),
                  cellPoint(points, (word >> 16u) & 255u), cellPoint(points, word >> 24u));
}

// The walk's inputs that a cell's triangles share (walkInputs without the
// face: its reference and tetrahedra; tetraOnly: the frame's cells are all
// tetrahedra). A zoo cell's tetrahedra are its split's (splitEntry,
// recordDiagonalMask). Made once per cell on the device (walk_cells.comp),
// where once per vertex it was 60 % of the per-pixel raster pass on
// lavapipe (the default shell, problem + pixel-exact: 160 of 270 ms).
CELLPROJ_FN WalkInputs walkCellInputs(ProjectionParams params, bool tetraOnly, uint record) {
  WalkInputs inputs = noWalkInputs();
  CellRecord cell = walkRecord(record);
  bool tetra = tetraOnly || cell.info.x == 4u;
  CellPoints points = cellPoints(cell, tetra);
  inputs.reference = rayReference(params, vec3(points.q0));
  if (tetra) {
    inputs.tetraCount = 1u;
    inputs.t0 = cellRayTetra(params, inputs.reference, points, kWholeTetra);
  } else {
    uint entry = uint(kSplitEntryWords) * splitEntry(cell.info.x, recordDiagonalMask(cell.info));
    uint count = splitWord(entry);
    inputs.tetraCount = count;
    inputs.t0 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 1u));
    if (count > 1u) inputs.t1 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 2u));
    if (count > 2u) inputs.t2 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 3u));
    if (count > 3u) inputs.t3 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 4u));
    if (count > 4u) inputs.t4 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 5u));
    if (count > 5u) inputs.t5 = cellRayTetra(params, inputs.reference, points, splitWord(entry + 6u));
  }
  return inputs;
}

// Completes a cell's inputs (walkCellInputs) for its triangles in `face`:
// the face's corners and orientation. Every corner is projected as the
// projection shaders project it, bit for bit, in one function, so that
// two faces that share an edge see the same corners.
CELLPROJ_FN WalkInputs walkFaceInputs(ProjectionParams params, bool tetraOnly, uint record, uint face,
                                      WalkInputs inputs) {
  inputs.face = face;
  if (face == kNoFace) return inputs;
  CellRecord cell = walkRecord(record);
  CellPoints points = cellPoints(cell, tetraOnly || cell.info.x == 4u);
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

// The walk's inputs for triangles of `record` in `face` (the CPU twin's;
// the device splits them between walk_cells.comp and walk.vert).
CELLPROJ_FN WalkInputs walkInputs(ProjectionParams params, bool tetraOnly, uint record, uint face) {
  return walkFaceInputs(params, tetraOnly, record, face, walkCellInputs(params, tetraOnly, record));
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_WALK_GATHER_H
