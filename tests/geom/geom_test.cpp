// Tests of engine/geom: the exact side-of-plane predicate, quadrilateral
// warp, and checkGeometry on meshes built with Mesh::addCell (bypassing
// MeshAssembler, so left-handed and non-manifold cells reach the checks).
#include "engine/geom/geom.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace cellproj {
namespace {

struct CellSpec {
  CellType type;
  std::vector<uint32_t> vertexIds;
};

Mesh makeMesh(std::vector<Vec3> points, const std::vector<CellSpec>& cells) {
  Mesh mesh;
  mesh.points = std::move(points);
  for (size_t cellIndex = 0; cellIndex < cells.size(); ++cellIndex)
    mesh.addCell(cells[cellIndex].type, cells[cellIndex].vertexIds, uint32_t(cellIndex));
  return mesh;
}

GeometryReport check(const Mesh& mesh, bool expensive = true) {
  CheckOptions options;
  options.expensive = expensive;
  return checkGeometry(mesh, buildFaceTopology(mesh), options);
}

std::vector<Vec3> referencePoints(CellType type, Vec3 offset = Vec3(0.0)) {
  std::vector<Vec3> points;
  for (const auto& p : referenceVertices(type)) points.push_back(Vec3(p[0], p[1], p[2]) + offset);
  return points;
}

std::vector<uint32_t> identityIds(CellType type, uint32_t first = 0) {
  std::vector<uint32_t> ids(zoo(type).vertexCount);
  for (size_t local = 0; local < ids.size(); ++local) ids[local] = first + uint32_t(local);
  return ids;
}

// Whether a + b is exact in double (Knuth's TwoSum error term is zero).
bool sumIsExact(double a, double b) {
  double sum = a + b;
  double bVirtual = sum - a;
  double aVirtual = sum - bVirtual;
  return (a - aVirtual) + (b - bVirtual) == 0.0;
}

// ---------------------------------------------------------------- sideOfPlane

TEST(SideOfPlane, RightHandNormalIsPositive) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(sideOfPlane(a, b, c, Vec3(0, 0, 1)), Side::Positive);
  EXPECT_EQ(sideOfPlane(a, b, c, Vec3(5, -3, 1e-300)), Side::Positive);
  EXPECT_EQ(sideOfPlane(a, b, c, Vec3(0, 0, -1)), Side::Negative);
  EXPECT_EQ(sideOfPlane(a, c, b, Vec3(0, 0, 1)), Side::Negative);  // swapping two vertices flips the normal
  EXPECT_EQ(sideOfPlane(a, b, c, Vec3(0.5, 0.5, 0)), Side::OnPlane);
  EXPECT_EQ(sideOfPlane(a, b, c, Vec3(-3, 7, 0)), Side::OnPlane);
  // The convention of tetVolume6 (engine/core/math.h) on a clear case.
  EXPECT_GT(tetVolume6(a, b, c, Vec3(0, 0, 1)), 0.0);
}

// p = a + 2 (b - a) + 3 (c - a) with dyadic offsets small enough that every
// coordinate is exact, also with large offsets added: exactly coplanar.
TEST(SideOfPlane, ExactlyCoplanarDyadicWithLargeOffsets) {
  const Vec3 base(0.5, 0.25, 1.0), u(3.0, 1.75, -2.0), v(-1.5, 4.0, 0.125);
  const Vec3 w = 2.0 * u + 3.0 * v;
  for (double offset : {0.0, 1e8, -1e8, 12345678.0, 1099511627776.0}) {
    const Vec3 a = base + Vec3(offset, -offset, 0.5 * offset);
    const Vec3 b = a + u, c = a + v, p = a + w;
    ASSERT_EQ(b - a, u) << "offset " << offset << " must keep coordinates exact";
    ASSERT_EQ(c - a, v);
    ASSERT_EQ(p - a, w);
    EXPECT_EQ(sideOfPlane(a, b, c, p), Side::OnPlane) << "offset " << offset;
    EXPECT_EQ(sideOfPlane(p, a, b, c), Side::OnPlane) << "offset " << offset;
    EXPECT_EQ(sideOfPlane(c, p, a, b), Side::OnPlane) << "offset " << offset;
    // One unit in the last place off the plane along z is off it.
    const Vec3 above(p.x, p.y, std::nextafter(p.z, HUGE_VAL));
    const Vec3 below(p.x, p.y, std::nextafter(p.z, -HUGE_VAL));
    const Side sideAbove = sideOfPlane(a, b, c, above);
    EXPECT_NE(sideAbove, Side::OnPlane);
    EXPECT_EQ(int(sideOfPlane(a, b, c, below)), -int(sideAbove));
    EXPECT_EQ(sideAbove, sideOfPlane(a, b, c, p + Vec3(0, 0, 1e3 + std::abs(offset))));
  }
}

// Points on x + y + z = 0 with coordinates that are multiples of 0.1 and
// 0.2 (not representable), kept only where z = -(x + y) is exact, so the
// double points are exactly coplanar although floating orientation, with
// its rounded products, usually says they are not.
TEST(SideOfPlane, ExactlyCoplanarDecimalCoordinates) {
  std::vector<Vec3> onPlane;
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) {
      const double x = 0.1 * i, y = 0.2 * j;
      if (sumIsExact(x, y)) onPlane.push_back({x, y, -(x + y)});
    }
  ASSERT_GT(onPlane.size(), 100u);
  std::mt19937 random(7);
  std::uniform_int_distribution<size_t> pick(0, onPlane.size() - 1);
  int trials = 0, naiveNonZero = 0;
  while (trials < 2000) {
    const Vec3 a = onPlane[pick(random)], b = onPlane[pick(random)], c = onPlane[pick(random)],
               p = onPlane[pick(random)];
    if (glm::length(glm::cross(b - a, c - a)) < 1e-3) continue;  // need a proper plane
    ++trials;
    ASSERT_EQ(sideOfPlane(a, b, c, p), Side::OnPlane) << a.x << " " << a.y << " " << b.x << " " << b.y;
    if (tetVolume6(a, b, c, p) != 0.0) ++naiveNonZero;
  }
  // The case is only a test if floating point gets it wrong.
  EXPECT_GT(naiveNonZero, 0);
  std::printf("decimal coplanar: naive determinant non-zero in %d of %d\n", naiveNonZero, trials);
}

// Points on x + y + z = 0: `a` near the origin with fine bits, b, c and p
// far away, p then moved one ulp along z. The exact answer is the side the
// ulp moved it to; the naive determinant, whose differences p - a are
// rounded, gets the sign wrong in a fair share of the cases.
TEST(SideOfPlane, NearDegenerateWhereDoubleDeterminantFails) {
  std::mt19937_64 random(11);
  auto onPlane = [&](double scale, int fractionBits) {
    // x, y multiples of 2^-fractionBits below `scale`: x + y is exact.
    std::uniform_int_distribution<int64_t> units(-(int64_t(1) << 40), int64_t(1) << 40);
    const double unit = std::ldexp(1.0, -fractionBits);
    double x = std::ldexp(double(units(random)), -40) * scale, y = std::ldexp(double(units(random)), -40) * scale;
    x = std::round(x / unit) * unit;
    y = std::round(y / unit) * unit;
    EXPECT_TRUE(sumIsExact(x, y));
    return Vec3(x, y, -(x + y));
  };
  int trials = 0, naiveWrong = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Vec3 a = onPlane(std::ldexp(1.0, -20), 70);
    const Vec3 b = onPlane(std::ldexp(1.0, 20), 30), c = onPlane(std::ldexp(1.0, 20), 30);
    const Vec3 onP = onPlane(std::ldexp(1.0, 20), 30);
    if (glm::length(glm::cross(b - a, c - a)) < 1e6) continue;
    ++trials;
    // Which side x + y + z > 0 is, for this orientation of (a, b, c).
    const Side positiveSide = sideOfPlane(a, b, c, a + Vec3(1e6));
    ASSERT_EQ(positiveSide, glm::dot(glm::cross(b - a, c - a), Vec3(1.0)) > 0 ? Side::Positive : Side::Negative);
    ASSERT_EQ(sideOfPlane(a, b, c, onP), Side::OnPlane);
    const Vec3 up(onP.x, onP.y, std::nextafter(onP.z, HUGE_VAL));
    const Vec3 down(onP.x, onP.y, std::nextafter(onP.z, -HUGE_VAL));
    ASSERT_EQ(sideOfPlane(a, b, c, up), positiveSide);
    ASSERT_EQ(int(sideOfPlane(a, b, c, down)), -int(positiveSide));
    const double naive = tetVolume6(a, b, c, up);
    if ((naive > 0) != (positiveSide == Side::Positive) || naive == 0.0) ++naiveWrong;
  }
  ASSERT_GT(trials, 1000);
  EXPECT_GT(naiveWrong, 0);
  std::printf("near-degenerate: naive sign wrong in %d of %d\n", naiveWrong, trials);
}

// ---------------------------------------------------------------- quadWarp

// Unit square with corner 2 raised by t: both diagonals are parallel to the
// fitted plane, so every vertex is at the same distance h from it, h =
// |(p1 - p0) . n| / (2 |n|) with n = (p2 - p0) x (p3 - p1) = (-t, -t, 2):
// h = t / (2 sqrt(2 t^2 + 4)), over the longer diagonal sqrt(2 + t^2):
// warp = t / (2 sqrt(2) (2 + t^2)).
double twistedSquareWarp(double t) { return t / (2.0 * std::sqrt(2.0) * (2.0 + t * t)); }

TEST(QuadWarp, PlanarIsZeroAndTwistMatchesHandValue) {
  EXPECT_EQ(quadWarp({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), 0.0);
  EXPECT_EQ(quadWarp({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}), 0.0);
  EXPECT_EQ(quadWarp({0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}), 0.0);  // collapsed: no plane, no warp
  for (double t : {0.01, 0.5, 1.0, 3.0}) {
    const double warp = quadWarp({0, 0, 1}, {1, 0, 1}, {1, 1, 1 + t}, {0, 1, 1});
    EXPECT_NEAR(warp, twistedSquareWarp(t), 1e-15) << "t " << t;
  }
  EXPECT_NEAR(twistedSquareWarp(0.5), 0.0785674201, 1e-9);
  // Invariant under translation, rotation of the vertex order, and scale.
  const Vec3 p0(0.3, -2, 5), p1(1.7, -1.9, 5.2), p2(1.5, -0.4, 4.6), p3(0.1, -0.6, 5.5);
  const double warp = quadWarp(p0, p1, p2, p3);
  EXPECT_GT(warp, 0.0);
  EXPECT_NEAR(quadWarp(p1, p2, p3, p0), warp, 1e-14);
  EXPECT_NEAR(quadWarp(p0 * 4.0 + 9.0, p1 * 4.0 + 9.0, p2 * 4.0 + 9.0, p3 * 4.0 + 9.0), warp, 1e-13);
}

// ---------------------------------------------------------------- checkGeometry: single cells

TEST(CheckGeometry, UnitCubeIsCleanAndClosed) {
  const Mesh mesh =
      makeMesh(referencePoints(CellType::Hexahedron), {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}});
  const GeometryReport report = check(mesh);
  EXPECT_EQ(report.cells, 1u);
  EXPECT_EQ(report.points, 8u);
  EXPECT_EQ(report.cellsByType, (std::array<uint64_t, 4>{0, 0, 0, 1}));
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.degenerateCells, 0u);
  EXPECT_EQ(report.nonConvexCells, 0u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.warp.quadFaces, 6u);
  EXPECT_EQ(report.warp.max, 0.0);
  EXPECT_EQ(report.warp.median, 0.0);
  EXPECT_EQ(report.warp.overTolerance, 0u);
  EXPECT_EQ(report.faces, 6u);
  EXPECT_EQ(report.exteriorFaces, 6u);
  EXPECT_EQ(report.nonManifoldFaces, 0u);
  EXPECT_EQ(report.boundsMin, Vec3(0.0));
  EXPECT_EQ(report.boundsMax, Vec3(1.0));
  EXPECT_TRUE(report.expensiveRun);
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

TEST(CheckGeometry, CheapRunLeavesExpensiveFieldsUnset) {
  const Mesh mesh =
      makeMesh(referencePoints(CellType::Hexahedron), {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}});
  const GeometryReport report = check(mesh, false);
  EXPECT_FALSE(report.expensiveRun);
  EXPECT_FALSE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

// Every zoo type on its reference shape, and mirrored (left-handed).
TEST(CheckGeometry, ReferenceCellsAreValidAndMirroredOnesInverted) {
  const CellType types[] = {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron};
  for (int slot = 0; slot < 4; ++slot) {
    const CellType type = types[slot];
    SCOPED_TRACE(cellTypeName(type));
    const Mesh mesh = makeMesh(referencePoints(type), {{type, identityIds(type)}});
    const GeometryReport report = check(mesh);
    EXPECT_EQ(report.cellsByType[slot], 1u);
    EXPECT_EQ(report.invertedCells, 0u);
    EXPECT_EQ(report.degenerateCells, 0u);
    EXPECT_EQ(report.nonConvexCells, 0u);
    EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
    EXPECT_EQ(report.warp.quadFaces, zoo(type).quadCount);
    EXPECT_EQ(report.warp.max, 0.0);
    EXPECT_EQ(report.exteriorFaces, zoo(type).faceCount);
    EXPECT_TRUE(report.exteriorClosed);
    EXPECT_EQ(report.selfIntersections, 0u);

    auto mirror = mirrorPermutation(type);
    std::vector<uint32_t> mirrored(mirror.size());
    for (size_t local = 0; local < mirror.size(); ++local) mirrored[local] = mirror[local];
    const GeometryReport left = check(makeMesh(referencePoints(type), {{type, mirrored}}), false);
    EXPECT_EQ(left.invertedCells, 1u);
    EXPECT_EQ(left.degenerateCells, 0u);
  }
}

// A left-handed hexahedron: the top and bottom faces swapped (z mirrored),
// added with addCell so that nothing reorders it.
TEST(CheckGeometry, LeftHandedHexahedronIsInverted) {
  const Mesh mesh = makeMesh(referencePoints(CellType::Hexahedron), {{CellType::Hexahedron, {4, 5, 6, 7, 0, 1, 2, 3}}});
  const GeometryReport report = check(mesh);
  EXPECT_EQ(report.invertedCells, 1u);
  EXPECT_EQ(report.degenerateCells, 0u);
  // Its faces point inward, but the surface is still closed and simple.
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

// Flat cells: a tetrahedron whose fourth point is exactly on the plane of
// the others (awkward large coordinates), and a pyramid with its apex on
// the base plane. Zero corner orientations, none negative.
TEST(CheckGeometry, FlatCellsAreDegenerateNotInverted) {
  const Vec3 a(1e8 + 0.5, -1e8 + 0.25, 1.0), u(3.0, 1.75, -2.0), v(-1.5, 4.0, 0.125);
  const Mesh tetra = makeMesh({a, a + u, a + v, a + 2.0 * u + 3.0 * v}, {{CellType::Tetra, {0, 1, 2, 3}}});
  GeometryReport report = check(tetra, false);
  EXPECT_EQ(report.degenerateCells, 1u);
  EXPECT_EQ(report.invertedCells, 0u);

  std::vector<Vec3> points = referencePoints(CellType::Pyramid);
  points[4].z = 0.0;
  report = check(makeMesh(points, {{CellType::Pyramid, identityIds(CellType::Pyramid)}}), false);
  EXPECT_EQ(report.degenerateCells, 1u);
  EXPECT_EQ(report.invertedCells, 0u);
}

// Unit cube with top corner 6 raised by 0.5: the top face (4, 5, 6, 7) is
// twisted. Diagonal 4-6 makes a ridge (convex); diagonal 5-7 a valley whose
// far vertex 6 lies above the plane z = 1 of triangle (5, 7, 4): a fold,
// reflex for this cell. The side faces through 6 stay planar (x = 1, y = 1).
TEST(CheckGeometry, TwistedTopFaceWarpAndFoldDependsOnDiagonal) {
  const double t = 0.5;
  std::vector<Vec3> points = referencePoints(CellType::Hexahedron);
  points[6].z += t;

  // Global ids equal local ids: the lowest id of the top face is 4, at face
  // position 0, so the diagonal is 4-6.
  GeometryReport report = check(makeMesh(points, {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}}));
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.nonConvexCells, 0u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.warp.quadFaces, 6u);
  EXPECT_NEAR(report.warp.max, twistedSquareWarp(t), 1e-15);
  EXPECT_EQ(report.warp.median, 0.0);
  EXPECT_EQ(report.warp.overTolerance, 1u);
  EXPECT_EQ(report.boundsMax, Vec3(1.0, 1.0, 1.5));
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);

  // Local vertices 4 and 5 swap their global ids (and points): local 5 now
  // has the lowest id of the top face, at face position 1, so the diagonal is
  // 5-7.
  std::vector<Vec3> swapped = points;
  std::swap(swapped[4], swapped[5]);
  report = check(makeMesh(swapped, {{CellType::Hexahedron, {0, 1, 2, 3, 5, 4, 6, 7}}}));
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.nonConvexCells, 0u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 1u);
  EXPECT_NEAR(report.warp.max, twistedSquareWarp(t), 1e-15);
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

// The unit cube with its vertical edge 2-6 pushed inward to (0.25, 0.25),
// past the diagonal plane x + y = 1 of the bottom and top faces: those
// become darts (reflex at 2 and 6), and the cell edge 2-6 between the side
// faces (1, 2, 6, 5) and (3, 7, 6, 2) is reflex. All faces stay planar, and
// with planar faces a reflex cell edge also makes the corners at its ends
// negative, so the cell is reported inverted as well.
TEST(CheckGeometry, DentedCellIsNonConvexAtItsEdge) {
  std::vector<Vec3> points = referencePoints(CellType::Hexahedron);
  points[2] = {0.25, 0.25, 0.0};
  points[6] = {0.25, 0.25, 1.0};
  const GeometryReport report = check(makeMesh(points, {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}}));
  EXPECT_EQ(report.nonConvexCells, 1u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.invertedCells, 1u);
  EXPECT_EQ(report.warp.max, 0.0);
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

// A reflex cell edge without a negative corner, which needs non-planar
// faces and diagonals that avoid the corner tetrahedra: edge 5-6 between
// the top face split 5-7 (triangle (5, 6, 7)) and side face (1, 2, 6, 5)
// split 1-6 (triangle (1, 6, 5)). The plane of (1, 6, 5) contains the line
// 5-6 (x = 1, z = 1) and vertex 1 = (x1, 0, 0); vertex 7 = (0, 1, 1 + h) is
// outside it when x1 > 1 + 1 / h. Global ids are chosen so the lowest-index
// rule picks those diagonals: local 5 is the lowest of the top face (face
// position 1), local 1 the lowest of face (1, 2, 6, 5) (position 0).
TEST(CheckGeometry, ReflexCellEdgeWithoutInvertedCorner) {
  const std::vector<uint32_t> globalOfLocal{2, 0, 3, 4, 5, 1, 6, 7};
  auto cellWith = [&](double x1, double h) {
    std::vector<Vec3> local = referencePoints(CellType::Hexahedron);
    local[1] = {x1, 0.0, 0.0};
    local[7] = {0.0, 1.0, 1.0 + h};
    std::vector<Vec3> points(8);
    for (size_t localIndex = 0; localIndex < 8; ++localIndex) points[globalOfLocal[localIndex]] = local[localIndex];
    return check(makeMesh(points, {{CellType::Hexahedron, globalOfLocal}}));
  };
  GeometryReport report = cellWith(2.5, 1.0);
  EXPECT_EQ(report.nonConvexCells, 1u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.degenerateCells, 0u);
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
  // x1 = 1 + 1 / h exactly: 7 on the plane of (1, 6, 5), which is not outside.
  report = cellWith(2.0, 1.0);
  EXPECT_EQ(report.nonConvexCells, 0u);
  EXPECT_EQ(report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.invertedCells, 0u);
  report = cellWith(1.5, 1.0);
  EXPECT_EQ(report.nonConvexCells, 0u);
}

// ---------------------------------------------------------------- checkGeometry: meshes

std::vector<Vec3> gridPoints(int nx, int ny, int nz) {
  std::vector<Vec3> points;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) points.push_back(Vec3(i, j, k));
  return points;
}

std::vector<CellSpec> gridCells(int nx, int ny, int nz) {
  auto id = [&](int i, int j, int k) { return uint32_t(i + (nx + 1) * (j + (ny + 1) * k)); };
  std::vector<CellSpec> cells;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        cells.push_back({CellType::Hexahedron,
                         {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                          id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)}});
  return cells;
}

TEST(CheckGeometry, TwoHexahedronBlockIsClosed) {
  const Mesh mesh = makeMesh(gridPoints(2, 1, 1), gridCells(2, 1, 1));
  const GeometryReport report = check(mesh);
  EXPECT_EQ(report.cells, 2u);
  EXPECT_EQ(report.points, 12u);
  EXPECT_EQ(report.faces, 11u);
  EXPECT_EQ(report.exteriorFaces, 10u);
  EXPECT_EQ(report.nonManifoldFaces, 0u);
  EXPECT_EQ(report.warp.quadFaces, 11u);
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.nonConvexCells + report.foldOnlyNonConvexCells, 0u);
  EXPECT_EQ(report.boundsMax, Vec3(2.0, 1.0, 1.0));
  EXPECT_TRUE(report.exteriorClosed);
  EXPECT_EQ(report.selfIntersections, 0u);
}

TEST(CheckGeometry, OverlappingHexahedraSelfIntersect) {
  std::vector<Vec3> points = referencePoints(CellType::Hexahedron);
  for (const Vec3& p : referencePoints(CellType::Hexahedron, Vec3(0.5, 0.25, 0.375))) points.push_back(p);
  const Mesh mesh = makeMesh(points, {{CellType::Hexahedron, identityIds(CellType::Hexahedron)},
                                      {CellType::Hexahedron, identityIds(CellType::Hexahedron, 8)}});
  const GeometryReport report = check(mesh);
  EXPECT_EQ(report.faces, 12u);
  EXPECT_EQ(report.exteriorFaces, 12u);
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_TRUE(report.exteriorClosed);  // two closed boxes; closed says nothing about overlap
  EXPECT_GT(report.selfIntersections, 0u);
}

// Cubes that touch in one shared point, or along one shared edge: the
// surfaces meet only where they share vertices, so nothing intersects; the
// shared edge bounds four exterior triangles, so that surface is not closed.
TEST(CheckGeometry, TouchingAtVertexOrEdgeIsNotAnIntersection) {
  std::vector<Vec3> points = referencePoints(CellType::Hexahedron);
  for (const Vec3& p : referencePoints(CellType::Hexahedron, Vec3(1.0, 1.0, 1.0))) points.push_back(p);
  std::vector<uint32_t> second = identityIds(CellType::Hexahedron, 8);
  second[0] = 6;  // local 0 of the second cube is at (1, 1, 1), point 6 of the first
  GeometryReport report = check(
      makeMesh(points, {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}, {CellType::Hexahedron, second}}));
  EXPECT_EQ(report.selfIntersections, 0u);
  EXPECT_TRUE(report.exteriorClosed);

  points = referencePoints(CellType::Hexahedron);
  for (const Vec3& p : referencePoints(CellType::Hexahedron, Vec3(1.0, 1.0, 0.0))) points.push_back(p);
  second = identityIds(CellType::Hexahedron, 8);
  second[0] = 2;  // (1, 1, 0)
  second[4] = 6;  // (1, 1, 1)
  report = check(
      makeMesh(points, {{CellType::Hexahedron, identityIds(CellType::Hexahedron)}, {CellType::Hexahedron, second}}));
  EXPECT_EQ(report.selfIntersections, 0u);
  EXPECT_FALSE(report.exteriorClosed);
  EXPECT_EQ(report.faces, 12u);
}

// Three tetrahedra on one triangle (0, 1, 2): one below it, and above it two
// that are not nested (each apex outside the other tetrahedron), so their
// surfaces cross.
TEST(CheckGeometry, ThreeCellsOnOneFaceAreNonManifold) {
  const Mesh mesh =
      makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 1}, {0.2, 0.2, -1}, {0.8, 0.8, 0.5}},
               {{CellType::Tetra, {0, 1, 2, 3}}, {CellType::Tetra, {0, 2, 1, 4}}, {CellType::Tetra, {0, 1, 2, 5}}});
  const GeometryReport report = check(mesh);
  EXPECT_EQ(report.cellsByType, (std::array<uint64_t, 4>{3, 0, 0, 0}));
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.faces, 10u);
  EXPECT_EQ(report.exteriorFaces, 9u);
  EXPECT_EQ(report.nonManifoldFaces, 1u);
  EXPECT_EQ(report.warp.quadFaces, 0u);
  // Each edge of the shared triangle bounds three exterior triangles.
  EXPECT_FALSE(report.exteriorClosed);
  EXPECT_GT(report.selfIntersections, 0u);
}

// A gently perturbed n^3 grid: counts follow closed forms, and the cheap
// part is timed. CELLPROJ_GEOM_BENCH_N enlarges it (100 gives a million
// cells; use a Release build for timings).
TEST(CheckGeometry, PerturbedGridCountsAndTiming) {
  int n = 24;
  if (const char* env = std::getenv("CELLPROJ_GEOM_BENCH_N")) n = std::atoi(env);
  std::vector<Vec3> points = gridPoints(n, n, n);
  for (Vec3& p : points)
    p += 0.08 * Vec3(std::sin(1.3 * p.y + 0.7 * p.z), std::sin(0.9 * p.z + 1.7 * p.x), std::sin(1.1 * p.x + 0.5 * p.y));
  const Mesh mesh = makeMesh(std::move(points), gridCells(n, n, n));
  const FaceTopology topology = buildFaceTopology(mesh);
  CheckOptions options;
  const auto start = std::chrono::steady_clock::now();
  const GeometryReport report = checkGeometry(mesh, topology, options);
  const double cheapSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const uint64_t n3 = uint64_t(n) * n * n, n2 = uint64_t(n) * n;
  EXPECT_EQ(report.cells, n3);
  EXPECT_EQ(report.cellsByType[3], n3);
  EXPECT_EQ(report.faces, 3 * n2 * (n + 1));
  EXPECT_EQ(report.exteriorFaces, 6 * n2);
  EXPECT_EQ(report.warp.quadFaces, report.faces);
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.degenerateCells, 0u);
  EXPECT_GT(report.warp.max, 0.0);
  EXPECT_LE(report.warp.median, report.warp.max);
  std::printf("checkGeometry cheap part, %llu cells: %.3f s\n", (unsigned long long)n3, cheapSeconds);

  options.expensive = true;
  const auto expensiveStart = std::chrono::steady_clock::now();
  const GeometryReport full = checkGeometry(mesh, topology, options);
  const double fullSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - expensiveStart).count();
  EXPECT_TRUE(full.exteriorClosed);
  EXPECT_EQ(full.selfIntersections, 0u);
  EXPECT_EQ(full.nonConvexCells, report.nonConvexCells);
  std::printf("checkGeometry with expensive part, %llu cells: %.3f s\n", (unsigned long long)n3, fullSeconds);
}

}  // namespace
}  // namespace cellproj
