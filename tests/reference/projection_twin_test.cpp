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
