#include "engine/render/frame_report.h"

#include <algorithm>
#include <vector>

#include "engine/core/math.h"
#include "engine/core/timer.h"
#include "engine/gpu/context.h"
#include "engine/render/cell_frame.h"
#include "engine/render/cpu_twin.h"

namespace cellproj {

namespace {

// The median of each field of the frames' timings.
GpuFrameTimings medianTimings(const std::vector<GpuFrameTimings>& frames) {
  auto field = [&](auto member) {
    std::vector<double> values;
    for (const GpuFrameTimings& t : frames) values.push_back(member(t));
    return median(values);
  };
  GpuFrameTimings m;
  m.view = field([](const GpuFrameTimings& t) { return t.view; });
  m.sort = field([](const GpuFrameTimings& t) { return t.sort; });
  m.upload = field([](const GpuFrameTimings& t) { return t.upload; });
  m.gpu = field([](const GpuFrameTimings& t) { return t.gpu; });
  m.total = field([](const GpuFrameTimings& t) { return t.total; });
  m.count = field([](const GpuFrameTimings& t) { return t.count; });
  m.scan = field([](const GpuFrameTimings& t) { return t.scan; });
  m.write = field([](const GpuFrameTimings& t) { return t.write; });
  m.raster = field([](const GpuFrameTimings& t) { return t.raster; });
  m.sortParts.graph = field([](const GpuFrameTimings& t) { return t.sortParts.graph; });
  m.sortParts.centroid = field([](const GpuFrameTimings& t) { return t.sortParts.centroid; });
  m.sortParts.gaps = field([](const GpuFrameTimings& t) { return t.sortParts.gaps; });
  m.sortParts.order = field([](const GpuFrameTimings& t) { return t.sortParts.order; });
  m.sortParts.gather = field([](const GpuFrameTimings& t) { return t.sortParts.gather; });
  return m;
}

void describe(FrameReport* report, const gpu::Context& context, const Scene& scene) {
  report->scene = scene.file;
  report->device = context.deviceName();
  report->width = scene.camera.width;
  report->height = scene.camera.height;
  report->subdivide = scene.subdivide;
  report->sort = scene.sort;
  report->color = scene.color;
  report->cycles = scene.cycles;
  report->maxError = scene.maxError;
}

}  // namespace

FrameReport benchFrames(gpu::Context& context, GpuRenderer& renderer, const Scene& scene, ColorMethod color,
                        const BenchOptions& options) {
  const int frames = options.frames;
  FrameReport report;
  describe(&report, context, scene);
  report.color = color;
  report.frames = frames;
  report.threads = renderer.threads();
  GpuFrameStats stats;
  renderer.render(scene.camera, color, false, &stats, nullptr);
  report.home = stats.view;
  report.homeSortPasses = stats.sortPasses;
  for (int k = 1; k < options.warmups; ++k) renderer.render(scene.camera, color, false, &stats, nullptr);
  const uint64_t warmAllocations = stats.view.poolAllocations;
  std::vector<GpuFrameTimings> timed;
  std::vector<double> floors, subdivided, restored;
  for (int frame = 0; frame < frames; ++frame) {
    GpuFrameTimings t, f;
    renderer.render(orbitCamera(scene.camera, 2.0 * frame), color, false, &stats, &t);
    subdivided.push_back(double(stats.view.subdivided));
    restored.push_back(double(stats.view.restored));
    renderer.renderFloor(false, &f);
    timed.push_back(t);
    floors.push_back(f.total);
  }
  report.last = stats;
  report.median = medianTimings(timed);
  report.floor = median(floors);
  report.subdividedPerFrame = median(subdivided);
  report.restoredPerFrame = median(restored);
  report.allocationsWhileTimed = stats.view.poolAllocations - warmAllocations;
  report.warpedQuadsSplit = renderer.warpedQuadSlots();
  if (!options.pipelined) return report;
  // Pipelined (DESIGN.md §2): the CPU builds frame N+1 while the GPU
  // renders frame N; the period between consecutive finishes.
  std::vector<double> periods;
  Timer sinceLast;
  for (int frame = 0; frame <= frames; ++frame) {
    if (frame < frames) renderer.submit(orbitCamera(scene.camera, 2.0 * frame), color);
    if (frame == 0) continue;
    renderer.finish(nullptr, nullptr);
    if (frame > 1) periods.push_back(sinceLast.elapsedMs());
    sinceLast.restart();
  }
  report.pipelined = median(periods);
  return report;
}

FrameReport singleFrame(const gpu::Context& context, const Scene& scene, const GpuFrameStats& stats,
                        const GpuFrameTimings& timings, int threads) {
  FrameReport report;
  describe(&report, context, scene);
  report.frames = 1;
  report.threads = threads;
  report.median = timings;
  report.home = stats.view;
  report.homeSortPasses = stats.sortPasses;
  report.last = stats;
  return report;
}

std::map<std::string, std::pair<uint64_t, uint64_t>> cellsByType(const RenderSetup& setup, const Camera& camera) {
  std::map<std::string, std::pair<uint64_t, uint64_t>> perType;
  CellFrameBuilder builder(setup.renderMesh, setup.scalar, setup.subdivide, setup.sort, setup.warpTolerance);
  builder.setCycles(setup.cycles);
  CellFrame frame;
  builder.build(camera, setup.color, &frame);
  const std::vector<uint32_t> triangles = countTrianglesOnCpu(frame);
  for (size_t k = 0; k < frame.drawn.size(); ++k) {
    const uint32_t n = frame.cell(k).info.x;
    const char* name = n == 4 ? "tetra" : n == 5 ? "pyramid" : n == 6 ? "wedge" : "hexahedron";
    ++perType[name].first;
    perType[name].second += triangles[k];
  }
  return perType;
}

nlohmann::ordered_json frameReportJson(const FrameReport& r) {
  const GpuFrameTimings& m = r.median;
  const GpuFrameStats& s = r.last;
  const FrameViewStats& home = r.home;
  nlohmann::ordered_json j;
  j["scene"] = r.scene;
  j["device"] = r.device;
  j["width"] = r.width;
  j["height"] = r.height;
  j["frames"] = r.frames;
  j["threads"] = r.threads;
  j["subdivide"] = methodName(r.subdivide);
  j["sort"] = methodName(r.sort);
  j["color"] = methodName(r.color);
  j["cycles"] = methodName(r.cycles);
  j["frame_ms"] = {{"view", m.view}, {"sort", m.sort},   {"upload", m.upload},
                   {"gpu", m.gpu},   {"total", m.total}, {"pipelined", r.pipelined}};
  j["sort_parts_ms"] = {{"graph", m.sortParts.graph},
                        {"centroid", m.sortParts.centroid},
                        {"gaps", m.sortParts.gaps},
                        {"order", m.sortParts.order},
                        {"gather", m.sortParts.gather}};
  j["shader_ms"] = {{"count", m.count}, {"scan", m.scan}, {"write", m.write}, {"raster", m.raster}};
  j["floor_ms"] = r.floor;
  j["total_over_floor"] = r.floor > 0 ? m.total / r.floor : 0.0;
  j["cells"] = s.cells;
  j["problem_faces"] = home.problemFaces;
  j["problem_cells"] = home.problemCells;
  j["fold_conflict_cells"] = home.foldConflictCells;
  j["cycle_cells"] = home.cycleCells;
  j["sort_passes"] = r.homeSortPasses;
  j["always_subdivided"] = home.alwaysSubdivided;
  j["subdivided_cells"] = home.subdividedCells;
  j["pool_cells"] = home.poolCells;
  j["subdivided_per_frame"] = r.subdividedPerFrame;
  j["restored_per_frame"] = r.restoredPerFrame;
  j["pool_allocations_while_timed"] = r.allocationsWhileTimed;
  j["exact_arrows"] = home.exactArrows;
  j["sort_edges"] = s.sortEdges;
  j["cycles_broken"] = s.cycleBreaks;
  j["gap_edges"] = s.gapEdges;
  j["exterior_fragments"] = s.exteriorFragments;
  j["drawn_cells"] = s.drawnCells;
  j["triangles"] = s.triangles;
  j["clipped_near_plane"] = s.clippedNearPlane;
  j["culled_near_plane"] = s.culledNearPlane;
  j["overflow_cells"] = s.overflowCells;
  j["warped_quads_split"] = r.warpedQuadsSplit;
  j["cells_by_shader"] = {{"tetra", s.tetraCells}, {"hex_by_class", s.hexByClassCells}, {"general", s.generalCells}};
  j["tetrahedralized_cells"] = s.tetrahedralizedCells;
  j["sorted_cells"] = s.sortedCells;
  j["raster_draws"] = s.rasterDraws;
  if (r.subdivide == SubdivideMode::Auto)
    j["auto_subdivide"] = {{"max_error", r.maxError},
                           {"kept_whole_cells", s.view.autoKeptWhole},
                           {"estimate", s.view.autoKeptEstimate}};
  if (r.color == ColorMethod::Auto)
    j["auto"] = {{"max_error", r.maxError},
                 {"pixel_exact_cells", s.autoColor.exactCells},
                 {"thick_exact_cells", s.autoColor.thickCells},
                 {"estimate", s.autoColor.estimate},
                 {"thick_exact_estimate", s.autoColor.thickEstimate}};
  j["arrows_kept"] = s.view.planes > 0 ? double(s.view.planesKept) / double(s.view.planes) : 0.0;
  nlohmann::ordered_json types = nlohmann::ordered_json::object();
  for (const auto& [name, counts] : r.cellsByType)
    types[name] = {{"cells", counts.first},
                   {"triangles_per_cell", counts.first ? double(counts.second) / double(counts.first) : 0.0}};
  j["cells_by_type"] = types;
  return j;
}

}  // namespace cellproj
