// GLSL only: what every projection shader (project_tetra.comp,
// project_tetra_faces.comp, project_hex.comp, project_hex_count.comp,
// project_cells.comp) declares, and the output hooks of cell_overlay.h.
//
// The k-th drawn cell (back to front) is cells[drawn[k]]; below, `cell` is
// k. A cell owns the triangle slots [offsets[cell], offsets[cell] + count) of
// the index buffer and the vertex slots [3 offsets[cell], ...) of the
// vertex buffer (cell_overlay.h: at most 3 vertices per triangle), so the
// cells write in sorted order without any atomics. Slots past the buffers'
// capacity are counted in droppedTriangles and not written; the renderer
// then grows the buffers and draws the frame again.
#ifndef CELLPROJ_PROJECT_OUTPUT_H
#define CELLPROJ_PROJECT_OUTPUT_H

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"
#include "zoo_faces.h"

// One invocation per listed cell (GpuRenderer kProjectGroup).
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };  // camera space xyz, w = scalar
layout(std430, binding = 1) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = 2) buffer Counts { uint counts_[]; };         // triangles per cell; scan.comp reads
layout(std430, binding = 3) readonly buffer Offsets { uint offsets[]; };  // exclusive, from scan.comp or the CPU
layout(std430, binding = 4) writeonly buffer Vertices { RasterVertex vertices[]; };
layout(std430, binding = 5) readonly buffer Transfer { TransferTable table; };
layout(std430, binding = 6) buffer Status { uint overflowCells; uint capacityTriangles; uint droppedTriangles; uint unused; };
layout(std430, binding = 7) writeonly buffer Indices { uint indices[]; };
// Per mesh point: the transfer function at its scalar (r, g, b, tau), made
// once per mesh on the CPU (glsl::evaluateTransfer, the same float code).
// Points past its end are the frame's near-plane crossings (cell_frame.h):
// theirs follow the frame's points (FrameConstants.crossingTransfer), made
// per frame by the same code. Evaluated here, the transfer function cost
// every corner of every cell its code (lavapipe runs a branch for all
// lanes): shell tets' write 19-21 -> 17 ms without it.
layout(std430, binding = 8) readonly buffer PointTransfer { vec4 pointTransfer[]; };
// The drawn cells back to front: the k-th is cells[drawn[k]] (the records
// stay in the CPU's build order; only these indices are sorted). After
// them, cellCount more: the positions k of the drawn cells, class by class
// (FrameConstants.listFirst).
layout(std430, binding = 9) readonly buffer Drawn { uint drawn[]; };

layout(push_constant) uniform Push { FrameConstants frame; };
// Fixed per pipeline (GpuRenderer, as for the raster stages): the colour
// method (kColor*, equal to frame.colorMethod) and the pass (0: count the
// triangles, 1: write them). lavapipe runs every side of a branch that its
// lanes might take, taken or not, so a pipeline holds only its own
// method's and pass's code (shell tets, thick-exact: write 75 -> 60 ms).
layout(constant_id = 0) const int kMethod = 0;
layout(constant_id = 1) const int kPass = 1;

// The position in the drawn order of this invocation's cell, or
// frame.cellCount when it has none.
uint listedCell() {
  uint i = gl_GlobalInvocationID.x;
  return i < frame.listCount ? drawn[frame.cellCount + frame.listFirst + i] : frame.cellCount;
}

// A record's first `corners` corners (camera space) and their scalars,
// through its point ids. Call it with a constant: the loop then unrolls
// and every index is a constant (lavapipe spills arrays indexed at run
// time). The corners past `corners` are left unset.
CellGeometry recordGeometry(uvec4 low, uvec4 high, int corners) {
  CellGeometry geometry;
  for (int k = 0; k < 8; ++k) {
    if (k < corners) {
      vec4 p = points[k < 4 ? low[k] : high[k - 4]];
      geometry.points[k] = p.xyz;
      geometry.scalars[k] = p.w;
    }
  }
  return geometry;
}

// The transfer function: from the buffer, or, where the shader defines
// CELLPROJ_TRANSFER_CONSTANTS first, from specialization constants as
// blend.frag reads it (transfer_constants.h), which lavapipe runs faster
// but compiles slower. Measured on the default shell (thick-exact): the
// tetrahedra's write took 24 ms from the buffer and 14 from constants, and
// their pipeline 95 -> 440 ms to make; project_hex's write went 46 -> 36 ms
// on the combustor, but its pipeline took 4.8 s longer to make. So only
// project_tetra.comp takes the constants.
#ifdef CELLPROJ_TRANSFER_CONSTANTS
#include "transfer_constants.h"
#else
int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
#endif
#include "transfer_eval.h"

// The current cell's first triangle slot, and what it has emitted so far;
// its point indices (for emitCornerVertex).
uvec4 cellPointsLow;
uvec4 cellPointsHigh;
uint cellRecord;
uint cellDrawn;  // its place in the drawn order
uint cellFace;  // setTriangleFace's
uint outputBase;
uint outputVertices;
uint outputTriangles;
ProjectionParams projection;

void beginCellOutput(uint drawnIndex, uint firstTriangle, uint record, uvec4 pointsLow, uvec4 pointsHigh) {
  cellRecord = record;
  cellDrawn = drawnIndex;
  cellFace = kNoFace;
  cellPointsLow = pointsLow;
  cellPointsHigh = pointsHigh;
  outputBase = firstTriangle;
  outputVertices = 0u;
  outputTriangles = 0u;
  projection = frameProjection(frame);
}

uint storeVertex(ProjectedVertex v) {
  uint local = outputVertices;
  outputVertices += 1u;
  uint slot = 3u * outputBase + local;
  if (slot < 3u * capacityTriangles) vertices[slot] = rasterVertex(v);
  return local;
}

// Colours the vertex (DESIGN.md §3, transfer_eval.h) and stores it; for
// the per-pixel methods its colour names its cell record and face
// (RasterVertex).
uint emitVertex(ProjectedVertex v) {
  if (colorPerPixel(kMethod)) {
    v.color = perPixelVertexColor(cellRecord, cellFace, cellDrawn);
    return storeVertex(v);
  }
  PixelSegment segment = pixelSegment(projection, v.surfaces, v.position.xy);
  v.color = vertexColor(kMethod, segment.sFront, segment.sBack, segment.thickness);
  return storeVertex(v);
}

// vertexColor at zero thickness: the transfer function's colour, opacity 0
// (average) or its tau.
uint emitCornerVertex(ProjectedVertex v, int corner) {
  if (colorPerPixel(kMethod)) return emitVertex(v);
  uint point = corner < 4 ? cellPointsLow[corner] : cellPointsHigh[corner - 4];
  const uint meshPoints = uint(pointTransfer.length());
  vec4 transfer = point < meshPoints ? pointTransfer[point] : points[frame.crossingTransfer + point - meshPoints];
  v.color = kMethod == kColorAverage ? vec4(transfer.rgb, 0.0) : transfer;
  return storeVertex(v);
}


void setTriangleFace(uint corners) { cellFace = corners; }

void emitTriangle(uint a, uint b, uint c) {
  uint slot = outputBase + outputTriangles;
  outputTriangles += 1u;
  if (slot >= capacityTriangles) {
    atomicAdd(droppedTriangles, 1u);
    return;
  }
  uint base = 3u * outputBase;
  indices[3u * slot] = base + a;
  indices[3u * slot + 1u] = base + b;
  indices[3u * slot + 2u] = base + c;
}

#endif  // CELLPROJ_PROJECT_OUTPUT_H
