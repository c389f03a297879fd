// CPU twins of the frame's GPU stages (DESIGN.md §4: a test runs the shader
// and its twin on the same inputs): the compute stage (projectCell on every
// sorted cell, then the per-vertex colour), and the raster pass (pixel
// centres, the top-left rule, the blend src + (1 - src.a) dst in order).
// Slow and exact to the float math of the shaders; for tests.
#pragma once

#include <vector>

#include "cell_projection.h"
#include "engine/core/image.h"
#include "engine/render/cell_frame.h"
#include "fragment_color.h"
#include "preintegration.h"
#include "transfer_eval.h"

namespace cellproj {

// The compute stage: all triangles of the frame in sorted order, coloured,
// as the raster pass reads them (3 vertices per triangle, the indices
// resolved).
// records, where given: per triangle, its cell record's index and face
// (the per-pixel methods' fragments walk it, cell_walk.h).
std::vector<glsl::RasterVertex> projectFrameOnCpu(const CellFrame& frame, const glsl::TransferTable& table,
                                                  std::vector<glsl::uvec2>* records = nullptr);

// Triangles per sorted cell of the frame (the count pass).
std::vector<uint32_t> countTrianglesOnCpu(const CellFrame& frame);

// The raster pass over `vertices` (3 per triangle) of `frame` (its
// constants, and the points and records whole cells' fragments walk) into
// a width x height image cleared to transparent black; records: per
// triangle (projectFrameOnCpu; the per-pixel methods need them, others
// may pass none); preintegration: the table (glsl::preintegrationTable)
// where the method is preintegrated.
struct PreintegrationTwin {
  glsl::PreintegrationAxes axes{};
  std::vector<glsl::vec4> entries;
};
Image rasterizeOnCpu(const CellFrame& frame, const std::vector<glsl::RasterVertex>& vertices,
                     const glsl::TransferTable& table, int width, int height,
                     const std::vector<glsl::uvec2>& records = {},
                     const PreintegrationTwin* preintegration = nullptr);

}  // namespace cellproj
