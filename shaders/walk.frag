// Per-pixel colour of the per-pixel methods (pixel-exact, preintegrated;
// DESIGN.md §3, fragment_color.h): the fragment walks its cell's
// tetrahedra (cell_walk.h) from what walk.vert gathered. Premultiplied for
// the blend "src + (1 - src.a) dst" (back to front, the paper's equation
// (1)).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "raster_bindings.h"
#include "transfer_table.h"
#include "zoo_faces.h"

layout(push_constant) uniform Push { FrameConstants frame; };
// Fixed per pipeline (GpuRenderer), so that the stage holds only the code
// they select: the colour method (kColor*, equal to frame.colorMethod), and
// 1 where the frame's cells are all tetrahedra (cell_walk.h).
layout(constant_id = 0) const int kMethod = 0;
layout(constant_id = 1) const int kTetraOnly = 0;
// Constants 2 on: the transfer function (transfer_constants.h).
#include "transfer_constants.h"
// kRasterVertices, kRasterPoints and kRasterCells are the vertex stage's
// (walk.vert).
// Preintegrated: the table's axes, then its entries (preintegrate.comp).
layout(std430, binding = kRasterPreintegration) readonly buffer Preintegrated { vec4 preintegratedAxes; vec4 preintegratedEntries[]; };

vec4 preintegratedEntry(int index) { return preintegratedEntries[index]; }
#include "transfer_eval.h"
#include "cell_walk.h"

// walk.vert's WalkInputs, field by field.
layout(location = 2) flat in uvec3 walkInfo;
layout(location = 3) flat in vec4 walkCorners[2];
layout(location = 5) flat in vec4 walkReference;
layout(location = 6) flat in vec4 walkTetras[24];
layout(location = 0) out vec4 result;

RayTetra walkTetra(int k) {
  RayTetra tet;
  tet.lambda0 = walkTetras[4 * k];
  tet.lambda1 = walkTetras[4 * k + 1];
  tet.lambda2 = walkTetras[4 * k + 2];
  tet.scalars = walkTetras[4 * k + 3];
  return tet;
}

void main() {
  ProjectionParams params = frameProjection(frame);
  // The pixel centre in ndc (row 0 at the top is ndc y = +1).
  vec2 ndc = vec2(gl_FragCoord.x * frame.ndcPerPixelX - 1.0, 1.0 - gl_FragCoord.y * frame.ndcPerPixelY);
  PreintegrationAxes axes;
  axes.range = kMethod == kColorPreintegrated ? preintegratedAxes : vec4(0.0, 1.0, 1.0, 1.0);
  WalkInputs walk;
  walk.face = walkInfo.x;
  walk.tetraCount = walkInfo.y;
  walk.orientation = uintBitsToFloat(walkInfo.z);
  walk.corners01 = walkCorners[0];
  walk.corners23 = walkCorners[1];
  walk.reference = walkReference;
  walk.t0 = walkTetra(0);
  walk.t1 = walkTetra(1);
  walk.t2 = walkTetra(2);
  walk.t3 = walkTetra(3);
  walk.t4 = walkTetra(4);
  walk.t5 = walkTetra(5);
  result = cellWalkColor(kMethod, kTetraOnly != 0, params, ndc, walk, axes);
}
