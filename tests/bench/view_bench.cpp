// Benchmarks of the per-frame view and pool update (not tests): the view
// state's arrows and problem cells, then the pool, while the camera orbits
// 2 degrees a frame (issue targets: <= 2 ms at 19,000 cells, <= 100 ms at
// about a million). Run: build/tests/bench_view
// BM_ViewUpdate/N/T: the twisted shell with N times the default cells along
// each of two axes (1: 19,000; 7: 931,000). BM_FrameBuild/N/T: the whole CPU
// half of a frame (camera-space points, view, pool, records, sort) on T
// threads.
// BM_Sort/N/S/M: the sort stage (counter sort_ms, the median frame) of
// centroid (S 0), mpvo (S 1), mpvonc (S 2) and sxmpvo (S 3, at 641x465)
// over the pool of `problem` (M 0) or `tets` (M 1).
#include <benchmark/benchmark.h>

#include <algorithm>

#include "engine/io/generators.h"
#include "engine/render/cell_frame.h"
#include "engine/view/cell_pool.h"
#include "engine/view/view_state.h"
#include "transfer_table.h"

namespace {

using namespace cellproj;

Camera shellCamera() {
  Camera camera;
  camera.eye = {8.5217, 3.1342, 3.9404};
  camera.lookAt = {-0.0368, 0.0191, 1.5};
  camera.fovYDeg = 30;
  camera.width = 641;
  camera.height = 465;
  return camera;
}

LoadedMesh shell(int scale) {
  TwistedShellParams params;
  params.cells = {38 * scale, 25 * scale, 20};
  return makeTwistedShell(params);
}

void BM_ViewUpdate(benchmark::State& state) {
  const LoadedMesh mesh = shell(int(state.range(0)));
  const FaceTopology topology = buildFaceTopology(mesh.mesh);
  ViewState view(mesh.mesh, topology);
  ThreadPool threads(int(state.range(1)));
  CellPool pool(mesh.mesh, mesh.mesh.cellCount() / 4 + 16);
  const Camera camera = shellCamera();
  // The first frame subdivides every problem cell.
  view.update(camera);
  pool.update(view.problemCells());
  int frame = 1;
  uint64_t changed = 0, problems = 0, exact = 0, planes = 0, kept = 0;
  for (auto _ : state) {
    view.update(orbitCamera(camera, 2.0 * frame++), &threads);
    planes += view.stats().planes;
    kept += view.stats().planesKept;
    const PoolUpdate update = pool.update(view.problemCells());
    changed += update.subdivided + update.restored;
    problems += view.stats().problemCells;
    exact += view.stats().exactFallbacks;
  }
  state.counters["cells"] = double(mesh.mesh.cellCount());
  const double frames = double(frame - 1);
  state.counters["problem_cells"] = double(problems) / frames;
  state.counters["changed_per_frame"] = double(changed) / frames;
  state.counters["exact_arrows_per_frame"] = double(exact) / frames;
  state.counters["pool_allocations"] = double(pool.allocations());
  state.counters["arrows_kept"] = planes > 0 ? double(kept) / double(planes) : 0.0;
}
// BM_ViewUpdate/N/T: on T threads (the pool update stays serial).
BENCHMARK(BM_ViewUpdate)
    ->Args({1, 1})
    ->Args({3, 1})
    ->Args({7, 1})
    ->Args({7, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

void BM_FrameBuild(benchmark::State& state) {
  const LoadedMesh mesh = shell(int(state.range(0)));
  CellFrameBuilder builder(mesh.mesh, std::vector<double>(mesh.mesh.pointCount(), 0.5), SubdivideMode::Problem);
  builder.setThreads(int(state.range(1)));
  CellFrame frame;
  const Camera camera = shellCamera();
  // The first frame subdivides every problem cell and grows the buffers;
  // the second grows the other half of each pair the builder and the frame
  // swap (records, drawn order), which took 230-310 ms at 931,000 cells
  // and, timed, added 17 ms to the mean of 16 frames.
  builder.build(camera, ColorMethod::ThickExact, &frame);
  builder.build(orbitCamera(camera, 2.0), ColorMethod::ThickExact, &frame);
  int n = 2;
  double viewMs = 0, sortMs = 0;
  CellFrame::ViewParts parts;
  CellFrame::SortParts sortParts;
  for (auto _ : state) {
    builder.build(orbitCamera(camera, 2.0 * n++), ColorMethod::ThickExact, &frame);
    viewMs += frame.viewMs;
    sortMs += frame.sortMs;
    parts.points += frame.viewParts.points;
    parts.view += frame.viewParts.view;
    parts.pool += frame.viewParts.pool;
    parts.records += frame.viewParts.records;
    parts.depths += frame.viewParts.depths;
    sortParts.centroid += frame.sortParts.centroid;
    sortParts.gather += frame.sortParts.gather;
  }
  const double frames = double(n - 2);
  state.counters["points_ms"] = parts.points / frames;
  state.counters["arrows_ms"] = parts.view / frames;
  state.counters["pool_ms"] = parts.pool / frames;
  state.counters["records_ms"] = parts.records / frames;
  state.counters["depths_ms"] = parts.depths / frames;
  state.counters["centroid_ms"] = sortParts.centroid / frames;
  state.counters["gather_ms"] = sortParts.gather / frames;
  state.counters["pool_cells"] = double(frame.view.poolCells);
  state.counters["unclassed"] = double(frame.tetrahedralizedCells);
  state.counters["drawn"] = double(frame.drawn.size());
  state.counters["whole"] = double(frame.otherCells);
  state.counters["view_ms"] = viewMs / frames;
  state.counters["sort_ms"] = sortMs / frames;
}
// BM_FrameBuild/N/T: T threads (CellFrameBuilder::setThreads).
BENCHMARK(BM_FrameBuild)
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({7, 1})
    ->Args({7, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// The sort stage alone (frame.sortMs) for each sort, the pool as `problem`
// or `tets` makes it: state.range(0) scales the shell as above,
// state.range(1): 0 centroid, 1 mpvo, 2 mpvonc, 3 sxmpvo; state.range(2):
// 0 problem, 1 tets, 2 none (whole cells: a pool with cycles, the graph
// sorts' cycle breaks), 3 problem with `cycles = break` (one sort).
void BM_Sort(benchmark::State& state) {
  const LoadedMesh mesh = shell(int(state.range(0)));
  const SortMode sorts[4] = {SortMode::Centroid, SortMode::Mpvo, SortMode::Mpvonc, SortMode::Sxmpvo};
  const SortMode sort = sorts[state.range(1)];
  const SubdivideMode modes[4] = {SubdivideMode::Problem, SubdivideMode::Tets, SubdivideMode::None,
                                  SubdivideMode::Problem};
  const SubdivideMode mode = modes[state.range(2)];
  CellFrameBuilder builder(mesh.mesh, std::vector<double>(mesh.mesh.pointCount(), 0.5), mode, sort);
  if (state.range(2) == 3) builder.setCycles(CycleMode::Break);
  CellFrame frame;
  const Camera camera = shellCamera();
  // Two frames grow both halves of the swapped buffers (BM_FrameBuild).
  builder.build(camera, ColorMethod::ThickExact, &frame);
  builder.build(orbitCamera(camera, 2.0), ColorMethod::ThickExact, &frame);
  int n = 2;
  std::vector<double> sortMs, graph, centroid, gapMs, order, gather;
  uint64_t cycles = 0, gaps = 0, fragments = 0, passes = 0, cycleCells = 0, changed = 0;
  std::vector<double> viewMs, poolMs, recordsMs;
  for (auto _ : state) {
    builder.build(orbitCamera(camera, 2.0 * n++), ColorMethod::ThickExact, &frame);
    sortMs.push_back(frame.sortMs);
    viewMs.push_back(frame.viewMs);
    poolMs.push_back(frame.viewParts.pool);
    recordsMs.push_back(frame.viewParts.records);
    passes += frame.sortPasses;
    cycleCells += frame.view.cycleCells;
    changed += frame.view.subdivided + frame.view.restored;
    graph.push_back(frame.sortParts.graph);
    centroid.push_back(frame.sortParts.centroid);
    gapMs.push_back(frame.sortParts.gaps);
    order.push_back(frame.sortParts.order);
    gather.push_back(frame.sortParts.gather);
    cycles += frame.cycleBreaks;
    gaps += frame.gapEdges;
    fragments += frame.exteriorFragments;
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double frames = double(n - 2);
  state.counters["sort_ms"] = median(sortMs);
  state.counters["view_ms"] = median(viewMs);
  state.counters["pool_ms"] = median(poolMs);
  state.counters["records_ms"] = median(recordsMs);
  state.counters["passes"] = double(passes) / frames;
  state.counters["cycle_cells"] = double(cycleCells) / frames;
  state.counters["changed"] = double(changed) / frames;
  state.counters["graph_ms"] = median(graph);
  state.counters["centroid_ms"] = median(centroid);
  state.counters["gaps_ms"] = median(gapMs);
  state.counters["order_ms"] = median(order);
  state.counters["gather_ms"] = median(gather);
  state.counters["pool_cells"] = double(frame.view.poolCells);
  state.counters["unclassed"] = double(frame.tetrahedralizedCells);
  state.counters["drawn"] = double(frame.drawn.size());
  state.counters["whole"] = double(frame.otherCells);
  state.counters["cycle_breaks"] = double(cycles) / frames;
  state.counters["gap_edges"] = double(gaps) / frames;
  state.counters["fragments"] = double(fragments) / frames;
}
BENCHMARK(BM_Sort)
    ->ArgsProduct({{1, 3, 7}, {0, 1, 2, 3}, {0}})
    ->ArgsProduct({{1, 3}, {0, 1, 2, 3}, {1}})
    ->ArgsProduct({{7}, {1, 2, 3}, {2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
