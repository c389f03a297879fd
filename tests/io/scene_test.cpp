#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/error.h"
#include "engine/io/scene.h"
#include "engine/mesh/topology.h"
#include "support/files.h"

namespace cellproj {
namespace {

using testing::writeTempFile;

const char* kScene = R"(version = 1
[mesh]
generator = "box"
field = "s"
[mesh.params]
cells = [2, 3, 4]
size = [1.0, 1.0, 2.0]

[transfer]
points = [[0, 0, 0, 1, 0], [1, 1, 0, 0, 4]]

[camera]
eye = [4.0, -6.0, 3.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov_y = 30.0
width = 64
height = 48

[render]
sort = "centroid"
)";

void expectSceneError(const std::string& contents, const std::vector<std::string>& overrides, const std::string& place,
                      const std::string& problem) {
  const std::string path = writeTempFile("bad.toml", contents);
  try {
    loadScene(path, overrides);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(place), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(Scene, ReadsEverySection) {
  Scene scene = loadScene(writeTempFile("ok.toml", kScene), {});
  EXPECT_EQ(scene.generator, "box");
  EXPECT_EQ(scene.box.cells, (std::array<int64_t, 3>{2, 3, 4}));
  EXPECT_EQ(scene.transfer.size(), 2u);
  EXPECT_EQ(scene.transfer[1].tau, 4.0);
  EXPECT_EQ(scene.camera.width, 64);
  EXPECT_EQ(scene.sort, SortMode::Centroid);
  EXPECT_EQ(scene.subdivide, SubdivideMode::Problem);
  LoadedMesh loaded = loadSceneMesh(scene);
  EXPECT_EQ(loaded.mesh.cellCount(), 24u);
}

TEST(Scene, SetOverridesAnyKey) {
  Scene scene = loadScene(writeTempFile("ok.toml", kScene),
                          {"render.sort=sxmpvo", "camera.width=100", "mesh.params.tets=true", "camera.eye=[1, 2, 3]",
                           "render.background=[0.5, 0.5, 0.5]", "render.cycles=break"});
  EXPECT_EQ(scene.sort, SortMode::Sxmpvo);
  EXPECT_EQ(scene.cycles, CycleMode::Break);
  EXPECT_EQ(scene.camera.width, 100);
  EXPECT_TRUE(scene.box.tets);
  EXPECT_EQ(scene.camera.eye, Vec3(1, 2, 3));
  LoadedMesh loaded = loadSceneMesh(scene);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Tetra), loaded.mesh.cellCount());
}

TEST(Scene, UnknownKeyNamesLineAndKey) {
  expectSceneError(replaced(kScene, "fov_y = 30.0", "fov = 30.0"), {}, "line 16: key camera.fov", "unknown key");
  expectSceneError(replaced(kScene, "[render]", "[rendr]"), {}, "key rendr", "unknown key");
  expectSceneError(kScene, {"render.sortt=mpvo"}, "key render.sortt (from --set)", "unknown key");
}

TEST(Scene, WrongTypeAndValue) {
  expectSceneError(replaced(kScene, "width = 64", "width = \"64\""), {}, "line 17: key camera.width", "expected an integer");
  expectSceneError(replaced(kScene, "sort = \"centroid\"", "sort = \"bubble\""), {}, "key render.sort",
                   "unknown value 'bubble'");
  expectSceneError(kScene, {"render.color=fancy"}, "key render.color", "unknown value 'fancy'");
  expectSceneError(kScene, {"render.cycles=ignore"}, "key render.cycles", "unknown value 'ignore' (one of break, split)");
  expectSceneError(kScene, {"camera.near=0"}, "key camera.near", "near must be a positive depth");
  expectSceneError(kScene, {"render.warp_tolerance=-0.1"}, "key render.warp_tolerance", "non-negative");
  expectSceneError(kScene, {"render.max_error=2"}, "key render.max_error", "max_error must be a number from 0 to 1");
  expectSceneError(kScene, {"render.max_error=-1e-3"}, "key render.max_error", "from 0 to 1");
  expectSceneError(kScene, {"camera.near=-1.5"}, "key camera.near", "near must be a positive depth");
  expectSceneError(replaced(kScene, "up = [0.0, 0.0, 1.0]", "up = [4.0, -6.0, 3.0]"), {}, "key camera.up",
                   "parallel to the view direction");
  expectSceneError(replaced(kScene, "points = [[0, 0, 0, 1, 0], [1, 1, 0, 0, 4]]", "points = [[0, 0, 0, 1, 0], [1, 1, 0, 0]]"),
                   {}, "key transfer.points", "[s, r, g, b, tau]");
  expectSceneError(replaced(kScene, "cells = [2, 3, 4]", "cells = [2, 3]"), {}, "key mesh.params.cells", "3 integers");
}

TEST(Scene, SyntaxErrorNamesLine) {
  expectSceneError(replaced(kScene, "fov_y = 30.0", "fov_y = = 30.0"), {}, "line 16", "");
}

TEST(Scene, MissingFieldIsAnError) {
  Scene scene = loadScene(writeTempFile("ok.toml", kScene), {"mesh.field=density"});
  EXPECT_THROW(loadSceneMesh(scene), InputError);
}

TEST(Scene, PathsAreRelativeToTheSceneFile) {
  const std::string path = writeTempFile("rel.toml", "[mesh]\nfile = \"data/x.vtk\"\n");
  Scene scene = loadScene(path, {});
  EXPECT_EQ(scene.meshFile, std::string(::testing::TempDir()) + "data/x.vtk");
}

TEST(Scene, NearDefaultsToAFractionOfTheViewDistance) {
  // camera.near unset: kDefaultNearFraction of |look_at - eye|, so a scene
  // a thousand times larger starts its rays a thousand times further out.
  const std::string small = writeTempFile("near_small.toml", "[mesh]\ngenerator = \"box\"\n[camera]\neye = [0, 5, 0]\nlook_at = [0, 0, 0]\n");
  const std::string large = writeTempFile("near_large.toml", "[mesh]\ngenerator = \"box\"\n[camera]\neye = [0, 5000, 0]\nlook_at = [0, 0, 0]\n");
  EXPECT_DOUBLE_EQ(loadScene(small, {}).camera.nearDepth, 5.0 * kDefaultNearFraction);
  EXPECT_DOUBLE_EQ(loadScene(large, {}).camera.nearDepth, 5000.0 * kDefaultNearFraction);
  EXPECT_DOUBLE_EQ(loadScene(large, {"camera.near=0.25"}).camera.nearDepth, 0.25);
  // A key the file leaves to its default is named as such, not as --set's.
  expectSceneError("[mesh]\ngenerator = \"box\"\n[camera]\neye = [0, 0, 5]\n", {}, "key camera.up (its default)",
                   "up is parallel to the view direction");
}

TEST(Scene, DefaultSceneIsTheTwistedShell) {
  Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  EXPECT_EQ(scene.camera.width, 641);
  EXPECT_EQ(scene.camera.height, 465);
  EXPECT_EQ(scene.transfer.size(), 6u);
  LoadedMesh loaded = loadSceneMesh(scene);
  EXPECT_EQ(loaded.mesh.pointCount(), 39u * 26u * 21u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 19000u);
  EXPECT_EQ(loaded.stats.reoriented, 0u);  // (u, t, p) is right-handed as generated
}

TEST(Scene, CellsWithANanScalarAreLeftOut) {
  // One NaN policy for every path: nan_scalars.vtk's far corner is NaN, so
  // the one hexahedron at it is left out and counted; the others keep their
  // ids, and no cell left has a non-finite scalar.
  Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/stability/nan_scalars.toml", {});
  const LoadedMesh loaded = loadSceneMesh(scene);
  EXPECT_EQ(loaded.stats.droppedNonFinite, 1u);
  ASSERT_EQ(loaded.mesh.cellCount(), 7u);
  ASSERT_EQ(loaded.mesh.cellOffsets.size(), 8u);
  const FieldArray* s = loaded.mesh.findPointField("s");
  ASSERT_NE(s, nullptr);
  for (size_t c = 0; c < loaded.mesh.cellCount(); ++c)
    for (uint32_t id : loaded.mesh.cellVertices(c)) EXPECT_TRUE(std::isfinite(s->values[id])) << "cell " << c;
  EXPECT_NE(geometrySummary(loaded, GeometryReport{}).find("1 with a NaN scalar at a corner left out"),
            std::string::npos);
}

std::string globeScene(const std::string& cellData) {
  return concat("version = 1\n[mesh]\nfile = '", testing::dataPath("globe_silo/globe.silo"),
                "'\nfield = 't'\ncell_data = '", cellData,
                "'\n[transfer]\npoints = [[0, 0, 0, 1, 0], [1199, 1, 0, 0, 1]]\n[camera]\neye = [0.0, 0.0, 40.0]\n"
                "look_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 30.0\nwidth = 64\nheight = 48\n");
}

TEST(Scene, CellDataConstantGivesEachCellItsOwnCorners) {
  // globe.silo's zone variable t (0 to 1199, one value per zone).
  const LoadedMesh averaged = loadSceneMesh(loadScene(writeTempFile("points.toml", globeScene("points")), {}));
  const LoadedMesh constant = loadSceneMesh(loadScene(writeTempFile("constant.toml", globeScene("constant")), {}));
  const Mesh &a = averaged.mesh, &c = constant.mesh;
  ASSERT_EQ(c.cellCount(), a.cellCount());
  EXPECT_EQ(c.pointCount(), a.connectivity.size());
  const FieldArray* t = c.findPointField("t");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(c.cellFields.size(), a.cellFields.size());
  const FieldArray* zoneT = nullptr;
  for (const FieldArray& f : c.cellFields) zoneT = f.name == "t" ? &f : zoneT;
  ASSERT_NE(zoneT, nullptr);
  for (size_t cell = 0; cell < c.cellCount(); ++cell) {
    auto copies = c.cellVertices(cell), originals = a.cellVertices(cell);
    for (size_t k = 0; k < copies.size(); ++k) {
      EXPECT_EQ(t->values[copies[k]], zoneT->values[c.sourceCells[cell]]) << "cell " << cell;
      EXPECT_EQ(c.points[copies[k]], a.points[originals[k]]);
      // Copies compare as the points they copy (the lowest-index diagonals stay).
      for (size_t m = 0; m < k; ++m) EXPECT_EQ(copies[m] < copies[k], originals[m] < originals[k]);
    }
  }
  // The topology is the mesh's: the same faces, interior and exterior.
  const FaceTopology ta = buildFaceTopology(a), tc = buildFaceTopology(c);
  EXPECT_EQ(tc.faces.size(), ta.faces.size());
  EXPECT_EQ(tc.exteriorFaces, ta.exteriorFaces);
  EXPECT_EQ(tc.cellNeighbours, ta.cellNeighbours);
  // Averaged, a point holds the mean of its cells: not every cell is constant.
  const FieldArray* tp = a.findPointField("t");
  bool varies = false;
  for (size_t cell = 0; cell < a.cellCount() && !varies; ++cell)
    for (uint32_t id : a.cellVertices(cell)) varies |= tp->values[id] != tp->values[a.cellVertices(cell)[0]];
  EXPECT_TRUE(varies);
}

TEST(Scene, CellDataNeedsACellField) {
  const std::string scene = globeScene("constant");
  expectSceneError(scene, {"mesh.cell_data=\"nodes\""}, "mesh.cell_data", "expected \"points\" or \"constant\"");
  const std::string path = writeTempFile("pointfield.toml", replaced(scene, "field = 't'", "field = 'u'"));
  try {
    loadSceneMesh(loadScene(path, {}));
    ADD_FAILURE() << "a point field rendered constant";
  } catch (const InputError& error) {
    EXPECT_EQ(error.place(), "key mesh.cell_data");
    EXPECT_NE(error.problem().find("'u' is not a cell field"), std::string::npos) << error.problem();
  }
}

TEST(Generators, TwistedShellFollowsTheFormula) {
  TwistedShellParams params;
  params.cells = {4, 3, 2};
  LoadedMesh loaded = makeTwistedShell(params);
  // Point (i, j, k) = (4, 3, 2): u = t = p = 1.
  const Vec3 p = loaded.mesh.points[4 + 5 * (3 + 4 * 2)];
  const double theta = M_PI + M_PI;  // pi u + Phi t
  const double r = 1.5;              // sin(4 pi) = 0
  const double z = 3.0 + 0.3 * 0.5 * 0.5 * std::sin(6 * M_PI);
  EXPECT_NEAR(p.x, r * std::cos(theta), 1e-12);
  EXPECT_NEAR(p.y, r * std::sin(theta), 1e-12);
  EXPECT_NEAR(p.z, z, 1e-12);
  const FieldArray* s = loaded.mesh.findPointField("s");
  ASSERT_NE(s, nullptr);
  EXPECT_NEAR(s->values[4 + 5 * (3 + 4 * 2)],
              0.5 + 0.5 * std::sin(2 * p.x) * std::cos(2 * p.y) * std::sin(1.6 * p.z + 0.5), 1e-12);
}

TEST(Generators, BoxAsTetsIsConformingAndFillsTheBox) {
  BoxParams params;
  params.cells = {3, 2, 2};
  params.size = {3.0, 2.0, 1.0};
  params.tets = true;
  LoadedMesh loaded = makeBox(params);
  double volume = 0.0;
  for (size_t cellIndex = 0; cellIndex < loaded.mesh.cellCount(); ++cellIndex) {
    auto ids = loaded.mesh.cellVertices(cellIndex);
    const double v = tetVolume6(loaded.mesh.points[ids[0]], loaded.mesh.points[ids[1]], loaded.mesh.points[ids[2]],
                                loaded.mesh.points[ids[3]]);
    EXPECT_GT(v, 0.0);
    volume += v / 6.0;
  }
  EXPECT_NEAR(volume, 6.0, 1e-12);
  FaceTopology topology = buildFaceTopology(loaded.mesh);
  // Exterior triangles: each of the box's 2 (3x2 + 3x2 + 2x2) quads as two.
  EXPECT_EQ(topology.exteriorFaces.size(), 2u * 2u * (6u + 6u + 4u));
  EXPECT_TRUE(topology.nonManifoldFaces.empty());
}

TEST(Generators, EveryZooCell) {
  CellParams params;
  params.type = "all";
  LoadedMesh loaded = makeCells(params);
  EXPECT_EQ(loaded.mesh.cellCount(), 4u);
  for (CellType type : {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron})
    EXPECT_EQ(loaded.mesh.countCells(type), 1u);
  EXPECT_EQ(loaded.stats.reoriented, 0u);
}

}  // namespace
}  // namespace cellproj
