// DESIGN.md §2 step 4: one invocation per sorted cell. Output counts vary
// per cell, so the frame runs this twice around a scan (Vulkan promises no
// forward progress between workgroups, so no single-pass look-back):
// pass 0 counts each cell's triangles, scan.comp turns the counts into
// offsets, pass 1 projects again and writes the triangles at the cell's
// offset, in sorted order, coloured per vertex (transfer_table.h).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"
#include "zoo_faces.h"

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };  // camera space xyz, w = scalar
layout(std430, binding = 1) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = 2) buffer Counts { uint counts_[]; };   // pass 0 writes, scan reads
layout(std430, binding = 3) readonly buffer Offsets { uint offsets[]; };  // exclusive, from scan.comp
layout(std430, binding = 4) writeonly buffer Vertices { ProjectedVertex vertices[]; };
layout(std430, binding = 5) readonly buffer Transfer { TransferTable table; };
layout(std430, binding = 6) buffer Status { uint overflowCells; uint capacityTriangles; uint droppedTriangles; uint unused; };

layout(push_constant) uniform Push { FrameConstants frame; };

int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
#include "transfer_eval.h"

// Where emitTriangle writes: the cell's first triangle slot and how many it
// has written.
uint outputBase;
uint outputWritten;
ProjectionParams projection;

// Each distinct piece vertex is coloured once; emitTriangle only stores.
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
  projection.tanHalfX = frame.tanHalfX;
  projection.tanHalfY = frame.tanHalfY;
  projection.halfX = frame.halfX;
  projection.halfY = frame.halfY;
  projection.ortho = frame.ortho;
  CellRecord record = cells[cell];
  CellGeometry geometry;
  uint ids[8] = uint[8](record.pointsLow.x, record.pointsLow.y, record.pointsLow.z, record.pointsLow.w,
                        record.pointsHigh.x, record.pointsHigh.y, record.pointsHigh.z, record.pointsHigh.w);
  for (int k = 0; k < 8; ++k) {
    vec4 p = k < int(record.info.x) ? points[ids[k]] : vec4(0.0);
    geometry.points[k] = p.xyz;
    geometry.scalars[k] = p.w;
  }
  // Tetrahedra are project_tetra.comp's.
  if (record.info.x == 4u) return;
  if (frame.pass == 0u) {
    ivec2 counts = overlayCell(projection, geometry, decodeCellFaces(record.info), false, kMaxCellTriangles);
    if (counts.x > kMaxCellTriangles) atomicAdd(overflowCells, 1u);
    counts_[cell] = uint(min(counts.x, kMaxCellTriangles));
    return;
  }
  outputBase = offsets[cell];
  outputWritten = 0u;
  overlayCell(projection, geometry, decodeCellFaces(record.info), true, kMaxCellTriangles);
}
