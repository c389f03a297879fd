// `cellproj check MESH|SCENE.toml [--full]`: reads a mesh and prints its
// geometry report (DESIGN.md §5). Exit 0 when the file can be read (geometry
// problems are reported, not fatal), 2 when it cannot.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/geom/geom.h"
#include "engine/io/readers.h"
#include "engine/io/scene.h"
#include "engine/mesh/topology.h"

namespace cellproj {

namespace {

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void printField(const FieldArray& field) {
  const size_t tuples = field.values.size() / size_t(field.components);
  std::vector<double> scalar = scalarFromField(field, -1);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  uint64_t nan = 0;
  for (double v : scalar) {
    if (std::isnan(v)) {
      ++nan;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  std::printf("field '%s': %d component%s, %zu values, %s range [%.6g, %.6g], NaN %llu\n", field.name.c_str(),
              field.components, field.components == 1 ? "" : "s", tuples, field.components == 1 ? "" : "magnitude ",
              lo, hi, (unsigned long long)nan);
}

}  // namespace

int runCheck(const std::vector<std::string>& args) {
  std::string path, solution;
  MeshChoice choice;
  bool full = true;
  ArgumentReader reader("cellproj check", args);
  while (reader.next()) {
    if (reader.is("--cheap"))
      full = false;
    else if (reader.is("--solution"))
      solution = reader.value("a PLOT3D solution file");
    else if (reader.is("--time-step"))
      reader.meshOption(&choice);
    else
      reader.positional(&path);
  }
  if (path.empty()) throw InputError("cellproj check", "command line", "check needs a MESH or SCENE.toml");

  Timer timer;
  LoadedMesh loaded;
  std::string shown = path;
  if (endsWith(path, ".toml")) {
    Scene scene = loadSceneOrMesh(path, {}, choice);
    loaded = loadSceneMesh(scene);
    shown = path + " (mesh " + scene.meshDescription() + ")";
  } else if (!solution.empty()) {
    loaded = readPlot3d(path, solution);
    shown = path + " + " + solution;
  } else {
    loaded = readMeshFile(path, ReadOptions{choice.timeStep.value_or(-1), "", true});
  }
  const double readMs = timer.elapsedMs();
  const Mesh& mesh = loaded.mesh;
  const AssemblyStats& stats = loaded.stats;
  timer.restart();
  FaceTopology topology = buildFaceTopology(mesh);
  CheckOptions options;
  options.expensive = full;
  GeometryReport report = checkGeometry(mesh, topology, options);
  const double checkMs = timer.elapsedMs();

  std::printf("file: %s (%s, %llu block%s)\n", shown.c_str(), loaded.format.c_str(), (unsigned long long)loaded.blocks,
              loaded.blocks == 1 ? "" : "s");
  if (loaded.timeSteps)
    std::printf("time step: %llu of %llu (0 to %llu), time %.6g\n", (unsigned long long)loaded.timeStep,
                (unsigned long long)loaded.timeSteps, (unsigned long long)loaded.timeSteps - 1, loaded.time);
  if (!loaded.displacement.empty())
    std::printf("displacement: %s added to the coordinates (mesh.displacements)\n", loaded.displacement.c_str());
  for (const std::string& material : loaded.materials) std::printf("material: %s\n", material.c_str());
  for (const std::string& warning : loaded.warnings) std::printf("warning: %s\n", warning.c_str());
  std::printf("points: %zu\n", mesh.pointCount());
  std::printf("file cells: %llu\n", (unsigned long long)stats.fileCells);
  std::printf("cells: %zu (tetra %llu, pyramid %llu, wedge %llu, hexahedron %llu)\n", mesh.cellCount(),
              (unsigned long long)report.cellsByType[0], (unsigned long long)report.cellsByType[1],
              (unsigned long long)report.cellsByType[2], (unsigned long long)report.cellsByType[3]);
  std::printf("skipped cells: %llu", (unsigned long long)stats.skippedTotal());
  for (auto& [reason, count] : stats.skipped) std::printf(", %s %llu", reason.c_str(), (unsigned long long)count);
  std::printf("\n");
  std::printf("degenerate cells reduced: ");
  uint64_t reducedTotal = 0;
  for (auto& [what, count] : stats.reduced) reducedTotal += count;
  std::printf("%llu", (unsigned long long)reducedTotal);
  for (auto& [what, count] : stats.reduced) std::printf(", %s %llu", what.c_str(), (unsigned long long)count);
  std::printf("; dropped as flat: %llu\n", (unsigned long long)stats.droppedFlat);
  std::printf("left-handed cells reordered: %llu\n", (unsigned long long)stats.reoriented);
  std::printf("coincident points welded: %llu\n", (unsigned long long)stats.weldedPoints);
  std::printf("inverted cells: %llu; degenerate (flat corner) cells: %llu\n", (unsigned long long)report.invertedCells,
              (unsigned long long)report.degenerateCells);
  std::printf("non-convex cells: %llu at cell edges, %llu at quad folds only\n", (unsigned long long)report.nonConvexCells,
              (unsigned long long)report.foldOnlyNonConvexCells);
  std::printf("quad faces: %llu; warp median %.3g, max %.3g; %llu over %.0e\n",
              (unsigned long long)report.warp.quadFaces, report.warp.median, report.warp.max,
              (unsigned long long)report.warp.overTolerance, report.warp.tolerance);
  std::printf("faces: %llu (%llu exterior, %llu non-manifold)\n", (unsigned long long)report.faces,
              (unsigned long long)report.exteriorFaces, (unsigned long long)report.nonManifoldFaces);
  if (report.expensiveRun)
    std::printf("exterior surface: %s, %llu self-intersecting triangle pairs\n",
                report.exteriorClosed ? "closed" : "open", (unsigned long long)report.selfIntersections);
  std::printf("bounds: (%.6g, %.6g, %.6g) - (%.6g, %.6g, %.6g)\n", report.boundsMin.x, report.boundsMin.y,
              report.boundsMin.z, report.boundsMax.x, report.boundsMax.y, report.boundsMax.z);
  for (const FieldArray& field : mesh.pointFields) printField(field);
  std::printf("time: read %.0f ms, check %.0f ms\n", readMs, checkMs);
  return 0;
}

}  // namespace cellproj
