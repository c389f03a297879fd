// `cellproj export SCENE.toml -o OUT.vtk [--tets] [--set key=value]...`:
// the scene's mesh as the renderer takes it (its field as the point
// scalars "s", normalised where the scene says so) in a legacy VTK file
// (binary, big-endian, as VTK writes them), so that another renderer can
// draw the same thing; with --tets every cell as the tetrahedra of the one
// split table (the `linear` truth's cells). Beside it, OUT.vtk.json holds
// what else a peer needs: the camera (DESIGN.md §5's convention), the
// transfer function as the GPU path takes it, and the background.
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cmd/export.h"

#include <algorithm>
#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/io/scene.h"
#include "engine/mesh/zoo.h"
#include "engine/render/scene_render.h"

namespace cellproj {

namespace {

template <class T>
void writeBigEndian(std::ofstream& out, T value) {
  auto bits = std::bit_cast<std::array<unsigned char, sizeof(T)>>(value);
  if constexpr (std::endian::native == std::endian::little) std::reverse(bits.begin(), bits.end());
  out.write(reinterpret_cast<const char*>(bits.data()), bits.size());
}

void writeVtk(const std::string& path, const Mesh& mesh, const std::vector<double>& scalar) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path, "-o", "cannot be written");
  out << "# vtk DataFile Version 3.0\ncellproj export\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << mesh.pointCount() << " double\n";
  for (const Vec3& p : mesh.points)
    for (int k = 0; k < 3; ++k) writeBigEndian(out, double(p[k]));
  out << "\nCELLS " << mesh.cellCount() << " " << mesh.cellCount() + mesh.connectivity.size() << "\n";
  for (size_t c = 0; c < mesh.cellCount(); ++c) {
    const auto ids = mesh.cellVertices(c);
    writeBigEndian(out, int32_t(ids.size()));
    for (uint32_t id : ids) writeBigEndian(out, int32_t(id));
  }
  out << "\nCELL_TYPES " << mesh.cellCount() << "\n";
  // A zoo type's value is its VTK code (zoo.h).
  for (CellType type : mesh.cellTypes) writeBigEndian(out, int32_t(type));
  out << "\nPOINT_DATA " << mesh.pointCount() << "\nSCALARS s double 1\nLOOKUP_TABLE default\n";
  for (double s : scalar) writeBigEndian(out, s);
  out << "\n";
  out.close();
  if (!out) throw InputError(path, "-o", "could not be written in full");
}

void writeSidecar(const std::string& path, const Scene& scene, const glsl::TransferTable& transfer) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw InputError(path, "-o", "cannot be written");
  const Camera& c = scene.camera;
  std::fprintf(out, "{\n  \"camera\": {\"eye\": [%.17g, %.17g, %.17g], \"look_at\": [%.17g, %.17g, %.17g], ",
               c.eye.x, c.eye.y, c.eye.z, c.lookAt.x, c.lookAt.y, c.lookAt.z);
  std::fprintf(out, "\"up\": [%.17g, %.17g, %.17g], \"ortho\": %s, \"fov_y\": %.17g, \"ortho_height\": %.17g, ",
               c.up.x, c.up.y, c.up.z, c.ortho ? "true" : "false", c.fovYDeg, c.orthoHeight);
  std::fprintf(out, "\"width\": %d, \"height\": %d, \"near\": %.17g},\n", c.width, c.height, c.nearDepth);
  std::fprintf(out, "  \"background\": [%.17g, %.17g, %.17g],\n", scene.background.x, scene.background.y,
               scene.background.z);
  std::fprintf(out, "  \"transfer\": [");
  for (int k = 0; k < transfer.count.x; ++k)
    std::fprintf(out, "%s[%.9g, %.9g, %.9g, %.9g, %.9g]", k ? ", " : "", transfer.scalars[k / 4][k % 4],
                 transfer.nodes[k].x, transfer.nodes[k].y, transfer.nodes[k].z, transfer.nodes[k].w);
  std::fprintf(out, "]\n}\n");
  const bool failed = std::ferror(out) != 0;
  if (std::fclose(out) != 0 || failed) throw InputError(path, "-o", "could not be written in full");
}

}  // namespace

void writePeerMesh(const Scene& scene, const Mesh& sceneMesh, const std::string& output, bool tets) {
  RenderSetup setup = prepareRender(scene, sceneMesh);
  // The tetrahedra take the cells' point ids, so the scalars carry over.
  const Mesh mesh = tets ? tetrahedralize(setup.renderMesh) : std::move(setup.renderMesh);
  writeVtk(output, mesh, setup.scalar);
  writeSidecar(output + ".json", scene, setup.transfer);
  std::fprintf(stderr, "%s: %zu cells, %zu points\n", output.c_str(), mesh.cellCount(), mesh.pointCount());
}

int runExport(const std::vector<std::string>& args) {
  const std::string command = "cellproj export";
  std::string scenePath, output;
  std::vector<std::string> overrides;
  bool tets = false;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("-o"))
      output = reader.value("a value");
    else if (reader.is("--set"))
      overrides.push_back(reader.value("a value"));
    else if (reader.is("--tets"))
      tets = true;
    else
      reader.positional(&scenePath);
  }
  if (scenePath.empty() || output.empty())
    throw InputError(command, "command line", "needs SCENE.toml and -o OUT.vtk");
  if (output.size() < 4 || output.compare(output.size() - 4, 4, ".vtk") != 0)
    throw InputError(command, "command line", concat("-o ", output, ": the output is legacy VTK and must end in .vtk"));
  const Scene scene = loadScene(scenePath, overrides);
  const LoadedMesh loaded = loadSceneMesh(scene);
  writePeerMesh(scene, loaded.mesh, output, tets);
  return 0;
}

}  // namespace cellproj
