// The raster pass's per-pixel colour (DESIGN.md §3), shared by blend.frag
// and the CPU twin (engine/render/cpu_twin.cpp): premultiplied, for the
// blend "src + (1 - src.a) dst". GLSL: include after transfer_eval.h's
// accessors are defined (see there); C++: inside a TransferScope.
#ifndef CELLPROJ_FRAGMENT_COLOR_H
#define CELLPROJ_FRAGMENT_COLOR_H

#include "cell_projection.h"
#include "glsl_cpp.h"
#include "preintegration.h"
#include "transfer_eval.h"

CELLPROJ_SHARED_BEGIN

// depths and color: the interpolated RasterVertex attributes (geometry.zw,
// color); ndc: the pixel centre; planes: the triangle's piece planes and
// axes: the preintegration table's (colorPerPixel methods only).
CELLPROJ_FN vec4 fragmentColor(int method, ProjectionParams params, vec2 depths, vec4 color, vec2 ndc,
                               PiecePlanes planes, PreintegrationAxes axes) {
  if (method == kColorAverage) return vec4(vec3(color) * color.w, color.w);
  if (colorPerPixel(method)) {
    // The pixel's own segment, from the planes of its piece: integrated
    // through every breakpoint it crosses (pixel-exact) or looked up
    // (preintegrated); rgb comes out premultiplied.
    PixelSegment segment = planeSegment(params, planes, vec4(depths.x, color.x, depths.y, color.y), ndc);
    if (method == kColorPreintegrated) return lookupPreintegrated(axes, segment.sFront, segment.sBack, segment.thickness);
    SegmentOptics optics = integrateTransfer(segment.sFront, segment.sBack, segment.thickness);
    return vec4(optics.rgb, optics.alpha);
  }
  float alpha = 1.0f - exp(-color.w * pixelThickness(params, depths, ndc));
  return vec4(vec3(color) * alpha, alpha);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_FRAGMENT_COLOR_H
