// Benchmarks of the CPU reference (not tests): the default twisted shell at
// 641x465 with both truths. Run: build/tests/bench_reference
// (BM_..Shell/N: N threads; the figure includes building the tetrahedra,
// face topology and BVH, as a render does).
#include <benchmark/benchmark.h>

#include "engine/io/scene.h"
#include "engine/reference/scene_reference.h"

namespace {

const cellproj::Scene& defaultScene() {
  static const cellproj::Scene scene =
      cellproj::loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  return scene;
}

// One render of the shell with `truth` on state.range(0) threads.
void referenceTwistedShell(benchmark::State& state, const char* truth) {
  const cellproj::Scene& scene = defaultScene();
  const cellproj::LoadedMesh loaded = cellproj::loadSceneMesh(scene);
  cellproj::ReferenceOptions options;
  options.threads = int(state.range(0));
  uint64_t segments = 0;
  for (auto _ : state) {
    cellproj::ReferenceStats stats;
    cellproj::Image image = cellproj::renderSceneReference(scene, loaded.mesh, truth, options, &stats);
    benchmark::DoNotOptimize(image.pixels.data());
    segments = stats.segments;
  }
  state.counters["segments"] = double(segments);
}

void BM_LinearReferenceTwistedShell(benchmark::State& state) { referenceTwistedShell(state, "linear"); }
BENCHMARK(BM_LinearReferenceTwistedShell)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_TrilinearReferenceTwistedShell(benchmark::State& state) { referenceTwistedShell(state, "trilinear"); }
BENCHMARK(BM_TrilinearReferenceTwistedShell)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
