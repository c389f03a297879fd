// Push constants of the frame's shaders, shared by C++ and GLSL
// (glsl_cpp.h). std430 layout; engine/render static_asserts its size.
#ifndef CELLPROJ_FRAME_CONSTANTS_H
#define CELLPROJ_FRAME_CONSTANTS_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// 48 bytes: projection (see cell_projection.h), colour method, cell count,
// the ndc step of one pixel (2 / width, 2 / height), the class list a
// projection dispatch works through, and where the near-plane crossings'
// transfer function lies (GpuRenderer fills it; CellFrameBuilder leaves 0).
struct FrameConstants {
  float tanHalfX;
  float tanHalfY;
  float halfX;
  float halfY;
  int ortho;
  int colorMethod;  // kColor* (transfer_table.h); engine/core/methods.h ColorMethod
  uint cellCount;
  float ndcPerPixelX;
  float ndcPerPixelY;
  // The projection shaders each take one class of cells (tetrahedra,
  // hexahedra by class, the general overlay: project_output.h), listed
  // after the drawn order in the drawn buffer: invocation i projects the
  // drawn cell drawn[cellCount + listFirst + i], i < listCount. A SIMD
  // group then never holds two classes (lavapipe runs every path any of
  // its lanes takes).
  uint listFirst;
  uint listCount;
  // Where in the frame's point buffer the transfer function at its
  // near-plane crossings begins (project_output.h emitCornerVertex): after
  // the points, one vec4 per crossing, in their order.
  uint crossingTransfer;
};

CELLPROJ_SHARED_END

#endif  // CELLPROJ_FRAME_CONSTANTS_H
