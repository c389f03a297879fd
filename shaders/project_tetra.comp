// The tetrahedra of the frame (DESIGN.md §2 step 4), in a shader of their
// own: Shirley–Tuchman's classes need no clipping (cell_overlay.h
// overlayTetra), and a small shader keeps lavapipe's per-invocation cost
// low (the general project_cells.comp pays for its local arrays in every
// invocation). Cells that are not tetrahedra are left to
// project_cells.comp; both write at the offsets of one scan, so the sorted
// order holds across them.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"
#include "zoo_faces.h"

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };  // camera space xyz, w = scalar
layout(std430, binding = 1) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = 2) buffer Counts { uint counts_[]; };
layout(std430, binding = 3) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 4) writeonly buffer Vertices { ProjectedVertex vertices[]; };
layout(std430, binding = 5) readonly buffer Transfer { TransferTable table; };
layout(std430, binding = 6) buffer Status { uint overflowCells; uint capacityTriangles; uint droppedTriangles; uint unused; };

layout(push_constant) uniform Push { FrameConstants frame; };

int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
#include "transfer_eval.h"

uint outputBase;
uint outputWritten;
ProjectionParams projection;

// Each distinct vertex is coloured once (overlayTetra calls this 5 times a
// tetrahedron); emitTriangle only stores.
ProjectedVertex preparePieceVertex(ProjectedVertex v) {
  PixelSegment segment = pixelSegment(projection, v.surfaces, v.position.xy);
  v.color = vertexColor(frame.colorMethod, segment.sFront, segment.sBack, segment.thickness);
  return v;
}

void emitTriangle(ProjectedVertex a, ProjectedVertex b, ProjectedVertex c) {
  uint slot = outputBase + outputWritten;
  outputWritten += 1u;
  if (slot >= capacityTriangles) {
    atomicAdd(droppedTriangles, 1u);
    return;
  }
  vertices[3u * slot] = a;
  vertices[3u * slot + 1u] = b;
  vertices[3u * slot + 2u] = c;
}

#include "cell_overlay.h"

void main() {
  uint cell = gl_GlobalInvocationID.x;
  if (cell >= frame.cellCount) return;
  uvec4 info = cells[cell].info;
  if (info.x != 4u) return;
  if (frame.pass == 0u) {
    counts_[cell] = uint(tetraTriangleCount(info.w));
    return;
  }
  projection.tanHalfX = frame.tanHalfX;
  projection.tanHalfY = frame.tanHalfY;
  projection.halfX = frame.halfX;
  projection.halfY = frame.halfY;
  projection.ortho = frame.ortho;
  uvec4 ids = cells[cell].pointsLow;
  CellGeometry geometry;
  for (int k = 0; k < 8; ++k) {
    geometry.points[k] = vec3(0.0);
    geometry.scalars[k] = 0.0;
  }
  vec4 p0 = points[ids.x], p1 = points[ids.y], p2 = points[ids.z], p3 = points[ids.w];
  geometry.points[0] = p0.xyz;
  geometry.points[1] = p1.xyz;
  geometry.points[2] = p2.xyz;
  geometry.points[3] = p3.xyz;
  geometry.scalars[0] = p0.w;
  geometry.scalars[1] = p1.w;
  geometry.scalars[2] = p2.w;
  geometry.scalars[3] = p3.w;
  outputBase = offsets[cell];
  outputWritten = 0u;
  overlayTetra(projection, geometry, info.w);
}
