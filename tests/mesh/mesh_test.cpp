#include <gtest/gtest.h>

#include <array>

#include "engine/core/error.h"
#include "engine/mesh/mesh.h"
#include "engine/mesh/topology.h"

namespace cellproj {
namespace {

std::vector<Vec3> cubePoints() {
  return {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
}

double meshVolume6(const Mesh& mesh) {
  double volume = 0.0;
  for (size_t cellIndex = 0; cellIndex < mesh.cellCount(); ++cellIndex) {
    auto ids = mesh.cellVertices(cellIndex);
    const TetSplit& split = splitTable(mesh.cellTypes[cellIndex], diagonalMask(mesh.cellTypes[cellIndex], ids));
    for (int t = 0; t < split.tetCount; ++t) {
      auto& tet = split.tets[t];
      volume += tetVolume6(mesh.points[ids[tet[0]]], mesh.points[ids[tet[1]]], mesh.points[ids[tet[2]]],
                           mesh.points[ids[tet[3]]]);
    }
  }
  return volume;
}

Mesh assembleOne(std::vector<Vec3> points, int vtkType, std::vector<int64_t> ids, AssemblyStats* stats) {
  MeshAssembler assembler("test.vtk");
  assembler.setPoints(std::move(points), {"line", 1});
  assembler.addVtkCell(vtkType, ids, {"line", 2});
  return assembler.finish(stats);
}

TEST(MeshAssembler, KeepsARightHandedHexahedron) {
  AssemblyStats stats;
  Mesh mesh = assembleOne(cubePoints(), 12, {0, 1, 2, 3, 4, 5, 6, 7}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(stats.reoriented, 0u);
  EXPECT_NEAR(meshVolume6(mesh), 6.0, 1e-12);
}

TEST(MeshAssembler, ReordersALeftHandedHexahedron) {
  AssemblyStats stats;
  Mesh mesh = assembleOne(cubePoints(), 12, {4, 5, 6, 7, 0, 1, 2, 3}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(stats.reoriented, 1u);
  EXPECT_NEAR(meshVolume6(mesh), 6.0, 1e-12);
}

TEST(MeshAssembler, VoxelBecomesHexahedron) {
  AssemblyStats stats;
  // Voxel order: lexicographic (x fastest).
  Mesh mesh = assembleOne(cubePoints(), 11, {0, 1, 3, 2, 4, 5, 7, 6}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Hexahedron);
  auto ids = mesh.cellVertices(0);
  EXPECT_EQ(std::vector<uint32_t>(ids.begin(), ids.end()), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(stats.reoriented, 0u);
}

TEST(MeshAssembler, HexahedronWithCollapsedFaceBecomesWedge) {
  // Top face edge 4-7 collapsed onto 5-6: points 7 -> 4, 6 -> 5 gives a prism.
  AssemblyStats stats;
  std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0.5, 1}, {1, 0.5, 1}};
  Mesh mesh = assembleOne(points, 12, {0, 1, 2, 3, 4, 5, 5, 4}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Wedge);
  EXPECT_EQ(stats.reduced["hexahedron->wedge"], 1u);
  // Prism volume: triangle area... a unit square base tapering to a ridge: 1/2.
  EXPECT_NEAR(meshVolume6(mesh), 3.0, 1e-12);
}

TEST(MeshAssembler, HexahedronWithApexBecomesPyramid) {
  AssemblyStats stats;
  std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};
  Mesh mesh = assembleOne(points, 12, {0, 1, 2, 3, 4, 4, 4, 4}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Pyramid);
  EXPECT_NEAR(meshVolume6(mesh), 2.0, 1e-12);
}

TEST(MeshAssembler, WedgeWithCollapsedEdgeBecomesTetra) {
  AssemblyStats stats;
  std::vector<Vec3> points{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
  Mesh mesh = assembleOne(points, 13, {0, 1, 2, 3, 3, 3}, &stats);
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Tetra);
  EXPECT_NEAR(meshVolume6(mesh), 1.0, 1e-12);
}

TEST(MeshAssembler, HexahedronWithOneCollapsedEdgeBecomesTetrahedra) {
  // Edge 0-1 collapsed (a PLOT3D grid with a zero-length edge): 7 distinct
  // points, not a zoo shape; the split minus flat tetrahedra keeps the volume.
  AssemblyStats stats;
  std::vector<Vec3> points = cubePoints();
  points[1] = points[0];
  // Volume of the cube with vertex 1 moved onto 0, computed from a fine
  // decomposition: the cube minus the corner pyramid-like region. Use the
  // undeformed split of a hex whose vertex 1 sits at the origin.
  Mesh reference = assembleOne(points, 12, {0, 1, 2, 3, 4, 5, 6, 7}, nullptr);  // distinct ids, coincident points
  const double expected = meshVolume6(reference);
  Mesh mesh = assembleOne(points, 12, {0, 0, 2, 3, 4, 5, 6, 7}, &stats);
  EXPECT_EQ(stats.reduced["hexahedron->tetras"], 1u);
  for (CellType type : mesh.cellTypes) EXPECT_EQ(type, CellType::Tetra);
  EXPECT_NEAR(meshVolume6(mesh), expected, 1e-12);
  EXPECT_GT(expected, 0.0);
}

TEST(MeshAssembler, FlatCellIsDropped) {
  AssemblyStats stats;
  Mesh mesh = assembleOne(cubePoints(), 10, {0, 1, 1, 2}, &stats);
  EXPECT_EQ(mesh.cellCount(), 0u);
  EXPECT_EQ(stats.droppedFlat, 1u);
}

TEST(MeshAssembler, SkipsNonVolumeCellsAndCountsThem) {
  MeshAssembler assembler("t.vtk");
  assembler.setPoints(cubePoints(), {"line", 1});
  std::vector<int64_t> line{0, 1}, tri{0, 1, 2}, hex{0, 1, 2, 3, 4, 5, 6, 7};
  assembler.addVtkCell(3, line, {"line", 2});
  assembler.addVtkCell(5, tri, {"line", 3});
  assembler.addVtkCell(12, hex, {"line", 4});
  AssemblyStats stats;
  Mesh mesh = assembler.finish(&stats);
  EXPECT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(stats.fileCells, 3u);
  EXPECT_EQ(stats.skipped["VTK_LINE"], 1u);
  EXPECT_EQ(stats.skipped["VTK_TRIANGLE"], 1u);
  EXPECT_EQ(mesh.sourceCells[0], 2u);
}

TEST(MeshAssembler, RejectsBadCells) {
  MeshAssembler assembler("bad.vtk");
  assembler.setPoints(cubePoints(), {"line", 1});
  std::vector<int64_t> outOfRange{0, 1, 2, 8}, negative{0, 1, -1, 3}, shortHex{0, 1, 2};
  try {
    assembler.addVtkCell(10, outOfRange, {"line", 7});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "bad.vtk: line 7: vertex id 8 out of range [0, 8)");
  }
  EXPECT_THROW(assembler.addVtkCell(10, negative, {"line", 8}), InputError);
  EXPECT_THROW(assembler.addVtkCell(12, shortHex, {"line", 9}), InputError);
  try {
    assembler.addVtkCell(99, outOfRange, {"line", 10});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "bad.vtk: line 10: unknown cell type 99");
  }
}

TEST(MeshAssembler, RejectsNonFinitePoints) {
  MeshAssembler assembler("nan.vtk");
  std::vector<Vec3> points = cubePoints();
  points[3].y = std::nan("");
  EXPECT_THROW(assembler.setPoints(points, {"line", 5}), InputError);
}

TEST(MeshAssembler, AveragesCellDataToPoints) {
  MeshAssembler assembler("t.vtk");
  std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  assembler.setPoints(points, {"line", 1});
  std::vector<int64_t> a{0, 1, 2, 3}, b{1, 2, 3, 4};
  assembler.addVtkCell(10, a, {"line", 2});
  assembler.addVtkCell(10, b, {"line", 3});
  assembler.addCellField({"c", 1, {2.0, 4.0}}, {"line", 4});
  Mesh mesh = assembler.finish(nullptr);
  const FieldArray* field = mesh.findPointField("c");
  ASSERT_NE(field, nullptr);
  EXPECT_EQ(field->values, (std::vector<double>{2.0, 3.0, 3.0, 3.0, 4.0}));
}

TEST(MeshAssembler, StructuredBlockIsRightHanded) {
  MeshAssembler assembler("grid");
  std::vector<Vec3> points;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) points.push_back({double(i), double(j), -double(k)});  // left-handed in k
  assembler.setPoints(points, {"byte", 0});
  const int64_t dims[3] = {2, 2, 3};
  assembler.addStructuredBlock(dims, 0, {}, "blanked");
  AssemblyStats stats;
  Mesh mesh = assembler.finish(&stats);
  EXPECT_EQ(mesh.cellCount(), 2u);
  EXPECT_EQ(stats.reoriented, 2u);
  EXPECT_NEAR(meshVolume6(mesh), 12.0, 1e-12);
}

TEST(ScalarFromField, MagnitudeAndComponent) {
  FieldArray v{"v", 3, {3, 4, 0, 1, 2, 2}};
  EXPECT_EQ(scalarFromField(v, -1), (std::vector<double>{5, 3}));
  EXPECT_EQ(scalarFromField(v, 1), (std::vector<double>{4, 2}));
}

TEST(FaceTopology, TwoHexahedraShareOneFace) {
  Mesh mesh;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) mesh.points.push_back({double(i), double(j), double(k)});
  auto p = [](int i, int j, int k) { return uint32_t(i + 3 * (j + 2 * k)); };
  std::array<uint32_t, 8> a{p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)};
  std::array<uint32_t, 8> b{p(1, 0, 0), p(2, 0, 0), p(2, 1, 0), p(1, 1, 0), p(1, 0, 1), p(2, 0, 1), p(2, 1, 1), p(1, 1, 1)};
  mesh.addCell(CellType::Hexahedron, a, 0);
  mesh.addCell(CellType::Hexahedron, b, 1);
  FaceTopology topology = buildFaceTopology(mesh);
  EXPECT_EQ(topology.faces.size(), 11u);
  EXPECT_EQ(topology.exteriorFaces.size(), 10u);
  EXPECT_TRUE(topology.nonManifoldFaces.empty());
  EXPECT_EQ(topology.neighbour(0, 1), 1u);
  EXPECT_EQ(topology.neighbour(1, 0), 0u);
  EXPECT_EQ(topology.neighbour(0, 0), kNoCell);
}

TEST(FaceTopology, ReportsNonManifoldFaces) {
  Mesh mesh;
  mesh.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}};
  std::array<uint32_t, 4> a{0, 1, 2, 3}, b{0, 2, 1, 4}, c{0, 1, 2, 5};
  mesh.addCell(CellType::Tetra, a, 0);
  mesh.addCell(CellType::Tetra, b, 1);
  mesh.addCell(CellType::Tetra, c, 2);
  FaceTopology topology = buildFaceTopology(mesh);
  ASSERT_EQ(topology.nonManifoldFaces.size(), 1u);
  EXPECT_EQ(topology.faces[topology.nonManifoldFaces[0]].cellCount, 3u);
}

}  // namespace
}  // namespace cellproj

namespace cellproj {
namespace {

TEST(FaceTopology, QuadMatchesTheTwoTrianglesOfItsDiagonal) {
  // Hexahedron A beside hexahedron B, B replaced by its split: the shared
  // quad is interior, not two exterior faces.
  Mesh mesh;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) mesh.points.push_back({double(i), double(j), double(k)});
  auto p = [](int i, int j, int k) { return uint32_t(i + 3 * (j + 2 * k)); };
  std::array<uint32_t, 8> a{p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)};
  std::array<uint32_t, 8> b{p(1, 0, 0), p(2, 0, 0), p(2, 1, 0), p(1, 1, 0), p(1, 0, 1), p(2, 0, 1), p(2, 1, 1), p(1, 1, 1)};
  mesh.addCell(CellType::Hexahedron, a, 0);
  const TetSplit& split = splitTable(CellType::Hexahedron, diagonalMask(CellType::Hexahedron, b));
  for (int t = 0; t < split.tetCount; ++t) {
    std::array<uint32_t, 4> tet{b[split.tets[t][0]], b[split.tets[t][1]], b[split.tets[t][2]], b[split.tets[t][3]]};
    mesh.addCell(CellType::Tetra, tet, 1);
  }
  FaceTopology topology = buildFaceTopology(mesh);
  ASSERT_EQ(topology.splitQuads.size(), 1u);
  EXPECT_EQ(topology.faces[topology.splitQuads[0][0]].cellCount, 2u);
  // A's 5 other quads + B's 5 other quads as 10 triangles.
  EXPECT_EQ(topology.exteriorFaces.size(), 15u);
  EXPECT_NE(topology.neighbour(0, 1), kNoCell);
}

}  // namespace
}  // namespace cellproj
