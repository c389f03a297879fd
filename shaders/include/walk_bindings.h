// walk_cells.comp's buffers (GpuRenderer binds them by these numbers).
#ifndef CELLPROJ_WALK_BINDINGS_H
#define CELLPROJ_WALK_BINDINGS_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

const int kWalkPoints = 0;   // the frame's camera-space points (w: scalar)
const int kWalkRecords = 1;  // the frame's cell records
const int kWalkDrawn = 2;    // the drawn order (record per drawn cell)
const int kWalkSplits = 3;   // the zoo's split table (splitTableWords)
const int kWalkOffsets = 4;  // per drawn cell: where its entry begins, in vec4s
const int kWalkEntries = 5;  // the entries (walk_cells.comp), which walk.vert reads
const int kWalkBindingCount = 6;
// An entry, from its first vec4 `at`: at, the reference; at + 1, (the
// tetrahedron count's bits, 0, 0, 0); then tetrahedron t's RayTetra
// (lambda0, lambda1, lambda2, scalars) from walkEntryTetra(at, t).
CELLPROJ_FN uint walkEntryTetra(uint at, uint t) { return at + 2u + 4u * t; }
// An entry's size in vec4s for a cell of `vertexCount` vertices: room for
// its type's largest split.
CELLPROJ_FN uint walkEntryVec4s(uint vertexCount) {
  uint tetras = vertexCount == 4u ? 1u : vertexCount == 5u ? 2u : vertexCount == 6u ? 3u : 6u;
  return walkEntryTetra(0u, tetras);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_WALK_BINDINGS_H
