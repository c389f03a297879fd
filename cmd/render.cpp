// `cellproj render SCENE.toml -o OUT.{png,exr} [--set key=value]...
//  [--reference [linear|trilinear]] [--threads N] [--compare REF.exr [--diff DIFF.png]]`
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/io/image_io.h"
#include "engine/io/scene.h"
#include "engine/gpu/context.h"
#include "engine/reference/scene_reference.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

namespace {

// `--compare REF.exr [--diff DIFF.png]`: the error of the image just made
// against a reference image of the same size, one line on stdout; the
// difference image (grey: 64 x the largest channel error, so 1/255 is a
// quarter grey) where asked.
struct Comparison {
  std::string reference, difference;
};

void printComparison(const Comparison& compare, const Image& image) {
  if (compare.reference.empty()) return;
  const Image truth = readImage(compare.reference);
  if (truth.width != image.width || truth.height != image.height)
    throw InputError(compare.reference, "--compare",
                     concat("is ", truth.width, "x", truth.height, ", the image is ", image.width, "x", image.height));
  const ImageErrors e = compareImages(image, truth);
  std::printf("compare %s: mean %.3e, max %.4f at pixel (%d, %d), %.2f%% of pixels over 1/255\n",
              compare.reference.c_str(), e.mean, e.max, e.maxX, e.maxY, 100.0 * e.fractionOver);
  if (!compare.difference.empty()) writeImage(compare.difference, differenceImage(image, truth, 64.0), Vec3(0.0));
}

int renderOnGpu(const Scene& scene, const std::string& output, const std::string& device, const Comparison& compare) {
  checkRenderSettings(scene);
  Timer timer;
  // The device first: a --device that matches nothing is bad input, told
  // before any work.
  gpu::ContextOptions options;
  options.deviceName = device;
  gpu::Context context(options);
  SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  std::fprintf(stderr, "%s: %s\n", scene.file.c_str(), geometrySummary(sceneMesh.loaded, sceneMesh.report).c_str());
  RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  std::fprintf(stderr, "cellproj: device %s\n", context.describeDevice().c_str());
  const std::unique_ptr<GpuRenderer> made = makeRenderer(context, setup, scene.camera.width, scene.camera.height);
  GpuRenderer& renderer = *made;
  if (const std::string warning = sortWarning(scene, renderer); !warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  GpuFrameStats stats;
  GpuFrameTimings timings;
  const Image image = renderer.render(scene.camera, setup.color, true, &stats, &timings);
  writeImage(output, image, scene.background);
  printComparison(compare, image);
  std::fprintf(stderr,
               "%s: %dx%d, %llu mesh cells, %llu problem cells, %llu pool cells drawn, %llu triangles, frame %.1f ms "
               "(total %.0f ms)\n",
               output.c_str(), image.width, image.height, (unsigned long long)stats.cells,
               (unsigned long long)stats.view.problemCells, (unsigned long long)stats.drawnCells,
               (unsigned long long)stats.triangles, timings.total, timer.elapsedMs());
  if (setup.color == ColorMethod::Auto)
    std::fprintf(stderr, "%s: color auto, max_error %g: %llu cells pixel-exact, %llu thick-exact, estimate %.3g (all thick-exact %.3g), %llu draws\n",
                 output.c_str(), setup.maxError, (unsigned long long)stats.autoColor.exactCells,
                 (unsigned long long)stats.autoColor.thickCells, stats.autoColor.estimate, stats.autoColor.thickEstimate,
                 (unsigned long long)stats.rasterDraws);
  if (stats.clippedNearPlane)
    std::fprintf(stderr, "%s: %llu tetrahedra clipped at the near plane (camera.near = %g)\n", output.c_str(),
                 (unsigned long long)stats.clippedNearPlane, scene.camera.nearDepth);
  for (const std::string& message : context.validationMessages()) std::fprintf(stderr, "validation: %s\n", message.c_str());
  return context.validationMessages().empty() ? 0 : 1;
}

}  // namespace

int runRender(const std::vector<std::string>& args) {
  const std::string command = "cellproj render";
  std::string scenePath, output, truth, device;
  MeshChoice choice;
  Comparison compare;
  bool reference = false;
  int threads = 0;
  std::vector<std::string> overrides;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("-o")) {
      output = reader.value("an output file");
    } else if (reader.sceneOption(&overrides, &device)) {
    } else if (reader.is("--compare")) {
      compare.reference = reader.value("a reference image (.exr)");
    } else if (reader.is("--diff")) {
      compare.difference = reader.value("a difference image (.png or .exr)");
    } else if (reader.meshOption(&choice)) {
    } else if (reader.is("--threads")) {
      threads = int(reader.integer("a thread count", 1, 1024));
    } else if (reader.is("--reference")) {
      reference = true;
      truth = "linear";
      // Its truth is optional: the next argument, unless it is the scene
      // (a .toml, or a mesh file that exists).
      if (const std::string* next = reader.peekValue();
          next && next->find(".toml") == std::string::npos && !std::filesystem::is_regular_file(*next))
        truth = reader.value("a truth");
    } else {
      reader.positional(&scenePath);
    }
  }
  if (scenePath.empty()) throw InputError(command, "command line", "render needs a SCENE.toml or a mesh file");
  if (output.empty()) throw InputError(command, "command line", "render needs -o OUT.png or OUT.exr");
  const Scene scene = loadSceneOrMesh(scenePath, overrides, choice);
  const std::string extension = output.size() > 4 ? output.substr(output.size() - 4) : "";
  if (extension != ".png" && extension != ".exr") throw InputError(output, "", "output must end in .exr or .png");
  const std::string& ref = compare.reference;
  if (!ref.empty() && (ref.size() < 4 || ref.substr(ref.size() - 4) != ".exr"))
    throw InputError(ref, "--compare", "the reference image must be an .exr (linear, premultiplied)");
  if (!compare.difference.empty() && ref.empty()) throw InputError(command, "command line", "--diff needs --compare");
  if (!reference) return renderOnGpu(scene, output, device, compare);
  if (truth != "linear" && truth != "trilinear")
    throw InputError(command, "--reference " + truth, "unknown truth (linear or trilinear)");
  Timer timer;
  SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  std::fprintf(stderr, "%s: %s\n", scenePath.c_str(), geometrySummary(sceneMesh.loaded, sceneMesh.report).c_str());
  ReferenceOptions options;
  options.threads = threads;
  options.progress = isatty(STDERR_FILENO);
  ReferenceStats stats;
  const Image image = renderSceneReference(scene, sceneMesh.loaded.mesh, truth, options, &stats);
  writeImage(output, image, scene.background);
  printComparison(compare, image);
  std::fprintf(stderr, "%s: %s reference, %dx%d, %llu segments, %.0f ms (total %.0f ms)\n", output.c_str(), truth.c_str(),
               image.width, image.height, (unsigned long long)stats.segments, stats.milliseconds, timer.elapsedMs());
  if (stats.lostRays) std::fprintf(stderr, "%s: warning: %llu rays lost their walk\n", output.c_str(), (unsigned long long)stats.lostRays);
  return 0;
}

}  // namespace cellproj
