// The transfer function on the GPU: its table (this file) and its
// evaluation (transfer_eval.h).
#ifndef CELLPROJ_TRANSFER_TABLE_H
#define CELLPROJ_TRANSFER_TABLE_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

const int kMaxTransferNodes = 32;

// blend.frag's specialization constants for the table (transfer_constants.h;
// GpuRenderer fills them): the node count, node i's (r, g, b, tau) at
// kTransferNodeConstants + 4 i, its scalar at kTransferScalarConstants + i;
// kBlendConstants in all, after the stage's own 0 and 1.
const int kTransferCountConstant = 2;
const int kTransferNodeConstants = 3;
const int kTransferScalarConstants = kTransferNodeConstants + 4 * kMaxTransferNodes;
const int kBlendConstants = kTransferScalarConstants + kMaxTransferNodes;

// std140 and std430 alike (vec4 arrays): 32 * 16 + 8 * 16 + 16 = 656 bytes.
struct TransferTable {
  vec4 nodes[kMaxTransferNodes];        // r, g, b (not premultiplied), tau (per world unit)
  vec4 scalars[kMaxTransferNodes / 4];  // s of node i in scalars[i / 4][i % 4], non-decreasing
  ivec4 count;                          // x: number of nodes (1 .. kMaxTransferNodes)
};

// Colour methods (DESIGN.md §3).
const int kColorAverage = 0;     // Shirley–Tuchman: mean colour, 1 - exp(-mean tau l) at the vertex
const int kColorPixelExp = 1;    // mean colour at the vertex; opacity per pixel from mean tau and l
const int kColorThickExact = 2;  // exact integral's colour / its opacity at the vertex; opacity as pixel-exp
const int kColorPreintegrated = 3;  // per pixel: the segment's integral from a table (preintegration.h)
const int kColorPixelExact = 4;  // per pixel: the exact integral of the pixel's own segment (integrateTransfer)

// The methods whose fragments find their own segment (the raster vertex
// carries the scalars, each triangle its piece's planes).
CELLPROJ_FN bool colorPerPixel(int method) { return method == kColorPixelExact || method == kColorPreintegrated; }

CELLPROJ_SHARED_END

#endif  // CELLPROJ_TRANSFER_TABLE_H
