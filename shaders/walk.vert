// The raster pass (DESIGN.md §2 step 5) of the per-pixel colour methods
// (pixel-exact, preintegrated): the compute stage's triangles (front faces)
// in submission (back-to-front) order, drawn indexed. Each vertex names its
// cell record, face and place in the drawn order (RasterVertex.color), and
// this stage gathers what the fragments' walk needs (walk_inputs.h) into
// flat attributes: the cell's part as walk_cells.comp made it, the face's
// here. Every vertex of a triangle carries the same, so which one is
// provoking does not matter. The per-vertex methods have blend.vert,
// without these attributes.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "raster_bindings.h"
#include "walk_bindings.h"
#include "transfer_table.h"
#include "zoo_faces.h"

layout(push_constant) uniform Push { FrameConstants frame; };
// walk.frag's constants 0 and 1 (the colour method; 1 where the frame's
// cells are all tetrahedra).
layout(constant_id = 0) const int kMethod = 0;
layout(constant_id = 1) const int kTetraOnly = 0;
layout(std430, binding = kRasterVertices) readonly buffer Vertices { RasterVertex vertices[]; };
layout(std430, binding = kRasterPoints) readonly buffer Points { vec4 points[]; };
layout(std430, binding = kRasterCells) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = kRasterSplits) readonly buffer Splits { uint splitWords[]; };
layout(std430, binding = kRasterWalkOffsets) readonly buffer WalkOffsets { uint walkOffsets[]; };
layout(std430, binding = kRasterWalkEntries) readonly buffer WalkEntries { vec4 walkEntries[]; };

CellRecord walkRecord(uint record) { return cells[record]; }
vec4 walkPoint(uint index) { return points[index]; }
uint splitWord(uint index) { return splitWords[index]; }
#include "walk_gather.h"

RayTetra loadTetra(uint at) {
  RayTetra tet;
  tet.lambda0 = walkEntries[at];
  tet.lambda1 = walkEntries[at + 1u];
  tet.lambda2 = walkEntries[at + 2u];
  tet.scalars = walkEntries[at + 3u];
  return tet;
}

// The cell's part of the walk's inputs (walk_gather.h walkCellInputs), from
// its walk_cells.comp entry.
WalkInputs loadCellInputs(uint drawnIndex) {
  uint at = walkOffsets[drawnIndex];
  WalkInputs inputs = noWalkInputs();
  inputs.reference = walkEntries[at];
  inputs.t0 = loadTetra(walkEntryTetra(at, 0u));
  if (kTetraOnly != 0) {
    inputs.tetraCount = 1u;
    return inputs;
  }
  uint count = floatBitsToUint(walkEntries[at + 1u].x);
  inputs.tetraCount = count;
  if (count > 1u) inputs.t1 = loadTetra(walkEntryTetra(at, 1u));
  if (count > 2u) inputs.t2 = loadTetra(walkEntryTetra(at, 2u));
  if (count > 3u) inputs.t3 = loadTetra(walkEntryTetra(at, 3u));
  if (count > 4u) inputs.t4 = loadTetra(walkEntryTetra(at, 4u));
  if (count > 5u) inputs.t5 = loadTetra(walkEntryTetra(at, 5u));
  return inputs;
}

// WalkInputs, field by field (walk.frag reassembles it): (face,
// tetraCount, orientation's bits), the face's corners, the reference,
// then each RayTetra's four vectors.
layout(location = 2) flat out uvec3 walkInfo;
layout(location = 3) flat out vec4 walkCorners[2];
layout(location = 5) flat out vec4 walkReference;
layout(location = 6) flat out vec4 walkTetras[24];

void main() {
  RasterVertex v = vertices[gl_VertexIndex];
  // Our ndc has y up; the render target's viewport (engine/gpu, negative
  // height) maps y = +1 to row 0, the top.
  gl_Position = vec4(v.geometry.x, v.geometry.y, 0.5, 1.0);
  WalkInputs walk = walkFaceInputs(frameProjection(frame), kTetraOnly != 0, floatBitsToUint(v.color.x),
                                   floatBitsToUint(v.color.y), loadCellInputs(floatBitsToUint(v.color.z)));
  walkInfo = uvec3(walk.face, walk.tetraCount, floatBitsToUint(walk.orientation));
  walkCorners[0] = walk.corners01;
  walkCorners[1] = walk.corners23;
  walkReference = walk.reference;
  RayTetra tetras[6] = RayTetra[6](walk.t0, walk.t1, walk.t2, walk.t3, walk.t4, walk.t5);
  for (int k = 0; k < 6; ++k) {
    walkTetras[4 * k] = tetras[k].lambda0;
    walkTetras[4 * k + 1] = tetras[k].lambda1;
    walkTetras[4 * k + 2] = tetras[k].lambda2;
    walkTetras[4 * k + 3] = tetras[k].scalars;
  }
}
