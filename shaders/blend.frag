// Per-pixel colour (DESIGN.md §3, fragment_color.h), premultiplied for the
// blend "src + (1 - src.a) dst" (back to front, the paper's equation (1)).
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
// kRasterVertices is the vertex stage's (blend.vert).
layout(std430, binding = kRasterTransfer) readonly buffer Transfer { TransferTable table; };
// The per-pixel methods: per triangle, its cell record (project_output.h).
layout(std430, binding = kRasterTriangleRecords) readonly buffer TriangleRecords { uvec2 triangleRecords[]; };
// Preintegrated: the table's axes, then its entries (preintegrate.comp).
layout(std430, binding = kRasterPreintegration) readonly buffer Preintegrated { vec4 preintegratedAxes; vec4 preintegratedEntries[]; };
// The per-pixel methods' walk (cell_walk.h): the frame's camera-space
// points and cell records (the projection shaders' bindings 0 and 1), and
// the zoo's split table.
layout(std430, binding = kRasterPoints) readonly buffer Points { vec4 points[]; };
layout(std430, binding = kRasterCells) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = kRasterSplits) readonly buffer Splits { uint splitWords[]; };

int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
vec4 preintegratedEntry(int index) { return preintegratedEntries[index]; }
CellRecord walkRecord(uint record) { return cells[record]; }
vec4 walkPoint(uint index) { return points[index]; }
uint splitWord(uint index) { return splitWords[index]; }
#include "transfer_eval.h"
#include "fragment_color.h"

layout(location = 0) noperspective in vec2 depths;
layout(location = 1) noperspective in vec4 color;
layout(location = 0) out vec4 result;

void main() {
  ProjectionParams params = frameProjection(frame);
  // The pixel centre in ndc (row 0 at the top is ndc y = +1).
  vec2 ndc = vec2(gl_FragCoord.x * frame.ndcPerPixelX - 1.0, 1.0 - gl_FragCoord.y * frame.ndcPerPixelY);
  PreintegrationAxes axes;
  axes.range = kMethod == kColorPreintegrated ? preintegratedAxes : vec4(0.0, 1.0, 1.0, 1.0);
  uvec2 triangle = colorPerPixel(kMethod) ? triangleRecords[gl_PrimitiveID] : uvec2(0u);
  result = fragmentColor(kMethod, kTetraOnly != 0, params, depths, color, ndc, triangle, axes);
}
