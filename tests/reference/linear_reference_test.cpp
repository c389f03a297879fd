// The `linear` reference against closed-form answers (DESIGN.md §6).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/generators.h"
#include "engine/reference/reference.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

using testing::constantOptics;
using testing::linearColorOptics;
using testing::orthoCamera;

LoadedMesh box(std::array<int64_t, 3> cells, bool tets, std::array<double, 3> gradient = {1, 0, 0}) {
  BoxParams params;
  params.cells = cells;
  params.tets = tets;
  params.gradient = gradient;
  return makeBox(params);
}

LinearReference reference(const LoadedMesh& loaded) {
  return LinearReference(loaded.mesh, loaded.mesh.findPointField("s")->values);
}

TEST(LinearReference, UnitCubeConstantFieldOrtho) {
  LoadedMesh cube = box({1, 1, 1}, false);
  LinearReference ref = reference(cube);
  // Looking down -z at the cube [0,1]^3; pixels over [-0.25, 1.25]^2.
  Camera camera = orthoCamera({0.5, 0.5, 5}, {0.5, 0.5, 0}, {0, 1, 0}, 1.5, 30);
  ReferenceStats stats;
  Image image = ref.render(camera, constantOptics(2.0), {}, &stats);
  const double inside = 1 - std::exp(-2.0);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) {
      const double px = -0.25 + 1.5 * (x + 0.5) / 30, py = 1.25 - 1.5 * (y + 0.5) / 30;
      const bool hit = px > 0 && px < 1 && py > 0 && py < 1;
      EXPECT_NEAR(image.at(x, y).a, hit ? inside : 0.0, 1e-6) << x << "," << y;
    }
  EXPECT_EQ(stats.lostRays, 0u);
}

TEST(LinearReference, FrontToBackOrderMattersForLinearColour) {
  // Scalar s = z along the view axis; seen from +z (s goes 1 -> 0) and from
  // -z (0 -> 1) the colour differs and each matches the closed form.
  LoadedMesh cube = box({1, 1, 1}, false, {0, 0, 1});
  LinearReference ref = reference(cube);
  const double tau = 1.5;
  const double e = std::exp(-tau);
  auto expected = [&](double s0, double k) { return s0 * (1 - e) + k * (1 - e * (1 + tau)) / tau; };
  Image fromTop = ref.render(orthoCamera({0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 0.5, 4), linearColorOptics(tau), {}, nullptr);
  Image fromBelow =
      ref.render(orthoCamera({0.5, 0.5, -3}, {0.5, 0.5, 0}, {0, 1, 0}, 0.5, 4), linearColorOptics(tau), {}, nullptr);
  EXPECT_NEAR(fromTop.at(1, 1).r, expected(1.0, -1.0), 1e-6);
  EXPECT_NEAR(fromBelow.at(1, 1).r, expected(0.0, 1.0), 1e-6);
  EXPECT_GT(std::abs(fromTop.at(1, 1).r - fromBelow.at(1, 1).r), 0.1);
}

TEST(LinearReference, ManyCellsAndTetsMatchOneCell) {
  // Same cube as 1 hexahedron, 3x4x5 hexahedra and 3x4x5 split into tets;
  // a linear field and an oblique perspective view: no gaps, no double
  // counting at shared faces.
  LoadedMesh one = box({1, 1, 1}, false, {0.3, -0.5, 0.8});
  LoadedMesh many = box({3, 4, 5}, false, {0.3, -0.5, 0.8});
  LoadedMesh tets = box({3, 4, 5}, true, {0.3, -0.5, 0.8});
  Camera camera;
  camera.eye = {2.5, -1.7, 2.1};
  camera.lookAt = {0.5, 0.5, 0.5};
  camera.fovYDeg = 40;
  camera.width = 40;
  camera.height = 30;
  Image a = reference(one).render(camera, linearColorOptics(1.3), {}, nullptr);
  Image b = reference(many).render(camera, linearColorOptics(1.3), {}, nullptr);
  Image c = reference(tets).render(camera, linearColorOptics(1.3), {}, nullptr);
  double maxDiff = 0;
  int covered = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    maxDiff = std::max({maxDiff, double(std::abs(a.pixels[k].a - b.pixels[k].a)), double(std::abs(a.pixels[k].a - c.pixels[k].a))});
    covered += a.pixels[k].a > 0;
  }
  EXPECT_GT(covered, 100);
  EXPECT_LT(maxDiff, 1e-6);
}

TEST(LinearReference, PerspectiveCentreRayChord) {
  LoadedMesh cube = box({2, 2, 2}, false);
  LinearReference ref = reference(cube);
  Camera camera;
  camera.eye = {0.5, 0.5, 4.0};
  camera.lookAt = {0.5, 0.5, 0.0};
  camera.up = {0, 1, 0};
  camera.width = camera.height = 1;  // the one pixel's ray is the centre ray
  Image image = ref.render(camera, constantOptics(0.7), {}, nullptr);
  EXPECT_NEAR(image.at(0, 0).a, 1 - std::exp(-0.7), 1e-7);
}

TEST(LinearReference, RaysInInteriorFacePlanesAndAlongEdges) {
  // A 2x2x2 box: its interior face planes x = 0.5 and y = 0.5 and the edges
  // where they meet. Orthographic rays along -z placed exactly on them (and
  // the box split into tetrahedra, so rays also run along the diagonals'
  // planes): every ray must count the thickness 1 once.
  for (bool tets : {false, true}) {
    LoadedMesh mesh = box({2, 2, 2}, tets);
    LinearReference ref = reference(mesh);
    // 3x3 pixels over [0, 1]^2: the centre column and row lie on the
    // planes x = 0.5 and y = 0.5, the centre pixel on their edge.
    Camera camera = orthoCamera({0.5, 0.5, 5}, {0.5, 0.5, 0}, {0, 1, 0}, 1.0, 3);
    camera.orthoHeight = 1.0 - 1e-9;  // pixel centres 1/6, 1/2, 5/6 of the way: strictly inside the box
    Image image = ref.render(camera, constantOptics(1.0), {}, nullptr);
    for (const glm::vec4& p : image.pixels) EXPECT_NEAR(p.a, 1 - std::exp(-1.0), 1e-7);
    // Rays exactly through x = 0.5 (a face plane), and through (0.5, 0.5) (an edge).
    for (Vec3 origin : {Vec3{0.5, 0.3, 5}, Vec3{0.5, 0.5, 5}, Vec3{0.25, 0.5, 5}, Vec3{0.5, 0.0 + 1e-300, 5}}) {
      auto segments = ref.traceRay({origin, {0, 0, -1}});
      double length = 0;
      for (const RaySegment& s : segments) length += s.tOut - s.tIn;
      EXPECT_NEAR(length, 1.0, 1e-12) << tets << " " << origin.x << "," << origin.y;
    }
    // The 0-6 diagonal of a cube seen along an axis: rays through the
    // diagonal's projection.
    for (double u : {0.0625, 0.125, 0.25, 0.375, 0.4375}) {
      auto segments = ref.traceRay({{u, u, 5}, {0, 0, -1}});
      double length = 0;
      for (const RaySegment& s : segments) length += s.tOut - s.tIn;
      EXPECT_NEAR(length, 1.0, 1e-12) << u;
    }
  }
}

TEST(LinearReference, RaysThroughVerticesAlongTheDiagonal) {
  // Along the cube's main diagonal through grid vertices: chord sqrt(3).
  LoadedMesh mesh = box({2, 2, 2}, true);
  LinearReference ref = reference(mesh);
  const Vec3 d = glm::normalize(Vec3{1, 1, 1});
  auto segments = ref.traceRay({Vec3{-1, -1, -1}, d});
  double length = 0;
  for (const RaySegment& s : segments) length += s.tOut - s.tIn;
  EXPECT_NEAR(length, std::sqrt(3.0), 1e-12);
  // Segments are ordered and contiguous.
  for (size_t k = 1; k < segments.size(); ++k) EXPECT_EQ(segments[k].tIn, segments[k - 1].tOut);
}

TEST(LinearReference, EyeInsideTheMesh) {
  LoadedMesh mesh = box({3, 3, 3}, false, {0, 0, 1});
  LinearReference ref = reference(mesh);
  // Eye at z = 0.3 looking up +z: the ray sees 0.7 of the box, nothing behind.
  auto segments = ref.traceRay({{0.4, 0.45, 0.3}, {0, 0, 1}});
  ASSERT_FALSE(segments.empty());
  EXPECT_NEAR(segments.front().tIn, 0.0, 1e-15);
  EXPECT_NEAR(segments.front().sIn, 0.3, 1e-12);
  double length = 0;
  for (const RaySegment& s : segments) length += s.tOut - s.tIn;
  EXPECT_NEAR(length, 0.7, 1e-12);
  // Rendered: perspective from inside, centre pixel.
  Camera camera;
  camera.eye = {0.4, 0.45, 0.3};
  camera.lookAt = {0.4, 0.45, 1.0};
  camera.up = {0, 1, 0};
  camera.width = camera.height = 1;
  // Rays start at the near plane (camera.near): 0.7 - near of the box.
  EXPECT_NEAR(ref.render(camera, constantOptics(2.0), {}, nullptr).at(0, 0).a,
              1 - std::exp(-2.0 * (0.7 - camera.nearDepth)), 1e-7);
  camera.nearDepth = 0.5;
  EXPECT_NEAR(ref.render(camera, constantOptics(2.0), {}, nullptr).at(0, 0).a, 1 - std::exp(-2.0 * 0.2), 1e-7);
}

TEST(LinearReference, MeshBehindTheEyeIsInvisible) {
  LoadedMesh mesh = box({1, 1, 1}, false);
  LinearReference ref = reference(mesh);
  EXPECT_TRUE(ref.traceRay({{0.5, 0.5, 2}, {0, 0, 1}}).empty());
}

TEST(LinearReference, UShapeRaysLeaveAndReenter) {
  // A U of hexahedra: a 3x1x2 box minus the middle top cell, seen from the
  // side through both arms: chord = 2 (one unit per arm), with a gap.
  Mesh mesh;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= 3; ++i) mesh.points.push_back({double(i), double(j), double(k)});
  auto p = [](int i, int j, int k) { return uint32_t(i + 4 * (j + 2 * k)); };
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 3; ++i) {
      if (k == 1 && i == 1) continue;
      std::array<uint32_t, 8> ids{p(i, 0, k), p(i + 1, 0, k), p(i + 1, 1, k), p(i, 1, k),
                                  p(i, 0, k + 1), p(i + 1, 0, k + 1), p(i + 1, 1, k + 1), p(i, 1, k + 1)};
      mesh.addCell(CellType::Hexahedron, ids, 0);
    }
  std::vector<double> scalar(mesh.pointCount(), 1.0);
  LinearReference ref(mesh, scalar);
  auto segments = ref.traceRay({{-1, 0.5, 1.5}, {1, 0, 0}});
  double length = 0;
  for (const RaySegment& s : segments) length += s.tOut - s.tIn;
  EXPECT_NEAR(length, 2.0, 1e-12);
  ASSERT_GE(segments.size(), 2u);
  EXPECT_NEAR(segments.back().tOut, 4.0, 1e-12);
  // Through the bottom row: 3 units, no gap.
  segments = ref.traceRay({{-1, 0.5, 0.5}, {1, 0, 0}});
  length = 0;
  for (const RaySegment& s : segments) length += s.tOut - s.tIn;
  EXPECT_NEAR(length, 3.0, 1e-12);
}

// Chord lengths through a strongly twisted block, computed inside the test
// from the triangulated boundary (ray against every exterior triangle).
TEST(LinearReference, TwistedBlockChordsMatchTheTriangulatedBoundary) {
  BoxParams params;
  params.cells = {3, 3, 4};
  params.twistDeg = 75;
  LoadedMesh mesh = makeBox(params);
  LinearReference ref = reference(mesh);
  // Boundary triangles: the exterior quads split by the lowest-index diagonal.
  std::vector<std::array<Vec3, 3>> triangles;
  for (size_t cellIndex = 0; cellIndex < mesh.mesh.cellCount(); ++cellIndex) {
    auto ids = mesh.mesh.cellVertices(cellIndex);
    const ZooType& zt = zoo(CellType::Hexahedron);
    for (int f = 0; f < 6; ++f) {
      const ZooFace& face = zt.faces[f];
      uint32_t v[4];
      int lowest = 0;
      for (int k = 0; k < 4; ++k) v[k] = ids[face.vertices[k]];
      for (int k = 1; k < 4; ++k)
        if (v[k] < v[lowest]) lowest = k;
      uint32_t w[4];
      for (int k = 0; k < 4; ++k) w[k] = v[(lowest + k) % 4];
      triangles.push_back({mesh.mesh.points[w[0]], mesh.mesh.points[w[1]], mesh.mesh.points[w[2]]});
      triangles.push_back({mesh.mesh.points[w[0]], mesh.mesh.points[w[2]], mesh.mesh.points[w[3]]});
    }
  }
  // Every cell's faces are used: the chord length is the sum over crossings
  // of t (leaving) minus t (entering); an interior face appears once per
  // cell, with opposite orientations, and cancels.
  int checked = 0;
  for (int n = 0; n < 40; ++n) {
    const double a = 0.7 + 0.05 * n, b = 0.3 + 0.013 * n;
    const Vec3 origin{0.5 + 3 * std::cos(a), 0.5 + 3 * std::sin(a), 0.2 + 0.015 * n};
    const Vec3 target{0.5 + 0.1 * std::cos(b), 0.5 - 0.1 * std::sin(b), 0.5 + 0.01 * n};
    const Vec3 d = glm::normalize(target - origin);
    double chord = 0;
    for (const auto& tri : triangles) {
      // Möller–Trumbore.
      const Vec3 e1 = tri[1] - tri[0], e2 = tri[2] - tri[0];
      const Vec3 pv = glm::cross(d, e2);
      const double det = glm::dot(e1, pv);
      if (std::abs(det) < 1e-14) continue;
      const Vec3 tv = origin - tri[0];
      const double u = glm::dot(tv, pv) / det;
      const Vec3 qv = glm::cross(tv, e1);
      const double v = glm::dot(d, qv) / det;
      if (u < 0 || v < 0 || u + v > 1) continue;
      const double t = glm::dot(e2, qv) / det;
      // Outward normal (e1 x e2) against d: leaving adds t, entering subtracts.
      chord += det > 0 ? -t : t;
    }
    auto segments = ref.traceRay({origin, d});
    double length = 0;
    for (const RaySegment& s : segments) length += s.tOut - s.tIn;
    EXPECT_NEAR(length, chord, 1e-9) << n;
    checked += length > 0;
  }
  EXPECT_GT(checked, 30);
}

}  // namespace
}  // namespace cellproj

namespace cellproj {
namespace {

// The unit cube meshed as each zoo type: 1 hexahedron; 2 wedges; 6
// pyramids around the centre; 5 tetrahedra (box generator). With a field
// linear in space the linear truth is the same for all.
struct ZooCube {
  Mesh mesh;
  std::vector<double> scalar;
};

ZooCube zooCube(CellType type, const Vec3& gradient) {
  ZooCube cube;
  Mesh& m = cube.mesh;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0.5, 0.5}};
  switch (type) {
    case CellType::Hexahedron: {
      std::array<uint32_t, 8> hex{0, 1, 2, 3, 4, 5, 6, 7};
      m.addCell(type, hex, 0);
      break;
    }
    case CellType::Wedge: {
      // Split by the plane through edges 0-4 and 2-6; wedge bases are the
      // triangles (0,1,2) and (0,2,3) with their tops; VTK wedge order has
      // (p1 - p0) x (p2 - p0) pointing away from the top.
      std::array<uint32_t, 6> a{0, 2, 1, 4, 6, 5}, b{0, 3, 2, 4, 7, 6};
      m.addCell(type, a, 0);
      m.addCell(type, b, 1);
      break;
    }
    case CellType::Pyramid: {
      // Each outward face (a, b, c, d) is the base {0, 3, 2, 1} of a pyramid
      // with the centre as apex: base = (a, d, c, b).
      const ZooType& hex = zoo(CellType::Hexahedron);
      for (int f = 0; f < 6; ++f) {
        const auto& v = hex.faces[f].vertices;
        std::array<uint32_t, 5> pyramid{v[0], v[3], v[2], v[1], 8};
        m.addCell(type, pyramid, uint32_t(f));
      }
      break;
    }
    case CellType::Tetra: {
      std::array<uint32_t, 8> ids{0, 1, 2, 3, 4, 5, 6, 7};
      const TetSplit& split = splitTable(CellType::Hexahedron, diagonalMask(CellType::Hexahedron, ids));
      for (int t = 0; t < split.tetCount; ++t) {
        std::array<uint32_t, 4> tet{split.tets[t][0], split.tets[t][1], split.tets[t][2], split.tets[t][3]};
        m.addCell(type, tet, uint32_t(t));
      }
      break;
    }
  }
  for (const Vec3& p : m.points) cube.scalar.push_back(0.2 + glm::dot(gradient, p));
  return cube;
}

TEST(LinearReference, BoxAsEachZooTypeGivesOneAnswer) {
  const Vec3 gradient{0.3, 0.2, -0.15};
  Camera camera;
  camera.eye = {2.2, -1.4, 1.9};
  camera.lookAt = {0.5, 0.5, 0.5};
  camera.width = 32;
  camera.height = 24;
  std::vector<Image> images;
  for (CellType type : {CellType::Hexahedron, CellType::Wedge, CellType::Pyramid, CellType::Tetra}) {
    ZooCube cube = zooCube(type, gradient);
    // Every cell of the construction is positively oriented.
    for (size_t cellIndex = 0; cellIndex < cube.mesh.cellCount(); ++cellIndex) {
      auto ids = cube.mesh.cellVertices(cellIndex);
      const TetSplit& split = splitTable(type, diagonalMask(type, ids));
      for (int t = 0; t < split.tetCount; ++t)
        ASSERT_GT(tetVolume6(cube.mesh.points[ids[split.tets[t][0]]], cube.mesh.points[ids[split.tets[t][1]]],
                             cube.mesh.points[ids[split.tets[t][2]]], cube.mesh.points[ids[split.tets[t][3]]]),
                  0)
            << cellTypeName(type);
    }
    LinearReference ref(cube.mesh, cube.scalar);
    images.push_back(ref.render(camera, linearColorOptics(2.0), {}, nullptr));
  }
  int covered = 0;
  for (size_t k = 0; k < images[0].pixels.size(); ++k) {
    covered += images[0].pixels[k].a > 0;
    for (size_t m = 1; m < images.size(); ++m) {
      EXPECT_NEAR(images[m].pixels[k].r, images[0].pixels[k].r, 1e-6) << m << " pixel " << k;
      EXPECT_NEAR(images[m].pixels[k].a, images[0].pixels[k].a, 1e-6) << m << " pixel " << k;
    }
  }
  EXPECT_GT(covered, 200);
}

}  // namespace
}  // namespace cellproj
