// `cellproj bench SCENE.toml [--frames N] [--threads N] [--json] [--floor] [--set key=value]... [--device NAME]`
// Orbits the camera about look_at (around `up`, 2 degrees a frame) and
// reports the median per stage (DESIGN.md §5). `total` runs from the start
// of the frame's CPU work to its fence; nothing is read back. The floor is
// the same triangles drawn again with trivial shaders and no compute.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/core/thread_pool.h"
#include "engine/core/timer.h"
#include "engine/gpu/context.h"
#include "engine/io/scene.h"
#include "engine/render/cell_frame.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

namespace {

template <class Mode>
const char* name(Mode mode) {
  return methodName(mode).data();  // the tables' names are literals: NUL-terminated
}

}  // namespace

int runBench(const std::vector<std::string>& args) {
  const std::string command = "cellproj bench";
  std::string scenePath, device;
  std::vector<std::string> overrides;
  int frames = 20;
  int threads = ThreadPool::hardwareThreads();
  bool json = false;
  for (size_t k = 0; k < args.size(); ++k) {
    const std::string& arg = args[k];
    auto value = [&](const char* what) -> std::string {
      if (k + 1 >= args.size()) throw InputError(command, "command line", concat(arg, " needs ", what));
      return args[++k];
    };
    if (arg == "--frames") {
      frames = int(parseIntOption(command, "--frames", value("a frame count"), 1, 100000));
    } else if (arg == "--threads") {
      threads = int(parseIntOption(command, "--threads", value("a thread count"), 1, 256));
    } else if (arg == "--json") {
      json = true;
    } else if (arg == "--floor") {
      // The floor is always measured; the flag is accepted for scripts.
    } else if (arg == "--set") {
      overrides.push_back(value("key=value"));
    } else if (arg == "--device") {
      device = value("a device name");
    } else if (arg.rfind("-", 0) == 0) {
      throw InputError(command, "command line", concat("unknown option '", arg, "'"));
    } else if (scenePath.empty()) {
      scenePath = arg;
    } else {
      throw InputError(command, "command line", concat("unexpected argument '", arg, "'"));
    }
  }
  if (scenePath.empty()) throw InputError(command, "command line", "bench needs a SCENE.toml");
  const Scene scene = loadScene(scenePath, overrides);
  checkRenderSettings(scene);
  gpu::ContextOptions options;
  options.deviceName = device;
  gpu::Context context(options);
  SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  std::fprintf(stderr, "cellproj: device %s\n", context.describeDevice().c_str());
  GpuRenderer renderer(context, setup.renderMesh, setup.scalar, setup.transfer, scene.camera.width, scene.camera.height,
                       setup.subdivide, setup.sort, setup.warpTolerance);
  renderer.setThreads(threads);
  renderer.setCycles(setup.cycles);
  if (const std::string warning = sortWarning(scene, renderer); !warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());

  // Triangles per cell type, from the CPU twin of the compute stage on the
  // first frame's view (the GPU computes the same counts).
  std::map<std::string, std::pair<uint64_t, uint64_t>> perType;  // type -> (cells, triangles)
  {
    CellFrameBuilder builder(setup.renderMesh, setup.scalar, setup.subdivide, setup.sort, setup.warpTolerance);
    builder.setCycles(setup.cycles);
    CellFrame frame;
    builder.build(scene.camera, setup.color, &frame);
    const std::vector<uint32_t> triangles = countTrianglesOnCpu(frame);
    for (size_t k = 0; k < frame.drawn.size(); ++k) {
      const uint32_t n = frame.cell(k).info.x;
      const char* name = n == 4 ? "tetra" : n == 5 ? "pyramid" : n == 6 ? "wedge" : "hexahedron";
      ++perType[name].first;
      perType[name].second += triangles[k];
    }
  }

  std::vector<double> view, sort, upload, gpuMs, total, floorMs, countMs, scanMs, writeMs, rasterMs;
  std::vector<double> sortGraph, sortCentroid, sortGaps, sortOrder, sortGather;
  GpuFrameStats stats;
  // Two frames to warm up (pipelines, buffer growth: the frames alternate
  // between two slots, and the builder between two record arrays), not
  // counted; the view statistics are the scene camera's.
  renderer.render(scene.camera, setup.color, false, &stats, nullptr);
  const FrameViewStats home = stats.view;
  const uint32_t homeSortPasses = stats.sortPasses;
  renderer.render(scene.camera, setup.color, false, &stats, nullptr);
  const uint64_t warmAllocations = stats.view.poolAllocations;
  std::vector<double> subdivided, restored;
  for (int frame = 0; frame < frames; ++frame) {
    GpuFrameTimings t, f;
    renderer.render(orbitCamera(scene.camera, 2.0 * frame), setup.color, false, &stats, &t);
    subdivided.push_back(double(stats.view.subdivided));
    restored.push_back(double(stats.view.restored));
    renderer.renderFloor(false, &f);
    view.push_back(t.view);
    sort.push_back(t.sort);
    sortGraph.push_back(t.sortParts.graph);
    sortCentroid.push_back(t.sortParts.centroid);
    sortGaps.push_back(t.sortParts.gaps);
    sortOrder.push_back(t.sortParts.order);
    sortGather.push_back(t.sortParts.gather);
    upload.push_back(t.upload);
    gpuMs.push_back(t.gpu);
    total.push_back(t.total);
    floorMs.push_back(f.total);
    countMs.push_back(t.count);
    scanMs.push_back(t.scan);
    writeMs.push_back(t.write);
    rasterMs.push_back(t.raster);
  }
  // Pipelined (DESIGN.md §2): the CPU builds frame N+1 while the GPU
  // renders frame N; the period between consecutive finishes.
  std::vector<double> periods;
  {
    Timer sinceLast;
    for (int frame = 0; frame <= frames; ++frame) {
      if (frame < frames) renderer.submit(orbitCamera(scene.camera, 2.0 * frame), setup.color);
      if (frame == 0) continue;
      renderer.finish(nullptr, nullptr);
      if (frame > 1) periods.push_back(sinceLast.elapsedMs());
      sinceLast.restart();
    }
  }
  const double floorMedian = median(floorMs), totalMedian = median(total);
  if (json) {
    std::printf("{\"scene\": \"%s\", \"device\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": %d, \"threads\": %d, "
                "\"subdivide\": \"%s\", \"sort\": \"%s\", \"color\": \"%s\", \"cycles\": \"%s\", "
                "\"frame_ms\": {\"view\": %.3f, \"sort\": %.3f, \"upload\": %.3f, \"gpu\": %.3f, \"total\": %.3f, "
                "\"pipelined\": %.3f}, "
                "\"sort_parts_ms\": {\"graph\": %.3f, \"centroid\": %.3f, \"gaps\": %.3f, \"order\": %.3f, "
                "\"gather\": %.3f}, "
                "\"shader_ms\": {\"count\": %.3f, \"scan\": %.3f, \"write\": %.3f, \"raster\": %.3f}, "
                "\"floor_ms\": %.3f, \"total_over_floor\": %.3f, \"cells\": %llu, \"problem_faces\": %llu, "
                "\"problem_cells\": %llu, \"fold_conflict_cells\": %llu, \"cycle_cells\": %llu, \"sort_passes\": %u, "
                "\"always_subdivided\": %llu, \"subdivided_cells\": %llu, "
                "\"pool_cells\": %llu, \"subdivided_per_frame\": %.1f, \"restored_per_frame\": %.1f, "
                "\"pool_allocations_while_timed\": %llu, \"exact_arrows\": %llu, \"sort_edges\": %llu, "
                "\"cycles_broken\": %llu, \"gap_edges\": %llu, \"exterior_fragments\": %llu, "
                "\"drawn_cells\": %llu, \"triangles\": %llu, \"clipped_near_plane\": %llu, \"culled_near_plane\": %llu, "
                "\"overflow_cells\": %llu, \"warped_quads_split\": %llu, ",
                scenePath.c_str(), context.deviceName().c_str(), scene.camera.width, scene.camera.height, frames,
                renderer.threads(), name(scene.subdivide), name(scene.sort), name(scene.color),
                name(scene.cycles), median(view), median(sort),
                median(upload), median(gpuMs), totalMedian, median(periods), median(sortGraph), median(sortCentroid),
                median(sortGaps), median(sortOrder), median(sortGather), median(countMs), median(scanMs), median(writeMs),
                median(rasterMs), floorMedian, floorMedian > 0 ? totalMedian / floorMedian : 0.0,
                (unsigned long long)sceneMesh.loaded.mesh.cellCount(), (unsigned long long)home.problemFaces,
                (unsigned long long)home.problemCells, (unsigned long long)home.foldConflictCells,
                (unsigned long long)home.cycleCells, homeSortPasses, (unsigned long long)home.alwaysSubdivided,
                (unsigned long long)home.subdividedCells, (unsigned long long)home.poolCells, median(subdivided),
                median(restored), (unsigned long long)(stats.view.poolAllocations - warmAllocations),
                (unsigned long long)home.exactArrows, (unsigned long long)stats.sortEdges,
                (unsigned long long)stats.cycleBreaks, (unsigned long long)stats.gapEdges,
                (unsigned long long)stats.exteriorFragments, (unsigned long long)stats.drawnCells, (unsigned long long)stats.triangles,
                (unsigned long long)stats.clippedNearPlane, (unsigned long long)stats.culledNearPlane,
                (unsigned long long)stats.overflowCells, (unsigned long long)renderer.warpedQuadSlots());
    std::printf("\"cells_by_shader\": {\"tetra\": %llu, \"hex_by_class\": %llu, \"general\": %llu}, "
                "\"tetrahedralized_cells\": %llu, \"sorted_cells\": %llu, \"arrows_kept\": %.4f, \"cells_by_type\": {",
                (unsigned long long)stats.tetraCells, (unsigned long long)stats.hexByClassCells,
                (unsigned long long)stats.generalCells, (unsigned long long)stats.tetrahedralizedCells,
                (unsigned long long)stats.sortedCells,
                stats.view.planes > 0 ? double(stats.view.planesKept) / double(stats.view.planes) : 0.0);
    bool first = true;
    for (auto& [name, counts] : perType) {
      std::printf("%s\"%s\": {\"cells\": %llu, \"triangles_per_cell\": %.3f}", first ? "" : ", ", name.c_str(),
                  (unsigned long long)counts.first, counts.first ? double(counts.second) / double(counts.first) : 0.0);
      first = false;
    }
    std::printf("}}\n");
  } else {
    std::printf("%s: %d frames at %dx%d on %s\n", scenePath.c_str(), frames, scene.camera.width, scene.camera.height,
                context.deviceName().c_str());
    std::printf("median ms: view %.2f, sort %.2f, upload %.2f, gpu %.2f, total %.2f; floor %.2f (total/floor %.2f); "
                "pipelined %.2f a frame\n",
                median(view), median(sort), median(upload), median(gpuMs), totalMedian, floorMedian,
                floorMedian > 0 ? totalMedian / floorMedian : 0.0, median(periods));
    std::printf("shaders (GPU timestamps): count %.2f, scan %.2f, write %.2f, raster %.2f\n", median(countMs),
                median(scanMs), median(writeMs), median(rasterMs));
    std::printf("scene camera: %llu problem faces, %llu problem cells, %llu pool cells\n",
                (unsigned long long)home.problemFaces, (unsigned long long)home.problemCells,
                (unsigned long long)home.poolCells);
    std::printf("cells %llu, drawn %llu, triangles %llu, clipped at the near plane %llu, behind it %llu\n",
                (unsigned long long)stats.cells, (unsigned long long)stats.drawnCells,
                (unsigned long long)stats.triangles, (unsigned long long)stats.clippedNearPlane,
                (unsigned long long)stats.culledNearPlane);
  }
  return 0;
}

}  // namespace cellproj
