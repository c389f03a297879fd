// The raster pass's storage buffers, binding by binding: blend.vert/frag,
// walk.vert/frag and floor.frag share one layout, and GpuRenderer binds by
// these names, so the numbers are written once.
#ifndef CELLPROJ_RASTER_BINDINGS_H
#define CELLPROJ_RASTER_BINDINGS_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// The transfer function is walk.frag's specialization constants
// (transfer_constants.h).
const int kRasterVertices = 0;        // RasterVertex per vertex (blend.vert, walk.vert)
const int kRasterPreintegration = 1;  // the preintegrated table (axes, entries)
const int kRasterPoints = 2;          // the frame's camera-space points (walk_gather.h, walk.vert)
const int kRasterCells = 3;           // the frame's cell records (walk_gather.h, walk.vert)
const int kRasterSplits = 4;          // the zoo's split table (splitTableWords, walk_gather.h, walk.vert)
const int kRasterWalkOffsets = 5;     // per drawn cell, where its walk_cells.comp entry begins (walk.vert)
const int kRasterWalkEntries = 6;     // the cells' walk entries (walk_cells.comp, walk.vert)
const int kRasterBindingCount = 7;

CELLPROJ_SHARED_END

#endif  // CELLPROJ_RASTER_BINDINGS_H
