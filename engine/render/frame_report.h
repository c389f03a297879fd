// One frame report (issue 13): what `bench`, `sweep` and `regress` say
// about a scene's frames, filled in one place (benchFrames, or
// singleFrame for one rendered frame) and written as JSON by one function
// (frameReportJson), so that a statistic is one field here rather than a
// copy in every command. The JSON keys are those of DESIGN.md §5's
// `bench --json`.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/methods.h"
#include "engine/io/scene.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

struct FrameReport {
  std::string scene, device;
  int width = 0, height = 0, frames = 0, threads = 0;
  SubdivideMode subdivide = SubdivideMode::None;
  SortMode sort = SortMode::Centroid;
  ColorMethod color = ColorMethod::ThickExact;
  CycleMode cycles = CycleMode::Split;
  double maxError = 1e-3;  // `render.max_error` (reported with color = auto)
  // Per stage the median over the timed frames (ms); pipelined: the
  // median period between finishes with the CPU one frame ahead; floor:
  // the same triangles drawn again with trivial shaders and no compute.
  GpuFrameTimings median;
  double pipelined = 0, floor = 0;
  // The scene camera's view (the first frame) and its sort passes.
  FrameViewStats home;
  uint32_t homeSortPasses = 0;
  GpuFrameStats last;  // the last timed frame
  double subdividedPerFrame = 0, restoredPerFrame = 0;  // medians
  uint64_t allocationsWhileTimed = 0;
  uint64_t warpedQuadsSplit = 0;
  // Per cell type drawn at the scene camera: cells and triangles (the CPU
  // twin's count; empty when not asked for).
  std::map<std::string, std::pair<uint64_t, uint64_t>> cellsByType;
};

// `bench`'s run: `warmups` frames at the scene camera (pipelines, buffer
// growth: the frames alternate between two slots, and the builder between
// two record arrays; not timed), then `frames` frames orbiting it 2
// degrees a frame, each followed by its floor, then as many pipelined
// (unless `pipelined` is false: `sweep`, which charts the total, saves
// their time; pipelined is then 0). Fills everything but cellsByType.
struct BenchOptions {
  int frames = 20;
  int warmups = 2;  // at least 1: the scene camera's view statistics are its
  bool pipelined = true;
};
FrameReport benchFrames(gpu::Context& context, GpuRenderer& renderer, const Scene& scene, ColorMethod color,
                        const BenchOptions& options);

// One frame already rendered (`regress`): its statistics and timings as
// the report's last frame and medians; no floor.
FrameReport singleFrame(const gpu::Context& context, const Scene& scene, const GpuFrameStats& stats,
                        const GpuFrameTimings& timings, int threads);

// The drawn cells per type at the scene camera, from the CPU twin of the
// compute stage (the GPU computes the same counts).
std::map<std::string, std::pair<uint64_t, uint64_t>> cellsByType(const RenderSetup& setup, const Camera& camera);

nlohmann::ordered_json frameReportJson(const FrameReport& report);

}  // namespace cellproj
