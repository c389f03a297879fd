// Per-pixel colour of the per-vertex methods (DESIGN.md §3,
// fragment_color.h), premultiplied for the blend "src + (1 - src.a) dst"
// (back to front, the paper's equation (1)). walk.frag has the per-pixel
// methods.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "raster_bindings.h"
#include "transfer_table.h"

layout(push_constant) uniform Push { FrameConstants frame; };
// Fixed per pipeline (GpuRenderer): the colour method (kColor*, equal to
// frame.colorMethod), so that the stage holds only its code.
layout(constant_id = 0) const int kMethod = 0;

layout(location = 0) noperspective in vec2 depths;
layout(location = 1) noperspective in vec4 color;
layout(location = 0) out vec4 result;

void main() {
  ProjectionParams params = frameProjection(frame);
  // The pixel centre in ndc (row 0 at the top is ndc y = +1).
  vec2 ndc = vec2(gl_FragCoord.x * frame.ndcPerPixelX - 1.0, 1.0 - gl_FragCoord.y * frame.ndcPerPixelY);
  result = interpolatedColor(kMethod, params, depths, color, ndc);
}
