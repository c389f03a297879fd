// The per-pixel colour methods' cell part of the walk's inputs
// (walk_gather.h walkCellInputs: the reference and the split's
// tetrahedra as seen along the camera's rays), once per drawn cell, for
// walk.vert to read instead of making it again at each vertex of each of
// the cell's triangles. Cell k's (drawn order) entry begins at
// walkOffsets[k], laid out as walk_bindings.h says (GpuRenderer sizes the
// entries by walkEntryVec4s). Dispatched over a
// class list as the projection shaders are (FrameConstants.listFirst): the
// tetrahedra with kTetraOnly = 1, the other cells with 0, so that a
// tetrahedron's lanes do not run a split's six tetrahedra (lavapipe runs
// every side of a branch its lanes might take: one pipeline for all cost
// the default shell's 114,000 tetrahedra 32 ms).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "walk_bindings.h"
#include "zoo_faces.h"

layout(local_size_x = 64) in;

layout(std430, binding = kWalkPoints) readonly buffer Points { vec4 points[]; };
layout(std430, binding = kWalkRecords) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = kWalkDrawn) readonly buffer Drawn { uint drawn[]; };
layout(std430, binding = kWalkSplits) readonly buffer Splits { uint splitWords[]; };
layout(std430, binding = kWalkOffsets) readonly buffer Offsets { uint walkOffsets[]; };
layout(std430, binding = kWalkEntries) writeonly buffer Entries { vec4 walkEntries[]; };

layout(push_constant) uniform Push { FrameConstants frame; };
layout(constant_id = 0) const int kTetraOnly = 0;

CellRecord walkRecord(uint record) { return cells[record]; }
vec4 walkPoint(uint index) { return points[index]; }
uint splitWord(uint index) { return splitWords[index]; }
#include "walk_gather.h"

void storeTetra(uint at, RayTetra tet) {
  walkEntries[at] = tet.lambda0;
  walkEntries[at + 1u] = tet.lambda1;
  walkEntries[at + 2u] = tet.lambda2;
  walkEntries[at + 3u] = tet.scalars;
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= frame.listCount) return;
  uint cell = drawn[frame.cellCount + frame.listFirst + i];
  WalkInputs walk = walkCellInputs(frameProjection(frame), kTetraOnly != 0, drawn[cell]);
  uint at = walkOffsets[cell];
  walkEntries[at] = walk.reference;
  walkEntries[at + 1u] = vec4(uintBitsToFloat(walk.tetraCount), 0.0, 0.0, 0.0);
  uint count = walk.tetraCount;
  storeTetra(walkEntryTetra(at, 0u), walk.t0);
  if (count > 1u) storeTetra(walkEntryTetra(at, 1u), walk.t1);
  if (count > 2u) storeTetra(walkEntryTetra(at, 2u), walk.t2);
  if (count > 3u) storeTetra(walkEntryTetra(at, 3u), walk.t3);
  if (count > 4u) storeTetra(walkEntryTetra(at, 4u), walk.t4);
  if (count > 5u) storeTetra(walkEntryTetra(at, 5u), walk.t5);
}
