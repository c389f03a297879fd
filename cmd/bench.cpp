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
#include "engine/render/frame_report.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

int runBench(const std::vector<std::string>& args) {
  const std::string command = "cellproj bench";
  std::string scenePath, device;
  std::vector<std::string> overrides;
  int frames = 20;
  int threads = ThreadPool::hardwareThreads();
  bool json = false;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("--frames"))
      frames = int(reader.integer("a frame count", 1, 100000));
    else if (reader.is("--threads"))
      threads = int(reader.integer("a thread count", 1, 256));
    else if (reader.is("--json"))
      json = true;
    else if (reader.is("--floor"))
      continue;  // the floor is always measured; the flag is accepted for scripts
    else if (!reader.sceneOption(&overrides, &device))
      reader.positional(&scenePath);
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
  const std::unique_ptr<GpuRenderer> made = makeRenderer(context, setup, scene.camera.width, scene.camera.height);
  GpuRenderer& renderer = *made;
  renderer.setThreads(threads);
  if (const std::string warning = sortWarning(scene, renderer); !warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());

  FrameReport report = benchFrames(context, renderer, scene, setup.color, {.frames = frames});
  report.scene = scenePath;
  report.cellsByType = cellsByType(setup, scene.camera);
  const GpuFrameTimings& m = report.median;
  const GpuFrameStats& stats = report.last;
  if (json) {
    std::printf("%s\n", frameReportJson(report).dump().c_str());
  } else {
    std::printf("%s: %d frames at %dx%d on %s\n", scenePath.c_str(), frames, scene.camera.width, scene.camera.height,
                context.deviceName().c_str());
    std::printf("median ms: view %.2f, sort %.2f, upload %.2f, gpu %.2f, total %.2f; floor %.2f (total/floor %.2f); "
                "pipelined %.2f a frame\n",
                m.view, m.sort, m.upload, m.gpu, m.total, report.floor, report.floor > 0 ? m.total / report.floor : 0.0,
                report.pipelined);
    std::printf("shaders (GPU timestamps): count %.2f, scan %.2f, write %.2f, raster %.2f\n", m.count, m.scan, m.write,
                m.raster);
    std::printf("scene camera: %llu problem faces, %llu problem cells, %llu pool cells\n",
                (unsigned long long)report.home.problemFaces, (unsigned long long)report.home.problemCells,
                (unsigned long long)report.home.poolCells);
    std::printf("cells %llu, drawn %llu, triangles %llu, clipped at the near plane %llu, behind it %llu\n",
                (unsigned long long)stats.cells, (unsigned long long)stats.drawnCells,
                (unsigned long long)stats.triangles, (unsigned long long)stats.clippedNearPlane,
                (unsigned long long)stats.culledNearPlane);
  }
  return 0;
}

}  // namespace cellproj
