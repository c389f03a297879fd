#include "engine/render/scene_render.h"

#include "engine/core/error.h"
#include "engine/reference/scene_reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/gpu_renderer.h"

namespace cellproj {

namespace {

[[noreturn]] void notImplemented(const Scene& scene, const char* key, const std::string& value, const char* which) {
  throw InputError(scene.file, std::string("key ") + key,
                   concat("'", value, "' is not implemented yet on the GPU path (implemented: ", which, ")"));
}

template <class Mode>
void checkImplemented(const Scene& scene, Mode mode) {
  const MethodEntry<Mode>& entry = methodEntry(mode);
  if (entry.implemented) return;
  const std::string key = concat("render.", Methods<Mode>::key);
  notImplemented(scene, key.c_str(), std::string(entry.name), methodNames<Mode>(true).c_str());
}

}  // namespace

void checkRenderSettings(const Scene& scene) {
  checkImplemented(scene, scene.subdivide);
  checkImplemented(scene, scene.sort);
  checkImplemented(scene, scene.color);
}

Mesh tetrahedralize(const Mesh& mesh) {
  const TetMesh tetMesh = buildTetMesh(mesh);
  Mesh out;
  out.points = tetMesh.points;
  out.pointFields = mesh.pointFields;
  out.cellTypes.assign(tetMesh.tets.size(), CellType::Tetra);
  out.connectivity.reserve(tetMesh.tets.size() * 4);
  out.cellOffsets.reserve(tetMesh.tets.size() + 1);
  for (const auto& tet : tetMesh.tets) {
    out.connectivity.insert(out.connectivity.end(), tet.begin(), tet.end());
    out.cellOffsets.push_back(uint32_t(out.connectivity.size()));
  }
  out.sourceCells = tetMesh.parentCells;
  return out;
}

std::string sortWarning(const Scene& scene, const GpuRenderer& renderer) {
  if (scene.sort != SortMode::Mpvo || renderer.exteriorConvex()) return "";
  return concat(scene.file, ": warning: the mesh's exterior is not convex; sort = mpvo may order some cells wrongly");
}

RenderSetup prepareRender(const Scene& scene, const Mesh& sceneMesh) {
  checkRenderSettings(scene);
  RenderSetup setup;
  setup.color = scene.color;
  setup.warpTolerance = scene.warpTolerance;
  setup.maxError = scene.maxError;
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  setup.transfer = makeTransferTable(rows, scene.file);
  const std::vector<double> scalar = sceneScalar(scene, sceneMesh);
  setup.renderMesh = sceneMesh;
  setup.subdivide = scene.subdivide;
  setup.sort = scene.sort;
  setup.cycles = scene.cycles;
  setup.scalar = scalar;
  return setup;
}

std::unique_ptr<GpuRenderer> makeRenderer(gpu::Context& context, const RenderSetup& setup, int width, int height) {
  auto renderer = std::make_unique<GpuRenderer>(context, setup.renderMesh, setup.scalar, setup.transfer, width, height,
                                                setup.subdivide, setup.sort, setup.warpTolerance);
  renderer->setCycles(setup.cycles);
  renderer->setMaxError(setup.maxError);
  return renderer;
}

}  // namespace cellproj
