// Per-pixel colour (DESIGN.md §3), premultiplied for the blend
// "src + (1 - src.a) dst" (back to front, the paper's equation (1)).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "frame_constants.h"
#include "transfer_table.h"

layout(push_constant) uniform Push { FrameConstants frame; };

layout(location = 0) noperspective in vec4 surfaces;
layout(location = 1) noperspective in vec4 color;
layout(location = 2) noperspective in vec2 ndc;
layout(location = 0) out vec4 result;

void main() {
  float alpha;
  if (frame.colorMethod == kColorAverage) {
    alpha = color.a;
  } else {
    ProjectionParams params;
    params.tanHalfX = frame.tanHalfX;
    params.tanHalfY = frame.tanHalfY;
    params.halfX = frame.halfX;
    params.halfY = frame.halfY;
    params.ortho = frame.ortho;
    PixelSegment segment = pixelSegment(params, surfaces, ndc);
    alpha = 1.0 - exp(-color.a * segment.thickness);
  }
  result = vec4(color.rgb * alpha, alpha);
}
