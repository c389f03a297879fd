// Per-pixel colour (DESIGN.md §3, fragment_color.h), premultiplied for the
// blend "src + (1 - src.a) dst" (back to front, the paper's equation (1)).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"

layout(push_constant) uniform Push { FrameConstants frame; };
// Binding 0 is the vertex stage's (blend.vert).
layout(std430, binding = 1) readonly buffer Transfer { TransferTable table; };
// Pixel-exact and preintegrated: per triangle, its piece's planes
// (project_output.h).
layout(std430, binding = 2) readonly buffer Planes { PiecePlanes planes[]; };
// Preintegrated: the table's axes, then its entries (preintegrate.comp).
layout(std430, binding = 3) readonly buffer Preintegrated { vec4 preintegratedAxes; vec4 preintegratedEntries[]; };

int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
vec4 preintegratedEntry(int index) { return preintegratedEntries[index]; }
#include "transfer_eval.h"
#include "fragment_color.h"

layout(location = 0) noperspective in vec2 depths;
layout(location = 1) noperspective in vec4 color;
layout(location = 0) out vec4 result;

void main() {
  ProjectionParams params = frameProjection(frame);
  // The pixel centre in ndc (row 0 at the top is ndc y = +1).
  vec2 ndc = vec2(gl_FragCoord.x * frame.ndcPerPixelX - 1.0, 1.0 - gl_FragCoord.y * frame.ndcPerPixelY);
  PiecePlanes piece;
  PreintegrationAxes axes;
  axes.range = frame.colorMethod == kColorPreintegrated ? preintegratedAxes : vec4(0.0, 1.0, 1.0, 1.0);
  if (colorPerPixel(frame.colorMethod)) {
    piece = planes[gl_PrimitiveID];
  } else {
    piece.frontPlane = vec4(0.0);
    piece.frontScalar = vec4(0.0);
    piece.backPlane = vec4(0.0);
    piece.backScalar = vec4(0.0);
  }
  result = fragmentColor(frame.colorMethod, params, depths, color, ndc, piece, axes);
}
