// The raster pass's per-pixel colour (DESIGN.md §3), shared by blend.frag
// and the CPU twin (engine/render/cpu_twin.cpp): premultiplied, for the
// blend "src + (1 - src.a) dst". GLSL: include after the accessors of
// transfer_eval.h, preintegration.h and cell_walk.h are defined (see
// there); C++: inside their scopes.
#ifndef CELLPROJ_FRAGMENT_COLOR_H
#define CELLPROJ_FRAGMENT_COLOR_H

#include "cell_projection.h"
#include "cell_walk.h"
#include "glsl_cpp.h"
#include "preintegration.h"
#include "transfer_eval.h"

CELLPROJ_SHARED_BEGIN

// depths and color: the interpolated RasterVertex attributes (geometry.zw,
// color); ndc: the pixel centre. The colorPerPixel methods only (the ray
// walks the cell, cell_walk.h): walk, the triangle's cell and face
// (walkInputs); axes, the preintegration table's; tetraOnly, the frame's
// cells are all tetrahedra.
CELLPROJ_FN vec4 fragmentColor(int method, bool tetraOnly, ProjectionParams params, vec2 depths, vec4 color, vec2 ndc,
                               WalkInputs walk, PreintegrationAxes axes) {
  if (colorPerPixel(method)) return cellWalkColor(method, tetraOnly, params, ndc, walk, axes);
  return interpolatedColor(method, params, depths, color, ndc);
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_FRAGMENT_COLOR_H
