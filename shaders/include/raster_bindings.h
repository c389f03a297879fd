// The raster pass's storage buffers, binding by binding: blend.vert,
// blend.frag and floor.frag share one layout, and GpuRenderer binds by
// these names, so the numbers are written once.
#ifndef CELLPROJ_RASTER_BINDINGS_H
#define CELLPROJ_RASTER_BINDINGS_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

const int kRasterVertices = 0;         // RasterVertex per vertex (blend.vert)
const int kRasterTransfer = 1;         // the transfer table
const int kRasterTriangleRecords = 2;  // per triangle: record and face (cell_walk.h)
const int kRasterPreintegration = 3;   // the preintegrated table (axes, entries)
const int kRasterPoints = 4;           // the frame's camera-space points (the walk's)
const int kRasterCells = 5;            // the frame's cell records (the walk's)
const int kRasterSplits = 6;           // the zoo's split table (splitTableWords)
const int kRasterBindingCount = 7;

CELLPROJ_SHARED_END

#endif  // CELLPROJ_RASTER_BINDINGS_H
