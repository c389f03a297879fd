// Push constants of the frame's shaders, shared by C++ and GLSL
// (glsl_cpp.h). std430 layout; engine/render static_asserts its size.
#ifndef CELLPROJ_FRAME_CONSTANTS_H
#define CELLPROJ_FRAME_CONSTANTS_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// 40 bytes: projection (see cell_projection.h), colour method, cell count,
// and the ndc step of one pixel (2 / width, 2 / height).
struct FrameConstants {
  float tanHalfX;
  float tanHalfY;
  float halfX;
  float halfY;
  int ortho;
  int colorMethod;  // kColor* (transfer_table.h); engine/core/methods.h ColorMethod
  uint cellCount;
  uint pass;  // project_cells.comp: 0 counts triangles per cell, 1 writes them
  float ndcPerPixelX;
  float ndcPerPixelY;
};

CELLPROJ_SHARED_END

#endif  // CELLPROJ_FRAME_CONSTANTS_H
