// The cell projection of shaders/include/cell_projection.h, run as C++ (the
// CPU twin), against the reference's own ray/face intersections: a twin
// shares the shader's mistakes, the reference does not.
#include <gtest/gtest.h>

#include <random>

#include "cell_overlay.h"
#include "zoo_faces.h"
#include "engine/core/camera.h"
#include "engine/reference/reference.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;

struct ViewSetup {
  Camera camera;
  CameraFrame frame;
  g::ProjectionParams params;
};

ViewSetup makeSetup(bool ortho, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  ViewSetup setup;
  setup.camera.eye = {3.0 + unit(rng), -4.0 + unit(rng), 2.0 + unit(rng)};
  setup.camera.lookAt = {0.3 * unit(rng), 0.3 * unit(rng), 0.3 * unit(rng)};
  setup.camera.fovYDeg = 35;
  setup.camera.width = 64;
  setup.camera.height = 48;
  setup.camera.ortho = ortho;
  setup.camera.orthoHeight = 3.0;
  setup.frame = cameraFrame(setup.camera);
  const double aspect = double(setup.camera.width) / setup.camera.height;
  const double tanHalf = std::tan(setup.camera.fovYDeg * M_PI / 360.0);
  setup.params.tanHalfX = float(tanHalf * aspect);
  setup.params.tanHalfY = float(tanHalf);
  setup.params.halfX = float(setup.camera.orthoHeight / 2 * aspect);
  setup.params.halfY = float(setup.camera.orthoHeight / 2);
  setup.params.ortho = ortho ? 1 : 0;
  return setup;
}

g::vec3 toCamera(const ViewSetup& setup, const Vec3& world) {
  const Vec3 d = world - setup.camera.eye;
  return g::vec3(float(glm::dot(d, setup.frame.right)), float(glm::dot(d, setup.frame.trueUp)),
                 float(glm::dot(d, setup.frame.forward)));
}

// A tetrahedron as projectCellOnCpu takes it.
g::CellProjection projectTetra(const g::ProjectionParams& params, const g::vec3 p[4], const g::vec4& s, uint32_t frontMask) {
  g::CellGeometry cell{};
  for (int k = 0; k < 4; ++k) {
    cell.points[k] = p[k];
    cell.scalars[k] = s[k];
  }
  return g::projectTetraOnCpu(params, cell, frontMask);
}

// The same through the general overlay (clipping), for comparison.
g::CellProjection overlayTetraByClipping(const g::ProjectionParams& params, const g::vec3 p[4], const g::vec4& s,
                                         uint32_t frontMask) {
  g::CellGeometry cell{};
  for (int k = 0; k < 4; ++k) {
    cell.points[k] = p[k];
    cell.scalars[k] = s[k];
  }
  g::CellFaces faces{};
  faces.count = 4;
  faces.frontMask = frontMask;
  for (int f = 0; f < 4; ++f) faces.corners[f] = g::zooFace(4u, f);
  return g::projectCellOnCpu(params, cell, faces);
}

Ray worldRay(const ViewSetup& setup, g::vec2 ndc) {
  const g::vec3 o = g::rayOrigin(setup.params, ndc), d = g::rayDirection(setup.params, ndc);
  const Vec3 origin = setup.camera.eye + double(o.x) * setup.frame.right + double(o.y) * setup.frame.trueUp;
  const Vec3 dir = double(d.x) * setup.frame.right + double(d.y) * setup.frame.trueUp + double(d.z) * setup.frame.forward;
  return {origin, glm::normalize(dir)};
}

TEST(ProjectionTwin, TetraPiecesMatchReferenceSegments) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int checkedPoints = 0, classOne = 0, classTwo = 0;
  for (int trial = 0; trial < 200; ++trial) {
    ViewSetup setup = makeSetup(trial % 2 == 1, rng);
    Mesh mesh;
    for (int k = 0; k < 4; ++k) mesh.points.push_back({unit(rng), unit(rng), unit(rng)});
    if (tetVolume6(mesh.points[0], mesh.points[1], mesh.points[2], mesh.points[3]) < 0) std::swap(mesh.points[1], mesh.points[2]);
    if (std::abs(tetVolume6(mesh.points[0], mesh.points[1], mesh.points[2], mesh.points[3])) < 0.05) continue;
    std::array<uint32_t, 4> ids{0, 1, 2, 3};
    mesh.addCell(CellType::Tetra, ids, 0);
    std::vector<double> scalar{unit(rng), unit(rng), unit(rng), unit(rng)};
    LinearReference reference(mesh, scalar);

    g::vec3 p[4];
    for (int k = 0; k < 4; ++k) p[k] = toCamera(setup, mesh.points[k]);
    // Arrows as the CPU decides them: front when the eye is on a face's outer side.
    uint32_t frontMask = 0;
    int fronts = 0;
    for (int f = 0; f < 4; ++f) {
      const g::ivec4 fi = g::zooFace(4u, f);
      const Vec3 a = mesh.points[fi.x], b = mesh.points[fi.y], c = mesh.points[fi.z];
      const Vec3 n = glm::cross(b - a, c - a);
      const bool front = setup.camera.ortho ? glm::dot(n, setup.frame.forward) < 0 : glm::dot(n, setup.camera.eye - a) > 0;
      if (front) frontMask |= 1u << f, ++fronts;
    }
    const g::vec4 s{static_cast<float>(scalar[0]), static_cast<float>(scalar[1]), static_cast<float>(scalar[2]), static_cast<float>(scalar[3])};
    const g::CellProjection out = projectTetra(setup.params, p, s, frontMask);
    // Shirley–Tuchman: 3 triangles when one vertex projects inside the
    // others' triangle (1 or 3 front faces), 4 otherwise (2 front faces).
    EXPECT_EQ(out.triangleCount, fronts == 2 ? 4 : 3) << trial;
    EXPECT_EQ(overlayTetraByClipping(setup.params, p, s, frontMask).triangleCount, out.triangleCount) << trial;
    (fronts == 2 ? classTwo : classOne)++;
    for (int t = 0; t < out.triangleCount; ++t)
      for (int corner = 0; corner < 4; ++corner) {
        // The three vertices and the centroid (interpolated screen-linearly).
        g::vec4 surfaces(0.0f);
        g::vec2 ndc(0.0f);
        if (corner < 3) {
          surfaces = out.vertices[3 * t + corner].surfaces;
          ndc = g::vec2(out.vertices[3 * t + corner].position);
        } else {
          for (int k = 0; k < 3; ++k) {
            surfaces += out.vertices[3 * t + k].surfaces / 3.0f;
            ndc += g::vec2(out.vertices[3 * t + k].position) / 3.0f;
          }
        }
        const g::PixelSegment segment = g::pixelSegment(setup.params, surfaces, ndc);
        const std::vector<RaySegment> truth = reference.traceRay(worldRay(setup, ndc));
        const double thickness = truth.empty() ? 0.0 : truth.front().tOut - truth.front().tIn;
        EXPECT_NEAR(segment.thickness, thickness, 2e-4) << trial << " triangle " << t << " corner " << corner;
        if (thickness > 1e-3) {
          EXPECT_NEAR(segment.sFront, truth.front().sIn, 2e-4) << trial;
          EXPECT_NEAR(segment.sBack, truth.front().sOut, 2e-4) << trial;
        }
        ++checkedPoints;
      }
  }
  EXPECT_GT(classOne, 20);
  EXPECT_GT(classTwo, 20);
  EXPECT_GT(checkedPoints, 1000);
}

TEST(ProjectionTwin, PiecesTileTheProjectionOnce) {
  // The pieces' areas add up to the area of the projected tetrahedron's
  // outline (its convex hull): no gap, no overlap.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    ViewSetup setup = makeSetup(false, rng);
    Vec3 world[4];
    for (Vec3& w : world) w = {unit(rng), unit(rng), unit(rng)};
    if (tetVolume6(world[0], world[1], world[2], world[3]) < 0) std::swap(world[1], world[2]);
    g::vec3 p[4];
    for (int k = 0; k < 4; ++k) p[k] = toCamera(setup, world[k]);
    uint32_t frontMask = 0;
    for (int f = 0; f < 4; ++f) {
      const g::ivec4 fi = g::zooFace(4u, f);
      const Vec3 n = glm::cross(world[fi.y] - world[fi.x], world[fi.z] - world[fi.x]);
      if (glm::dot(n, setup.camera.eye - world[fi.x]) > 0) frontMask |= 1u << f;
    }
    const g::CellProjection out = projectTetra(setup.params, p, g::vec4(0.0f), frontMask);
    double area = 0;
    for (int t = 0; t < out.triangleCount; ++t) {
      const g::vec2 a(out.vertices[3 * t].position), b(out.vertices[3 * t + 1].position), c(out.vertices[3 * t + 2].position);
      area += 0.5 * std::abs(double((b - a).x * (c - a).y - (b - a).y * (c - a).x));
    }
    g::vec2 q[4];
    for (int k = 0; k < 4; ++k) q[k] = g::projectToNdc(setup.params, p[k]);
    auto tri = [&](int a, int b, int c) {
      return 0.5 * std::abs(double((q[b] - q[a]).x * (q[c] - q[a]).y - (q[b] - q[a]).y * (q[c] - q[a]).x));
    };
    // The outline's area is the sum of the front faces' projected areas:
    // every point of the outline is covered by exactly one front face.
    double frontArea = 0;
    for (int f = 0; f < 4; ++f)
      if ((frontMask >> f) & 1u) {
        const g::ivec4 fi = g::zooFace(4u, f);
        frontArea += tri(fi.x, fi.y, fi.z);
      }
    EXPECT_NEAR(area, frontArea, 1e-5 * std::max(1.0, frontArea)) << trial;
  }
}

}  // namespace
}  // namespace cellproj

namespace cellproj {
namespace {

// Faces of a zoo cell for projectCell, every face whole (the cells below
// are affine images of the reference shapes, so their quads are planar).
g::CellFaces wholeFaces(CellType type, const Mesh& mesh, const ViewSetup& setup) {
  const ZooType& zt = zoo(type);
  g::CellFaces faces{};
  faces.count = zt.faceCount;
  faces.frontMask = 0;
  for (int f = 0; f < zt.faceCount; ++f) {
    const ZooFace& face = zt.faces[f];
    faces.corners[f] = g::ivec4(face.vertices[0], face.vertices[1], face.vertices[2],
                                face.vertexCount == 4 ? face.vertices[3] : -1);
    const Vec3 a = mesh.points[face.vertices[0]], b = mesh.points[face.vertices[1]], c = mesh.points[face.vertices[2]];
    const Vec3 n = glm::cross(b - a, c - a);
    const bool front = setup.camera.ortho ? glm::dot(n, setup.frame.forward) < 0 : glm::dot(n, setup.camera.eye - a) > 0;
    if (front) faces.frontMask |= 1u << f;
  }
  return faces;
}

TEST(ProjectionTwin, HexahedronGivesTheSevenPolygonsOfFigureOne) {
  std::mt19937 rng(1);
  ViewSetup setup = makeSetup(false, rng);
  setup.camera.eye = {3.1, -2.3, 2.7};  // a generic direction: three faces in front
  setup.camera.lookAt = {0.5, 0.5, 0.5};
  setup.frame = cameraFrame(setup.camera);
  Mesh mesh;
  for (auto& p : referenceVertices(CellType::Hexahedron)) mesh.points.push_back({p[0], p[1], p[2]});
  g::CellGeometry cell{};
  for (int k = 0; k < 8; ++k) {
    cell.points[k] = toCamera(setup, mesh.points[k]);
    cell.scalars[k] = float(k);
  }
  const g::CellProjection out = g::projectCellOnCpu(setup.params, cell, wholeFaces(CellType::Hexahedron, mesh, setup));
  EXPECT_EQ(out.pieceCount, 7);
  EXPECT_EQ(out.triangleCount, 2 * 1 + 5 * 2);  // two triangles and five quadrilaterals
  // The class path finds the same from 24 orientations: front corner 0.
  const g::CellFaces faces = wholeFaces(CellType::Hexahedron, mesh, setup);
  const int corner = g::hexTripodCorner(g::uvec4(8u, 0u, 0u, faces.frontMask));
  ASSERT_GE(corner, 0);
  const g::CellProjection byClass = g::projectHexTripodOnCpu(setup.params, cell, faces, corner);
  EXPECT_EQ(byClass.pieceCount, 7);
  EXPECT_EQ(byClass.triangleCount, 12);
}

TEST(ProjectionTwin, ZooCellPiecesMatchReferenceSegments) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const CellType type = std::array{CellType::Pyramid, CellType::Wedge, CellType::Hexahedron}[trial % 3];
    ViewSetup setup = makeSetup(trial % 2 == 0, rng);
    // An affine image of the reference shape: planar faces, convex.
    glm::dmat3 m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[c][r] = (r == c ? 1.0 : 0.0) + 0.4 * unit(rng);
    if (glm::determinant(m) < 0.2) continue;
    const Vec3 shift{0.3 * unit(rng), 0.3 * unit(rng), 0.3 * unit(rng)};
    Mesh mesh;
    std::vector<uint32_t> ids;
    for (auto& p : referenceVertices(type)) {
      ids.push_back(uint32_t(mesh.points.size()));
      mesh.points.push_back(m * Vec3{p[0] - 0.5, p[1] - 0.5, p[2] - 0.5} + shift);
    }
    mesh.addCell(type, ids, 0);
    std::vector<double> scalar;
    for (size_t k = 0; k < ids.size(); ++k) scalar.push_back(glm::dot(Vec3{0.4, -0.3, 0.7}, mesh.points[k]) + 0.1);
    LinearReference reference(mesh, scalar);
    g::CellGeometry cell{};
    for (size_t k = 0; k < ids.size(); ++k) {
      cell.points[k] = toCamera(setup, mesh.points[k]);
      cell.scalars[k] = float(scalar[k]);
    }
    const g::CellProjection out = g::projectCellOnCpu(setup.params, cell, wholeFaces(type, mesh, setup));
    for (int t = 0; t < out.triangleCount; ++t) {
      g::vec4 surfaces(0.0f);
      g::vec2 ndc(0.0f);
      for (int k = 0; k < 3; ++k) {
        surfaces += out.vertices[3 * t + k].surfaces / 3.0f;
        ndc += g::vec2(out.vertices[3 * t + k].position) / 3.0f;
      }
      const g::PixelSegment segment = g::pixelSegment(setup.params, surfaces, ndc);
      const std::vector<RaySegment> truth = reference.traceRay(worldRay(setup, ndc));
      double thickness = 0;
      for (const RaySegment& s : truth) thickness += s.tOut - s.tIn;
      EXPECT_NEAR(segment.thickness, thickness, 2e-4) << cellTypeName(type) << " trial " << trial << " triangle " << t;
      if (!truth.empty() && thickness > 1e-3) {
        EXPECT_NEAR(segment.sFront, truth.front().sIn, 2e-4);
        EXPECT_NEAR(segment.sBack, truth.back().sOut, 2e-4);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

}  // namespace
}  // namespace cellproj

namespace cellproj {
namespace {

// hexTripodTable again, from the zoo's faces: per corner P, its three
// faces (the front mask), its ring (each face from P in its outward order
// gives P, h(2i+1), h(2i+2), h(2i+3)), the faces in ring order and the
// opposite corner's three faces, whose outward order is the ring's reversed.
TEST(HexTripod, TableFollowsFromTheZooFaces) {
  const ZooType& zt = zoo(CellType::Hexahedron);
  for (int corner = 0; corner < 8; ++corner) {
    const g::uvec4 table = g::hexTripodTable(corner);
    uint32_t mask = 0;
    for (int f = 0; f < 6; ++f)
      for (int k = 0; k < 4; ++k) mask |= uint32_t(zt.faces[f].vertices[k] == corner) << f;
    EXPECT_EQ(table.z, mask) << corner;
    int ring[6];
    for (int k = 0; k < 6; ++k) ring[k] = g::ringCorner(table.x, k);
    const int q = int(table.w);
    for (int i = 0; i < 3; ++i) {
      const int f = int((table.y >> (3 * i)) & 7u);
      const int b = int((table.y >> (9 + 3 * i)) & 7u);
      int at = 0;
      while (zt.faces[f].vertices[at] != corner) ++at;
      for (int k = 1; k < 4; ++k) EXPECT_EQ(int(zt.faces[f].vertices[(at + k) % 4]), ring[(2 * i + k) % 6]) << corner;
      int atQ = 0;
      while (atQ < 4 && zt.faces[b].vertices[atQ] != q) ++atQ;
      ASSERT_LT(atQ, 4) << corner;
      for (int k = 1; k < 4; ++k) EXPECT_EQ(int(zt.faces[b].vertices[(atQ + 4 - k) % 4]), ring[(2 * i + k - 1) % 6]) << corner;
    }
    EXPECT_EQ(g::hexTripodCorner(g::uvec4(8u, 0u, 0u, mask)), corner);
    EXPECT_EQ(g::hexTripodCorner(g::uvec4(8u, 1u, 0u, mask)), -1);  // a split face: the general overlay
  }
  EXPECT_EQ(g::hexTripodCorner(g::uvec4(8u, 0u, 0u, 0x3u)), -1);  // faces 0 and 1 share no corner
  // hexByClass's bitmap says what the two classes' own tests say, for
  // every front mask, whole and with the split sides of a lone face.
  for (uint32_t mask = 0; mask < 64; ++mask)
    for (uint32_t split : {0u, 0x3u, 0x30u}) {
      uint32_t w = 0, bit = 0;
      for (int f = 0; f < 6; ++f) {
        w |= ((mask >> f) & 1u) << bit++;
        if ((split >> f) & 1u) w |= ((mask >> f) & 1u) << bit++;
      }
      const g::uvec4 info(8u, split, 0u, w);
      EXPECT_EQ(g::hexByClass(info), g::hexTripodCorner(info) >= 0 || g::hexLoneFace(info).x >= 0) << mask << " " << split;
    }
}

// The part of the thickness at ndc that a triangle soup covers: the sum
// over the triangles holding it of their interpolated thickness, and how
// many hold it; false when the point lies within `margin` of an edge
// (where float rounding decides which side).
struct Coverage {
  int count = 0;
  double thickness = 0, sFront = 0, sBack = 0;
};

bool coverageAt(const g::ProjectionParams& params, const std::vector<g::ProjectedVertex>& soup, g::vec2 ndc,
                double margin, Coverage* out) {
  *out = {};
  for (size_t t = 0; t + 2 < soup.size(); t += 3) {
    const glm::dvec2 a(soup[t].position), b(soup[t + 1].position), c(soup[t + 2].position), p(ndc);
    const auto cross = [](glm::dvec2 u, glm::dvec2 v) { return u.x * v.y - u.y * v.x; };
    const double area = cross(b - a, c - a);
    if (std::abs(area) < 1e-14) continue;  // empty: covers nothing
    const double wa = cross(b - p, c - p) / area, wb = cross(c - p, a - p) / area, wc = cross(a - p, b - p) / area;
    // Distances to the three edge lines, in ndc.
    const double da = std::abs(wa * area) / glm::length(c - b), db = std::abs(wb * area) / glm::length(a - c),
                 dc = std::abs(wc * area) / glm::length(b - a);
    if (std::min({da, db, dc}) < margin) return false;
    if (wa < 0 || wb < 0 || wc < 0) continue;
    const g::vec4 surfaces = float(wa) * soup[t].surfaces + float(wb) * soup[t + 1].surfaces + float(wc) * soup[t + 2].surfaces;
    const g::PixelSegment segment = g::pixelSegment(params, surfaces, ndc);
    out->count += 1;
    out->thickness += segment.thickness;
    out->sFront = segment.sFront;
    out->sBack = segment.sBack;
  }
  return true;
}

struct TripodCase {
  ViewSetup setup;
  Mesh mesh;
  std::vector<double> scalar;
  g::CellGeometry cell{};
  g::CellFaces faces{};
  int corner = -1;
};

// A hexahedron (an affine image of the unit cube, corners moved by
// `warp`), seen by `setup`; front: a face whose plane the eye is on counts
// as front when onPlaneFront.
TripodCase tripodCase(const ViewSetup& setup, const glm::dmat3& m, const Vec3& shift, double warp, std::mt19937& rng,
                      bool onPlaneFront = false) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  TripodCase c;
  c.setup = setup;
  std::vector<uint32_t> ids;
  for (auto& p : referenceVertices(CellType::Hexahedron)) {
    ids.push_back(uint32_t(c.mesh.points.size()));
    const Vec3 jitter{warp * unit(rng), warp * unit(rng), warp * unit(rng)};
    c.mesh.points.push_back(m * Vec3{p[0] - 0.5, p[1] - 0.5, p[2] - 0.5} + shift + jitter);
  }
  c.mesh.addCell(CellType::Hexahedron, ids, 0);
  for (size_t k = 0; k < 8; ++k) c.scalar.push_back(glm::dot(Vec3{0.4, -0.3, 0.7}, c.mesh.points[k]) + 0.1);
  for (size_t k = 0; k < 8; ++k) {
    c.cell.points[k] = toCamera(setup, c.mesh.points[k]);
    c.cell.scalars[k] = float(c.scalar[k]);
  }
  c.faces = wholeFaces(CellType::Hexahedron, c.mesh, setup);
  if (onPlaneFront) {
    const ZooType& zt = zoo(CellType::Hexahedron);
    for (int f = 0; f < 6; ++f) {
      const auto& v = zt.faces[f].vertices;
      const Vec3 a = c.mesh.points[v[0]];
      const Vec3 n = glm::cross(c.mesh.points[v[1]] - a, c.mesh.points[v[2]] - a);
      const double side = setup.camera.ortho ? -glm::dot(n, setup.frame.forward) : glm::dot(n, setup.camera.eye - a);
      if (std::abs(side) < 1e-12) c.faces.frontMask |= 1u << f;
    }
  }
  c.corner = g::hexTripodCorner(g::uvec4(8u, 0u, 0u, c.faces.frontMask));
  // As the CPU takes a quadrilateral whole (cell_frame.cpp setWholeCell):
  // only when both halves of its diagonal 0-2 face the same way and its
  // projection is convex; else it is split, and drawn by the general
  // overlay.
  const ZooType& zt = zoo(CellType::Hexahedron);
  for (int f = 0; f < 6; ++f) {
    const auto& v = zt.faces[f].vertices;
    bool sides[2];
    for (int half = 0; half < 2; ++half) {
      const Vec3 a = c.mesh.points[v[0]], b = c.mesh.points[v[half == 0 ? 1 : 2]], d = c.mesh.points[v[half == 0 ? 2 : 3]];
      const Vec3 n = glm::cross(b - a, d - a);
      sides[half] = setup.camera.ortho ? glm::dot(n, setup.frame.forward) < 0 : glm::dot(n, setup.camera.eye - a) > 0;
    }
    double turns[4];
    for (int k = 0; k < 4; ++k) {
      const g::vec2 p0 = g::projectToNdc(setup.params, c.cell.points[v[k]]);
      const g::vec2 p1 = g::projectToNdc(setup.params, c.cell.points[v[(k + 1) % 4]]);
      const g::vec2 p2 = g::projectToNdc(setup.params, c.cell.points[v[(k + 2) % 4]]);
      turns[k] = double(g::cross2(p1 - p0, p2 - p1));
    }
    const bool convex = (turns[0] > 0 && turns[1] > 0 && turns[2] > 0 && turns[3] > 0) ||
                        (turns[0] < 0 && turns[1] < 0 && turns[2] < 0 && turns[3] < 0);
    if (warp > 0 && (sides[0] != sides[1] || !convex)) c.corner = -1;
  }
  return c;
}

// Samples the projection's bounding box: the class path and the general
// overlay cover the same points once each, with the same thickness and
// scalars (to 1e-5; planar faces make both exact at every point), and
// both match the reference's ray where planar. Returns the points compared.
int compareTripod(const TripodCase& c, bool planar, std::mt19937& rng, const std::string& what) {
  const g::CellProjection byClass = g::projectHexTripodOnCpu(c.setup.params, c.cell, c.faces, c.corner);
  const g::CellProjection general = g::projectCellOnCpu(c.setup.params, c.cell, c.faces);
  // (Piece counts differ where a piece is empty: the general overlay drops
  // it, the class path fans it into empty triangles.)
  EXPECT_EQ(int(byClass.vertices.size()), 3 * byClass.triangleCount) << what;
  LinearReference reference(c.mesh, c.scalar);
  glm::vec2 low(1e9f), high(-1e9f);
  for (int k = 0; k < 8; ++k) {
    const g::vec2 n = g::projectToNdc(c.setup.params, c.cell.points[k]);
    low = glm::min(low, n);
    high = glm::max(high, n);
  }
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int compared = 0;
  for (int sample = 0; sample < 300; ++sample) {
    const g::vec2 ndc = low + (high - low) * g::vec2(u(rng), u(rng));
    Coverage a, b;
    if (!coverageAt(c.setup.params, byClass.vertices, ndc, 1e-5, &a) ||
        !coverageAt(c.setup.params, general.vertices, ndc, 1e-5, &b))
      continue;
    EXPECT_EQ(a.count, b.count) << what << " at " << ndc.x << ", " << ndc.y;
    EXPECT_LE(a.count, 1) << what;
    if (a.count != 1 || b.count != 1) continue;
    // A warped face taken whole is affine only per carrier half, which a
    // piece may straddle: there each triangulation interpolates its own
    // way, so only the coverage is compared.
    if (planar) {
      EXPECT_NEAR(a.thickness, b.thickness, 1e-5 * std::max(1.0, b.thickness)) << what;
      EXPECT_NEAR(a.sFront, b.sFront, 1e-5) << what;
      EXPECT_NEAR(a.sBack, b.sBack, 1e-5) << what;
      const std::vector<RaySegment> truth = reference.traceRay(worldRay(c.setup, ndc));
      double thickness = 0;
      for (const RaySegment& s : truth) thickness += s.tOut - s.tIn;
      EXPECT_NEAR(a.thickness, thickness, 2e-4) << what;
    }
    ++compared;
  }
  return compared;
}

TEST(HexTripod, MatchesTheGeneralOverlayOnRandomHexahedra) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int cases = 0, warped = 0, points = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const ViewSetup setup = makeSetup(trial % 2 == 0, rng);
    glm::dmat3 m;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) m[col][r] = (r == col ? 1.0 : 0.0) + 0.4 * unit(rng);
    if (glm::determinant(m) < 0.2) continue;
    const Vec3 shift{0.3 * unit(rng), 0.3 * unit(rng), 0.3 * unit(rng)};
    const bool warp = trial % 4 >= 2;
    const TripodCase c = tripodCase(setup, m, shift, warp ? 0.06 : 0.0, rng);
    if (c.corner < 0) continue;
    ++cases;
    warped += warp;
    points += compareTripod(c, !warp, rng, "trial " + std::to_string(trial));
  }
  EXPECT_GT(cases - warped, 60);
  EXPECT_GT(warped, 60);
  EXPECT_GT(points, 20000);
}

// Degenerate projections of the unit cube with the front corner at the
// origin: the eye on the diagonal (P on Q), perspective and orthographic;
// the eye in a diagonal plane (Q on a front spoke, a back spoke on the
// same line); the eye in a face's plane, the face counted front.
TEST(HexTripod, DegenerateProjectionsCoverAsTheGeneralOverlay) {
  std::mt19937 rng(3);
  const std::array<Vec3, 4> eyes{Vec3{-2.0, -2.0, -2.0}, Vec3{-2.0, -2.0, -1.2}, Vec3{-2.6, -0.8, -0.8},
                                 Vec3{0.0, -1.9, -1.1}};
  int compared = 0;
  for (int ortho = 0; ortho < 2; ++ortho)
    for (size_t e = 0; e < eyes.size(); ++e) {
      ViewSetup setup = makeSetup(ortho == 1, rng);
      setup.camera.eye = eyes[e];
      setup.camera.lookAt = {0.5, 0.5, 0.5};
      setup.frame = cameraFrame(setup.camera);
      // The unit cube: corner 0 at the origin.
      const TripodCase c = tripodCase(setup, glm::dmat3(1.0), Vec3{0.5, 0.5, 0.5}, 0.0, rng, e == 3);
      const std::string what = std::string(ortho ? "ortho" : "perspective") + " eye " + std::to_string(e);
      ASSERT_EQ(c.corner, 0) << what;
      compared += compareTripod(c, true, rng, what);
    }
  EXPECT_GT(compared, 1500);
}

}  // namespace
}  // namespace cellproj

namespace cellproj {
namespace {

// The lone-face class against the general overlay and the reference: a
// box seen down an axis (perspective: one front face, the opposite face
// inside it; orthographic: the sides edge-on), random affine boxes seen
// from beyond one face, and a frustum seen from above its small face (five
// front faces, one back).
TEST(HexLoneFace, MatchesTheGeneralOverlay) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int cases = 0, fiveFront = 0, points = 0;
  for (int trial = 0; trial < 60; ++trial) {
    ViewSetup setup = makeSetup(trial % 2 == 1, rng);
    Mesh mesh;
    std::vector<uint32_t> ids;
    const bool frustum = trial % 3 == 2;
    glm::dmat3 m(1.0);
    if (trial % 3 == 1)
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) m[col][r] = (r == col ? 1.0 : 0.0) + 0.15 * unit(rng);
    for (auto& p : referenceVertices(CellType::Hexahedron)) {
      ids.push_back(uint32_t(mesh.points.size()));
      Vec3 q{p[0] - 0.5, p[1] - 0.5, p[2] - 0.5};
      if (frustum && p[2] > 0.5) q = Vec3{0.3 * q.x, 0.3 * q.y, q.z};
      mesh.points.push_back(m * q);
    }
    mesh.addCell(CellType::Hexahedron, ids, 0);
    // Down +z onto the top face (z+, local face 5), a little off the axis
    // except in the first trials and for orthographic views (whose sides are
    // then edge-on).
    const double off = trial < 4 || setup.camera.ortho ? 0.0 : 0.15;
    setup.camera.eye = Vec3{off * unit(rng), off * unit(rng), frustum ? 1.6 : 3.0};
    setup.camera.lookAt = {0.0, 0.0, 0.0};
    setup.camera.up = {0.0, 1.0, 0.0};
    setup.frame = cameraFrame(setup.camera);
    std::vector<double> scalar;
    for (size_t k = 0; k < 8; ++k) scalar.push_back(glm::dot(Vec3{0.4, -0.3, 0.7}, mesh.points[k]) + 0.1);
    g::CellGeometry cell{};
    for (size_t k = 0; k < 8; ++k) {
      cell.points[k] = toCamera(setup, mesh.points[k]);
      cell.scalars[k] = float(scalar[k]);
    }
    const g::CellFaces faces = wholeFaces(CellType::Hexahedron, mesh, setup);
    const g::uvec4 info(8u, 0u, 0u, faces.frontMask);
    const g::ivec2 lone = g::hexLoneFace(info);
    // (Orthographic views off the axis see the sides of a box: three front
    // faces, the tripod's case.)
    if (lone.x < 0) continue;
    EXPECT_EQ(lone.x, frustum && lone.y == 0 ? 4 : 5) << trial;
    EXPECT_FALSE(g::hexTripodCorner(info) >= 0);
    ++cases;
    fiveFront += lone.y == 0;
    const g::CellProjection byClass = g::projectHexLoneFaceOnCpu(setup.params, cell, info, lone);
    const g::CellProjection general = g::projectCellOnCpu(setup.params, cell, faces);
    EXPECT_EQ(byClass.triangleCount, 10);
    LinearReference reference(mesh, scalar);
    glm::vec2 low(1e9f), high(-1e9f);
    for (int k = 0; k < 8; ++k) {
      const g::vec2 n = g::projectToNdc(setup.params, cell.points[k]);
      low = glm::min(low, n);
      high = glm::max(high, n);
    }
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int sample = 0; sample < 300; ++sample) {
      const g::vec2 ndc = low + (high - low) * g::vec2(u(rng), u(rng));
      Coverage a, b;
      if (!coverageAt(setup.params, byClass.vertices, ndc, 1e-5, &a) ||
          !coverageAt(setup.params, general.vertices, ndc, 1e-5, &b))
        continue;
      EXPECT_EQ(a.count, b.count) << trial;
      if (a.count != 1 || b.count != 1) continue;
      EXPECT_NEAR(a.thickness, b.thickness, 1e-5 * std::max(1.0, b.thickness)) << trial;
      EXPECT_NEAR(a.sFront, b.sFront, 1e-5) << trial;
      EXPECT_NEAR(a.sBack, b.sBack, 1e-5) << trial;
      const std::vector<RaySegment> truth = reference.traceRay(worldRay(setup, ndc));
      double thickness = 0;
      for (const RaySegment& s : truth) thickness += s.tOut - s.tIn;
      EXPECT_NEAR(a.thickness, thickness, 2e-4) << trial;
      ++points;
    }
  }
  EXPECT_GT(cases, 45);
  EXPECT_GT(fiveFront, 8);
  EXPECT_GT(points, 8000);
}

}  // namespace
}  // namespace cellproj
