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

}  // namespace

SubdivideMode parseSubdivideMode(const std::string& value) {
  if (value == "problem") return SubdivideMode::Problem;
  if (value == "faces") return SubdivideMode::Faces;
  if (value == "tets") return SubdivideMode::Tets;
  return SubdivideMode::None;
}

const char* subdivideModeName(SubdivideMode mode) {
  switch (mode) {
    case SubdivideMode::Problem:
      return "problem";
    case SubdivideMode::Faces:
      return "faces";
    case SubdivideMode::Tets:
      return "tets";
    case SubdivideMode::None:
      break;
  }
  return "none";
}

void checkRenderSettings(const Scene& scene) {
  if (scene.subdivide != "none" && scene.subdivide != "problem" && scene.subdivide != "faces" &&
      scene.subdivide != "tets")
    notImplemented(scene, "render.subdivide", scene.subdivide, "none, problem, faces, tets");
  if (scene.sort != "centroid" && scene.sort != "mpvo" && scene.sort != "mpvonc" && scene.sort != "sxmpvo")
    notImplemented(scene, "render.sort", scene.sort, "centroid, mpvo, mpvonc, sxmpvo");
  if (scene.color != "average" && scene.color != "pixel-exp" && scene.color != "thick-exact")
    notImplemented(scene, "render.color", scene.color, "average, pixel-exp, thick-exact");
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
  if (scene.sort != "mpvo" || renderer.exteriorConvex()) return "";
  return concat(scene.file, ": warning: the mesh's exterior is not convex; sort = mpvo may order some cells wrongly");
}

RenderSetup prepareRender(const Scene& scene, const Mesh& sceneMesh) {
  checkRenderSettings(scene);
  RenderSetup setup;
  setup.colorMethod = scene.color == "average"     ? glsl::kColorAverage
                      : scene.color == "pixel-exp" ? glsl::kColorPixelExp
                                                   : glsl::kColorThickExact;
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  setup.transfer = makeTransferTable(rows, scene.file);
  const std::vector<double> scalar = sceneScalar(scene, sceneMesh);
  setup.renderMesh = sceneMesh;
  setup.subdivide = parseSubdivideMode(scene.subdivide);
  setup.sort = scene.sort == "mpvo"     ? SortMode::Mpvo
               : scene.sort == "mpvonc" ? SortMode::Mpvonc
               : scene.sort == "sxmpvo" ? SortMode::Sxmpvo
                                        : SortMode::Centroid;
  setup.scalar = scalar;
  return setup;
}

}  // namespace cellproj
