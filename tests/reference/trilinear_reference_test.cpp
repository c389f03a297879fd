// The `trilinear` reference (DESIGN.md §1) against the linear truth where the
// two must agree (planar faces, linear fields), against closed forms and
// quadratures done here, and against ray/patch intersections computed here by
// an independent method (Gauss–Newton on the bilinear patch from a grid of
// starts, not the engine's projected quadratic).
#include "engine/reference/trilinear_reference.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "engine/core/timer.h"
#include "engine/io/generators.h"
#include "engine/io/scene.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/scene_reference.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

using testing::constantOptics;
using testing::linearColorOptics;
using testing::orthoCamera;

std::vector<double> breakpointsOf(const TransferFunction& transfer) {
  return {transfer.breakpoints().begin(), transfer.breakpoints().end()};
}

Camera perspectiveCamera(Vec3 eye, Vec3 lookAt, double fov, int width, int height) {
  Camera camera;
  camera.eye = eye;
  camera.lookAt = lookAt;
  camera.up = {0, 0, 1};
  camera.fovYDeg = fov;
  camera.width = width;
  camera.height = height;
  return camera;
}

LoadedMesh box(std::array<int64_t, 3> cells, std::array<double, 3> gradient = {1, 0, 0}, double twist = 0.0) {
  BoxParams params;
  params.cells = cells;
  params.gradient = gradient;
  params.twistDeg = twist;
  return makeBox(params);
}

std::vector<double> field(const LoadedMesh& loaded) { return loaded.mesh.findPointField("s")->values; }

double totalLength(const std::vector<RaySegment>& segments) {
  double length = 0;
  for (const RaySegment& s : segments) length += s.tOut - s.tIn;
  return length;
}

double maxDifference(const Image& a, const Image& b, int* covered = nullptr) {
  double diff = 0;
  int count = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    for (int c = 0; c < 4; ++c) diff = std::max(diff, double(std::abs(a.pixels[k][c] - b.pixels[k][c])));
    count += a.pixels[k].a > 1e-3f;
  }
  if (covered) *covered = count;
  return diff;
}

// The transfer function of scenes/twisted_shell.toml.
TransferFunction shellTransfer() {
  const std::array<double, 5> rows[] = {{0.00, 0.10, 0.20, 0.90, 0.0}, {0.35, 0.695, 0.725, 0.935, 0.0},
                                        {0.50, 0.95, 0.95, 0.95, 1.8}, {0.60, 0.94, 0.79, 0.78, 3.0},
                                        {0.80, 0.92, 0.47, 0.44, 6.0}, {1.00, 0.90, 0.15, 0.10, 9.0}};
  return TransferFunction::fromRows(rows);
}

// ------------------------------------------------------------------ independent patch intersection

struct Patch {
  Vec3 p[4];  // outward loop of a boundary face
};

// The boundary faces of a mesh (faces met by one cell), as outward loops.
std::vector<Patch> boundaryPatches(const Mesh& mesh) {
  std::map<std::array<uint32_t, 4>, std::pair<int, Patch>> faces;
  for (size_t c = 0; c < mesh.cellCount(); ++c) {
    const ZooType& zt = zoo(mesh.cellTypes[c]);
    auto ids = mesh.cellVertices(c);
    for (int f = 0; f < zt.faceCount; ++f) {
      const ZooFace& face = zt.faces[f];
      EXPECT_EQ(face.vertexCount, 4);  // hexahedral meshes only here
      std::array<uint32_t, 4> key;
      Patch patch;
      for (int k = 0; k < 4; ++k) {
        key[k] = ids[face.vertices[k]];
        patch.p[k] = mesh.points[key[k]];
      }
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, 0, patch);
      ++it->second.first;
    }
  }
  std::vector<Patch> out;
  for (auto& [key, entry] : faces)
    if (entry.first == 1) out.push_back(entry.second);
  return out;
}

Vec3 patchPoint(const Patch& patch, double u, double v) {
  return (1 - u) * (1 - v) * patch.p[0] + u * (1 - v) * patch.p[1] + u * v * patch.p[2] + (1 - u) * v * patch.p[3];
}

// Crossings of the line o + t d with the patch: Gauss–Newton on the part of
// P(u, v) - o perpendicular to d, from a 6x6 grid of starts, roots inside
// [0,1]^2 kept once. Returns (t, +1 leaving / -1 entering).
std::vector<std::pair<double, int>> patchCrossings(const Patch& patch, const Vec3& o, const Vec3& d) {
  std::vector<std::array<double, 4>> roots;  // u, v, t, sign
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double u = -0.1 + 1.2 * i / 5.0, v = -0.1 + 1.2 * j / 5.0;
      bool converged = false;
      for (int iteration = 0; iteration < 60; ++iteration) {
        const Vec3 q = patchPoint(patch, u, v) - o;
        const Vec3 g = q - glm::dot(q, d) * d;
        const Vec3 pu = (1 - v) * (patch.p[1] - patch.p[0]) + v * (patch.p[2] - patch.p[3]);
        const Vec3 pv = (1 - u) * (patch.p[3] - patch.p[0]) + u * (patch.p[2] - patch.p[1]);
        const Vec3 ju = pu - glm::dot(pu, d) * d, jv = pv - glm::dot(pv, d) * d;
        const double a = glm::dot(ju, ju), b = glm::dot(ju, jv), c = glm::dot(jv, jv);
        const double ru = glm::dot(ju, g), rv = glm::dot(jv, g);
        const double det = a * c - b * b;
        if (!(std::abs(det) > 1e-30)) break;
        const double du = (c * ru - b * rv) / det, dv = (a * rv - b * ru) / det;
        u -= du;
        v -= dv;
        if (std::abs(u) > 10 || std::abs(v) > 10) break;
        if (std::abs(du) + std::abs(dv) < 1e-15) {
          converged = true;
          break;
        }
      }
      if (!converged) {
        const Vec3 q = patchPoint(patch, u, v) - o;
        converged = std::isfinite(u) && glm::length(q - glm::dot(q, d) * d) < 1e-13;
      }
      if (!converged || u < 0 || u > 1 || v < 0 || v > 1) continue;
      bool known = false;
      for (auto& r : roots) known |= std::abs(r[0] - u) < 1e-8 && std::abs(r[1] - v) < 1e-8;
      if (known) continue;
      const Vec3 pu = (1 - v) * (patch.p[1] - patch.p[0]) + v * (patch.p[2] - patch.p[3]);
      const Vec3 pv = (1 - u) * (patch.p[3] - patch.p[0]) + u * (patch.p[2] - patch.p[1]);
      roots.push_back(
          {u, v, glm::dot(patchPoint(patch, u, v) - o, d), glm::dot(d, glm::cross(pu, pv)) > 0 ? 1.0 : -1.0});
    }
  std::vector<std::pair<double, int>> out;
  for (auto& r : roots) out.push_back({r[2], int(r[3])});
  return out;
}

// The length of the ray (t >= 0) inside the region bounded by the patches:
// every leaving crossing adds t, every entering one subtracts it.
double chordThroughPatches(const std::vector<Patch>& patches, const Vec3& o, const Vec3& d) {
  double chord = 0;
  for (const Patch& patch : patches)
    for (auto [t, sign] : patchCrossings(patch, o, d))
      if (t > 0) chord += sign * t;
  return chord;
}

// ------------------------------------------------------------------ agreement with the linear truth

TEST(TrilinearReference, PlanarBoxLinearFieldMatchesLinearTruth) {
  // Planar faces and a linear field: the two truths are the same function.
  // A transfer function with breakpoints inside the field's range exercises
  // the breakpoint splits; without the breakpoints the adaptive refinement
  // must get there too.
  const std::array<double, 3> gradient{0.3, -0.5, 0.8};
  LoadedMesh mesh = box({3, 4, 5}, gradient);
  const std::array<double, 5> rows[] = {{-0.5, 0.2, 0.1, 0.9, 0.5}, {0.0, 0.9, 0.3, 0.1, 2.5},
                                        {0.3, 0.1, 0.8, 0.2, 0.2},  {0.6, 0.7, 0.7, 0.7, 3.0},
                                        {0.9, 0.9, 0.1, 0.5, 1.0},  {1.1, 0.3, 0.3, 0.9, 4.0}};
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  LinearReference linear(mesh.mesh, field(mesh));
  TrilinearSettings withBreakpoints;
  withBreakpoints.breakpoints = breakpointsOf(transfer);
  TrilinearReference trilinear(mesh.mesh, field(mesh), withBreakpoints);
  TrilinearReference blind(mesh.mesh, field(mesh));
  const Camera cameras[] = {perspectiveCamera({2.5, -1.7, 2.1}, {0.5, 0.5, 0.5}, 40, 40, 30),
                            orthoCamera({-2.0, 3.0, 2.5}, {0.5, 0.5, 0.5}, {0, 0, 1}, 2.0, 32)};
  for (const Camera& camera : cameras) {
    ReferenceStats stats;
    TrilinearStats details;
    const Image expected = linear.render(camera, transferIntegral(transfer), {}, nullptr);
    const Image image = trilinear.render(camera, transferIntegral(transfer), {}, &stats, &details);
    const Image blindImage = blind.render(camera, transferIntegral(transfer), {}, nullptr);
    int covered = 0;
    EXPECT_LT(maxDifference(image, expected, &covered), 1e-6) << camera.ortho;
    EXPECT_LT(maxDifference(blindImage, expected), 1e-6) << camera.ortho;
    EXPECT_GT(covered, 200);
    EXPECT_EQ(stats.lostRays, 0u);
    EXPECT_EQ(details.newtonFailures, 0u);
    EXPECT_GT(details.breakpointSplits, 0u);
  }
}

TEST(TrilinearReference, ZooCellsLinearFieldMatchesLinearTruth) {
  // Tetrahedron, pyramid, wedge and hexahedron side by side, planar faces,
  // linear field (each type's shape functions reproduce it exactly).
  CellParams params;
  params.type = "all";
  params.gradient = {0.4, 0.7, -0.3};
  params.offset = 0.2;
  LoadedMesh mesh = makeCells(params);
  LinearReference linear(mesh.mesh, field(mesh));
  TrilinearReference trilinear(mesh.mesh, field(mesh));
  const Camera cameras[] = {perspectiveCamera({2.75, -6, 3}, {2.75, 0.5, 0.5}, 40, 64, 24),
                            perspectiveCamera({1.0, 7, -2}, {2.75, 0.5, 0.4}, 45, 64, 24)};
  for (const Camera& camera : cameras) {
    ReferenceStats stats;
    int covered = 0;
    const Image image = trilinear.render(camera, linearColorOptics(1.7), {}, &stats);
    EXPECT_LT(maxDifference(image, linear.render(camera, linearColorOptics(1.7), {}, nullptr), &covered), 1e-6);
    EXPECT_GT(covered, 50);
    EXPECT_EQ(stats.lostRays, 0u);
  }
}

TEST(TrilinearReference, SplitNeighbourPlanarMatchesLinearTruth) {
  // A hexahedron beside a hexahedron split into tetrahedra by the split
  // table: the shared quad is met by two triangles (FaceTopology's split quads).
  Mesh mesh;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= 2; ++i) mesh.points.push_back({0.5 * i, double(j), double(k)});
  auto p = [](int i, int j, int k) { return uint32_t(i + 3 * (j + 2 * k)); };
  auto hex = [&](int i) {
    return std::array<uint32_t, 8>{p(i, 0, 0), p(i + 1, 0, 0), p(i + 1, 1, 0), p(i, 1, 0),
                                   p(i, 0, 1), p(i + 1, 0, 1), p(i + 1, 1, 1), p(i, 1, 1)};
  };
  mesh.addCell(CellType::Hexahedron, hex(0), 0);
  const auto ids = hex(1);
  const TetSplit& split = splitTable(CellType::Hexahedron, diagonalMask(CellType::Hexahedron, ids));
  ASSERT_GT(split.tetCount, 0);
  for (int t = 0; t < split.tetCount; ++t) {
    const std::array<uint32_t, 4> tet{ids[split.tets[t][0]], ids[split.tets[t][1]], ids[split.tets[t][2]],
                                      ids[split.tets[t][3]]};
    mesh.addCell(CellType::Tetra, tet, 1);
  }
  std::vector<double> scalar;
  for (const Vec3& q : mesh.points) scalar.push_back(0.2 + q.x - 0.4 * q.y + 0.7 * q.z);
  LinearReference linear(mesh, scalar);
  TrilinearReference trilinear(mesh, scalar);
  for (const Camera& camera : {perspectiveCamera({-1.5, -2.0, 1.7}, {0.5, 0.5, 0.5}, 40, 32, 32),
                               perspectiveCamera({2.8, 1.9, -1.2}, {0.5, 0.5, 0.5}, 40, 32, 32)}) {
    ReferenceStats stats;
    int covered = 0;
    const Image image = trilinear.render(camera, linearColorOptics(1.2), {}, &stats);
    EXPECT_LT(maxDifference(image, linear.render(camera, linearColorOptics(1.2), {}, nullptr), &covered), 1e-6);
    EXPECT_GT(covered, 200);
    EXPECT_EQ(stats.lostRays, 0u);
    EXPECT_EQ(stats.tieFallbacks, 0u);
  }
  // Along x through the shared face: 1 unit.
  EXPECT_NEAR(totalLength(trilinear.traceRay({{-1, 0.37, 0.61}, {1, 0, 0}})), 1.0, 1e-12);
  // Twisted (the shared quad is then a saddle, its two triangles are not):
  // the walk still crosses between the two sides without getting lost.
  for (Vec3& q : mesh.points) {
    const double angle = 0.6 * q.z, x = q.x - 0.5, y = q.y - 0.5;
    q = {0.5 + x * std::cos(angle) - y * std::sin(angle), 0.5 + x * std::sin(angle) + y * std::cos(angle), q.z};
  }
  TrilinearReference twisted(mesh, scalar);
  for (const Camera& camera : {perspectiveCamera({-1.5, -2.0, 1.7}, {0.5, 0.5, 0.5}, 40, 32, 32),
                               perspectiveCamera({2.8, 1.9, -1.2}, {0.5, 0.5, 0.5}, 40, 32, 32)}) {
    ReferenceStats stats;
    twisted.render(camera, linearColorOptics(1.2), {}, &stats);
    EXPECT_EQ(stats.lostRays, 0u);
  }
}

// ------------------------------------------------------------------ closed forms and quadratures

// Ray against the box [0,1]^3 (slab method): t range inside, or false.
bool slab(const Ray& ray, double* t0, double* t1) {
  double lo = -1e300, hi = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (ray.direction[a] == 0) {
      if (ray.origin[a] < 0 || ray.origin[a] > 1) return false;
      continue;
    }
    double ta = (0 - ray.origin[a]) / ray.direction[a], tb = (1 - ray.origin[a]) / ray.direction[a];
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
  }
  *t0 = std::max(lo, 0.0);
  *t1 = hi;
  return hi > *t0;
}

// A unit cube with vertex values s = x y z: its trilinear interpolant is
// x y z itself, cubic along an oblique ray.
struct CubeXyz {
  Mesh mesh;
  std::vector<double> scalar;
  CubeXyz() {
    LoadedMesh cube = box({1, 1, 1});
    mesh = cube.mesh;
    for (const Vec3& p : mesh.points) scalar.push_back(p.x * p.y * p.z);
  }
};

TEST(TrilinearReference, UnitCubeConstantExtinction) {
  // Any field, here the trilinear s = x y z: alpha = 1 - exp(-tau chord).
  CubeXyz cube;
  TrilinearReference ref(cube.mesh, cube.scalar);
  Camera camera = orthoCamera({0.5, 0.5, 5}, {0.5, 0.5, 0}, {0, 1, 0}, 1.5, 30);
  const Image image = ref.render(camera, constantOptics(2.0), {}, nullptr);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) {
      const double px = -0.25 + 1.5 * (x + 0.5) / 30, py = 1.25 - 1.5 * (y + 0.5) / 30;
      const bool hit = px > 0 && px < 1 && py > 0 && py < 1;
      EXPECT_NEAR(image.at(x, y).a, hit ? 1 - std::exp(-2.0) : 0.0, 1e-6) << x << "," << y;
    }
  // Oblique perspective: alpha = 1 - exp(-tau chord), chord from the slab method.
  const Camera oblique = perspectiveCamera({2.2, -1.6, 1.9}, {0.5, 0.5, 0.5}, 35, 24, 24);
  const Image tilted = ref.render(oblique, constantOptics(1.3), {}, nullptr);
  const CameraFrame frame = cameraFrame(oblique);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      double t0, t1;
      const Ray ray = cameraRay(oblique, frame, x + 0.5, y + 0.5);
      const double chord = slab(ray, &t0, &t1) ? t1 - t0 : 0.0;
      EXPECT_NEAR(tilted.at(x, y).a, 1 - std::exp(-1.3 * chord), 1e-6) << x << "," << y;
    }
}

TEST(TrilinearReference, UnitCubeTrilinearFieldEmission) {
  CubeXyz cube;
  TrilinearReference ref(cube.mesh, cube.scalar);
  const double tau = 1.8;
  for (const Camera& camera : {perspectiveCamera({0.3, 0.4, 3.0}, {0.5, 0.5, 0.5}, 30, 24, 24),
                               perspectiveCamera({2.4, 2.0, 1.9}, {0.5, 0.5, 0.5}, 38, 24, 24)}) {
    TrilinearStats details;
    const Image image = ref.render(camera, linearColorOptics(tau), {}, nullptr, &details);
    EXPECT_EQ(details.newtonFailures, 0u);
    const CameraFrame frame = cameraFrame(camera);
    int inside = 0;
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const Ray ray = cameraRay(camera, frame, x + 0.5, y + 0.5);
        double t0 = 0, t1 = 0, red = 0;
        const bool hit = slab(ray, &t0, &t1);
        if (hit) {
          ++inside;
          // Composite 8-point Gauss–Legendre on 64 panels of ∫ s tau e^{-tau (t - t0)} dt.
          static const double node[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                         0.9602898564975363};
          static const double weight[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                           0.1012285362903763};
          const int panels = 64;
          const double h = (t1 - t0) / panels;
          for (int k = 0; k < panels; ++k)
            for (int n = 0; n < 8; ++n) {
              const double xi = n < 4 ? -node[n] : node[n - 4];
              const double t = t0 + h * (k + 0.5 + 0.5 * xi);
              const Vec3 q = ray.origin + t * ray.direction;
              red += 0.5 * h * weight[n & 3] * q.x * q.y * q.z * tau * std::exp(-tau * (t - t0));
            }
        }
        EXPECT_NEAR(image.at(x, y).r, red, 1e-6) << x << "," << y;
        EXPECT_NEAR(image.at(x, y).a, hit ? 1 - std::exp(-tau * (t1 - t0)) : 0.0, 1e-6);
      }
    EXPECT_GT(inside, 100);
  }
  // Along the main diagonal the scalar at the ends is exact.
  auto segments = ref.traceRay({{-1, -1, -1}, glm::normalize(Vec3{1, 1, 1})});
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_NEAR(segments[0].sIn, 0.0, 1e-14);
  EXPECT_NEAR(segments[0].sOut, 1.0, 1e-14);
  EXPECT_NEAR(segments[0].tOut - segments[0].tIn, std::sqrt(3.0), 1e-12);
}

TEST(TrilinearReference, UnitCubeTrilinearFieldThroughTransferFunction) {
  // s = x y z through a transfer function with kinks in the field's range,
  // against a fine midpoint march of the emission–absorption integral done
  // here; with and without the breakpoints given to the reference.
  CubeXyz cube;
  const std::array<double, 5> rows[] = {{0.0, 0.1, 0.2, 0.9, 0.3},
                                        {0.05, 0.9, 0.4, 0.1, 4.0},
                                        {0.2, 0.2, 0.9, 0.3, 1.0},
                                        {0.45, 1.0, 1.0, 0.2, 6.0},
                                        {1.0, 0.5, 0.1, 0.9, 2.0}};
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  TrilinearSettings settings;
  settings.breakpoints = breakpointsOf(transfer);
  TrilinearReference informed(cube.mesh, cube.scalar, settings);
  TrilinearReference blind(cube.mesh, cube.scalar);
  const Camera camera = perspectiveCamera({2.3, 2.1, 2.0}, {0.5, 0.5, 0.5}, 36, 16, 16);
  const Image a = informed.render(camera, transferIntegral(transfer), {}, nullptr);
  const Image b = blind.render(camera, transferIntegral(transfer), {}, nullptr);
  const CameraFrame frame = cameraFrame(camera);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Ray ray = cameraRay(camera, frame, x + 0.5, y + 0.5);
      double t0, t1;
      glm::dvec3 rgb{0.0};
      double transmittance = 1.0;
      if (slab(ray, &t0, &t1)) {
        const int steps = 40000;
        const double h = (t1 - t0) / steps;
        for (int k = 0; k < steps; ++k) {
          const Vec3 q = ray.origin + (t0 + (k + 0.5) * h) * ray.direction;
          const TransferSample c = transfer.evaluate(q.x * q.y * q.z);
          const double a = -std::expm1(-c.tau * h);
          rgb += transmittance * a * c.color;
          transmittance *= 1 - a;
        }
      }
      const glm::dvec4 expected{rgb, 1 - transmittance};
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(a.at(x, y)[c], expected[c], 1e-6) << x << "," << y << " channel " << c;
        EXPECT_NEAR(b.at(x, y)[c], expected[c], 1e-6) << x << "," << y << " channel " << c;
      }
    }
}

TEST(TrilinearReference, PyramidWedgeHexahedronInterpolateAsVtk) {
  // Warped cells (non-planar quads, off-centre apex) and non-linear vertex
  // values: interpolate() at x(pcoords) gives VTK's sum N_i(pcoords) s_i,
  // up to the pyramid's apex.
  Mesh mesh;
  mesh.points = {{0, 0, 0},     {1.1, 0, 0.05}, {1.0, 0.9, -0.1}, {-0.1, 1.05, 0.1}, {0.3, 0.6, 1.2},  // pyramid
                 {3, 0, 0},     {3, 1.1, 0},    {4.1, 0, 0.1},    {3.1, 0.1, 1},     {3.0, 1.0, 0.9},
                 {4, 0.1, 1.2},  // wedge
                 {6, 0, 0},     {7, 0, 0.1},    {7.1, 1, 0},      {6, 1.1, 0.05},    {6.1, -0.1, 1},
                 {7, 0, 1.2},   {7.2, 1.1, 1},  {5.9, 1, 0.9}};  // hexahedron
  const std::array<uint32_t, 5> pyramid{0, 1, 2, 3, 4};
  const std::array<uint32_t, 6> wedge{5, 6, 7, 8, 9, 10};
  const std::array<uint32_t, 8> hexahedron{11, 12, 13, 14, 15, 16, 17, 18};
  mesh.addCell(CellType::Pyramid, pyramid, 0);
  mesh.addCell(CellType::Wedge, wedge, 1);
  mesh.addCell(CellType::Hexahedron, hexahedron, 2);
  std::vector<double> scalar;
  for (size_t k = 0; k < mesh.points.size(); ++k) scalar.push_back(std::sin(1.7 * double(k)) + 0.3 * double(k % 3));
  TrilinearReference ref(mesh, scalar);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    double r = unit(random), s = unit(random), t = unit(random);
    if (n % 10 == 0) t = 1 - std::pow(10.0, -3.0 - n / 40.0);  // towards the apex, down to 1e-8
    // Pyramid (VTK): N = (1-r)(1-s)(1-t), r(1-s)(1-t), rs(1-t), (1-r)s(1-t), t.
    const double np[5] = {(1 - r) * (1 - s) * (1 - t), r * (1 - s) * (1 - t), r * s * (1 - t), (1 - r) * s * (1 - t),
                          t};
    Vec3 x{0.0};
    double expected = 0;
    for (int k = 0; k < 5; ++k) x += np[k] * mesh.points[pyramid[k]], expected += np[k] * scalar[pyramid[k]];
    EXPECT_NEAR(ref.interpolate(0, x), expected, 1e-9) << r << " " << s << " " << t;
    // Wedge (VTK): N = (1-r-s)(1-t), r(1-t), s(1-t), (1-r-s)t, rt, st, with r + s <= 1.
    if (r + s > 1) r = 1 - r, s = 1 - s;
    const double nw[6] = {(1 - r - s) * (1 - t), r * (1 - t), s * (1 - t), (1 - r - s) * t, r * t, s * t};
    x = Vec3{0.0};
    expected = 0;
    for (int k = 0; k < 6; ++k) x += nw[k] * mesh.points[wedge[k]], expected += nw[k] * scalar[wedge[k]];
    EXPECT_NEAR(ref.interpolate(1, x), expected, 1e-9);
    // Hexahedron: trilinear.
    const double nh[8] = {(1 - r) * (1 - s) * (1 - t), r * (1 - s) * (1 - t), r * s * (1 - t), (1 - r) * s * (1 - t),
                          (1 - r) * (1 - s) * t,       r * (1 - s) * t,       r * s * t,       (1 - r) * s * t};
    x = Vec3{0.0};
    expected = 0;
    for (int k = 0; k < 8; ++k) x += nh[k] * mesh.points[hexahedron[k]], expected += nh[k] * scalar[hexahedron[k]];
    EXPECT_NEAR(ref.interpolate(2, x), expected, 1e-9);
  }
  // At the apex itself the scalar is the apex value.
  EXPECT_NEAR(ref.interpolate(0, mesh.points[4]), scalar[4], 1e-9);
  // Rays through the warped cells: no walk lost.
  ReferenceStats stats;
  ref.render(perspectiveCamera({3.5, -6, 2.5}, {3.5, 0.5, 0.5}, 45, 48, 16), constantOptics(1.0), {}, &stats);
  EXPECT_EQ(stats.lostRays, 0u);
}

// ------------------------------------------------------------------ geometry

TEST(TrilinearReference, PlanarFacesGiveThePlaneCrossings) {
  // Planar quads: every crossing is the plane's to 1e-12 (segment ends on the
  // grid planes x, y, z = 0, 0.5, 1 of a 2x2x2 box).
  LoadedMesh mesh = box({2, 2, 2});
  TrilinearReference ref(mesh.mesh, field(mesh));
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 200; ++n) {
    const Vec3 origin{0.5 + 2.5 * unit(random), 0.5 + 2.5 * unit(random), 0.5 + 2.5 * unit(random)};
    const Vec3 target{0.5 + 0.4 * unit(random), 0.5 + 0.4 * unit(random), 0.5 + 0.4 * unit(random)};
    const Ray ray{origin, glm::normalize(target - origin)};
    const auto segments = ref.traceRay(ray);
    double t0, t1;
    if (!slab(ray, &t0, &t1)) continue;
    ASSERT_FALSE(segments.empty());
    EXPECT_NEAR(segments.front().tIn, t0, 1e-12);
    EXPECT_NEAR(segments.back().tOut, t1, 1e-12);
    for (const RaySegment& s : segments) {
      const Vec3 p = ray.origin + s.tOut * ray.direction;
      double nearest = 1;
      for (int a = 0; a < 3; ++a)
        for (double plane : {0.0, 0.5, 1.0}) nearest = std::min(nearest, std::abs(p[a] - plane));
      EXPECT_LT(nearest, 1e-12);
      EXPECT_NEAR(s.sOut, p.x, 1e-12);  // field s = x
    }
    for (size_t k = 1; k < segments.size(); ++k) EXPECT_EQ(segments[k].tIn, segments[k - 1].tOut);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(TrilinearReference, RaysInInteriorFacePlanesAndAlongEdges) {
  // Rays exactly in the interior planes x = 0.5, y = 0.5, along the edges
  // where they meet, and through grid vertices: thickness counted once.
  LoadedMesh mesh = box({2, 2, 2});
  TrilinearReference ref(mesh.mesh, field(mesh));
  for (Vec3 origin : {Vec3{0.5, 0.3, 5}, Vec3{0.5, 0.5, 5}, Vec3{0.25, 0.5, 5}, Vec3{0.5, 1e-300, 5}}) {
    const auto segments = ref.traceRay({origin, {0, 0, -1}});
    EXPECT_NEAR(totalLength(segments), 1.0, 1e-12) << origin.x << "," << origin.y;
  }
  const auto diagonal = ref.traceRay({Vec3{-1, -1, -1}, glm::normalize(Vec3{1, 1, 1})});
  EXPECT_NEAR(totalLength(diagonal), std::sqrt(3.0), 1e-12);
  for (size_t k = 1; k < diagonal.size(); ++k) EXPECT_EQ(diagonal[k].tIn, diagonal[k - 1].tOut);
  // An image whose pixel centres fall on the grid lines.
  Camera camera = orthoCamera({0.5, 0.5, 5}, {0.5, 0.5, 0}, {0, 1, 0}, 1.0 - 1e-9, 3);
  ReferenceStats stats;
  const Image image = ref.render(camera, constantOptics(1.0), {}, &stats);
  for (const glm::vec4& p : image.pixels) EXPECT_NEAR(p.a, 1 - std::exp(-1.0), 1e-7);
  EXPECT_EQ(stats.lostRays, 0u);
}

// Rays from around a box of the given size towards points near its axis.
Ray aroundTheBlock(int n, double zLow, double zStep) {
  const double a = 0.7 + 0.37 * n, b = 0.3 + 0.113 * n;
  const Vec3 origin{0.5 + 3 * std::cos(a), 0.5 + 3 * std::sin(a), zLow + zStep * (n % 40)};
  const Vec3 target{0.5 + 0.2 * std::cos(b), 0.5 - 0.2 * std::sin(b), 0.2 + 0.015 * (n % 41)};
  return {origin, glm::normalize(target - origin)};
}

TEST(TrilinearReference, TwistedBlockChordsMatchBilinearBoundary) {
  for (double twist : {60.0, 90.0}) {
    LoadedMesh mesh = box({3, 3, 4}, {1, 0, 0}, twist);
    TrilinearReference ref(mesh.mesh, field(mesh));
    const std::vector<Patch> patches = boundaryPatches(mesh.mesh);
    ASSERT_EQ(patches.size(), 2u * (9 + 12 + 12));
    int checked = 0;
    for (int n = 0; n < 80; ++n) {
      const Ray ray = aroundTheBlock(n, -0.4, 0.0451);
      const auto segments = ref.traceRay(ray);
      const double chord = chordThroughPatches(patches, ray.origin, ray.direction);
      EXPECT_NEAR(totalLength(segments), chord, 1e-9) << twist << " " << n;
      for (size_t k = 1; k < segments.size(); ++k) EXPECT_GE(segments[k].tIn, segments[k - 1].tOut);
      checked += chord > 0;
    }
    EXPECT_GT(checked, 50);
  }
}

TEST(TrilinearReference, TwistedBlockRaysInsideALayerPlane) {
  // The twisted block's horizontal faces are planar (the twist keeps z):
  // rays lying in the plane z = 1/2 run along faces, where the edge tests are
  // decided by rounding. The chord is the one through the cross-section at
  // z = 1/2, the unit square turned by half the twist about its centre.
  for (double twist : {60.0, 90.0}) {
    LoadedMesh mesh = box({3, 3, 4}, {1, 0, 0}, twist);
    TrilinearReference ref(mesh.mesh, field(mesh));
    const double angle = 0.5 * twist * 3.14159265358979323846 / 180.0;
    for (int n = 0; n < 40; ++n) {
      const double a = 0.3 + 0.41 * n;
      const Vec3 origin{0.5 + 3 * std::cos(a), 0.5 + 3 * std::sin(a), 0.5};
      const Vec3 target{0.5 + 0.3 * std::cos(1.7 * n), 0.5 + 0.3 * std::sin(1.3 * n), 0.5};
      const Ray ray{origin, glm::normalize(target - origin)};
      // Into the square's frame: rotate by -angle about (0.5, 0.5).
      auto local = [&](const Vec3& p) {
        const double x = p.x - 0.5, y = p.y - 0.5;
        return Vec3{0.5 + x * std::cos(angle) + y * std::sin(angle), 0.5 - x * std::sin(angle) + y * std::cos(angle),
                    0.5};
      };
      const Vec3 o = local(ray.origin);
      const Vec3 d = local(ray.origin + ray.direction) - o;
      double t0, t1;
      const double chord = slab({o, d}, &t0, &t1) ? t1 - t0 : 0.0;
      EXPECT_NEAR(totalLength(ref.traceRay(ray)), chord, 1e-9) << twist << " " << n;
    }
    // A camera at the layer's height looking across it: its middle row lies in the plane.
    Camera camera = perspectiveCamera({0.5, -3.0, 0.5}, {0.5, 0.5, 0.5}, 30, 15, 15);
    ReferenceStats stats;
    ref.render(camera, constantOptics(1.0), {}, &stats);
    EXPECT_EQ(stats.lostRays, 0u);
  }
}

TEST(TrilinearReference, UShapeRaysLeaveAndReenter) {
  // A U of hexahedra (3x1x2 minus the middle top cell), seen through both arms.
  Mesh mesh;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= 3; ++i) mesh.points.push_back({double(i), double(j), double(k)});
  auto p = [](int i, int j, int k) { return uint32_t(i + 4 * (j + 2 * k)); };
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 3; ++i) {
      if (k == 1 && i == 1) continue;
      std::array<uint32_t, 8> ids{p(i, 0, k),     p(i + 1, 0, k),     p(i + 1, 1, k),     p(i, 1, k),
                                  p(i, 0, k + 1), p(i + 1, 0, k + 1), p(i + 1, 1, k + 1), p(i, 1, k + 1)};
      mesh.addCell(CellType::Hexahedron, ids, 0);
    }
  // Warp the top: the arms' tops are non-planar (bilinear) now.
  mesh.points[p(0, 0, 2)].z += 0.3;
  mesh.points[p(3, 1, 2)].z -= 0.2;
  std::vector<double> scalar(mesh.pointCount(), 1.0);
  TrilinearReference ref(mesh, scalar);
  auto segments = ref.traceRay({{-1, 0.5, 1.5}, {1, 0, 0}});
  EXPECT_NEAR(totalLength(segments), 2.0, 1e-12);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(segments[0].tOut, 2.0, 1e-12);  // leaves the left arm at x = 1
  EXPECT_NEAR(segments[1].tIn, 3.0, 1e-12);   // re-enters the right arm at x = 2
  EXPECT_NEAR(segments.back().tOut, 4.0, 1e-12);
  segments = ref.traceRay({{-1, 0.5, 0.5}, {1, 0, 0}});
  EXPECT_NEAR(totalLength(segments), 3.0, 1e-12);
  EXPECT_EQ(segments.size(), 3u);
  // Down through the left arm's warped top: the bilinear top at (0.5, 0.5)
  // is at z = 2 + 0.3/4.
  segments = ref.traceRay({{0.5, 0.5, 5}, {0, 0, -1}});
  EXPECT_NEAR(totalLength(segments), 2.075, 1e-12);
}

TEST(TrilinearReference, EyeInsideTheMesh) {
  LoadedMesh mesh = box({3, 3, 3}, {0, 0, 1});
  TrilinearReference ref(mesh.mesh, field(mesh));
  auto segments = ref.traceRay({{0.4, 0.45, 0.3}, {0, 0, 1}});
  ASSERT_FALSE(segments.empty());
  EXPECT_EQ(segments.front().tIn, 0.0);
  EXPECT_NEAR(segments.front().sIn, 0.3, 1e-12);
  EXPECT_NEAR(totalLength(segments), 0.7, 1e-12);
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
  // Inside a twisted block: the chord from the eye matches the bilinear boundary.
  LoadedMesh twisted = box({3, 3, 4}, {0, 0, 1}, 75);
  TrilinearReference twistedRef(twisted.mesh, field(twisted));
  const std::vector<Patch> patches = boundaryPatches(twisted.mesh);
  for (int n = 0; n < 20; ++n) {
    const Vec3 eye{0.5 + 0.1 * std::cos(n), 0.5 + 0.1 * std::sin(n), 0.1 + 0.04 * n};
    const Vec3 d = glm::normalize(Vec3{std::cos(2.1 * n), std::sin(2.1 * n), 0.6 * std::cos(0.7 * n)});
    const auto inside = twistedRef.traceRay({eye, d});
    ASSERT_FALSE(inside.empty());
    EXPECT_EQ(inside.front().tIn, 0.0);
    EXPECT_NEAR(inside.front().sIn, eye.z, 1e-9);  // s = z is linear in z; twisting keeps z
    EXPECT_NEAR(totalLength(inside), chordThroughPatches(patches, eye, d), 1e-9) << n;
  }
}

TEST(TrilinearReference, MeshBehindTheEyeIsInvisible) {
  LoadedMesh mesh = box({1, 1, 1});
  TrilinearReference ref(mesh.mesh, field(mesh));
  EXPECT_TRUE(ref.traceRay({{0.5, 0.5, 2}, {0, 0, 1}}).empty());
}

TEST(TrilinearReference, TwistedCellCrossedInTwoPieces) {
  // One hexahedron whose top is turned by 90 degrees: its side faces are
  // saddles and its waist at z = 1/2 is the square |x-1/2| + |y-1/2| <= 1/2.
  // A vertical ray at (0.1, 0.1) is inside at the bottom and the top but not
  // at the waist: two pieces of one cell.
  LoadedMesh mesh = box({1, 1, 1}, {0, 0, 1}, 90);
  TrilinearReference ref(mesh.mesh, field(mesh));
  // The cross-section at height z has corners (1-z) B_k + z T_k (the side
  // faces are ruled by those segments); inside-ness of (x, y) by edge signs.
  const Mesh& m = mesh.mesh;
  auto inside = [&](double x, double y, double z) {
    Vec3 c[4];
    for (int k = 0; k < 4; ++k) c[k] = (1 - z) * m.points[m.connectivity[k]] + z * m.points[m.connectivity[4 + k]];
    int sign = 0;
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = c[k], b = c[(k + 1) % 4];
      const double cross = (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
      const int s = cross > 0 ? 1 : -1;
      if (sign == 0) sign = s;
      if (s != sign) return false;
    }
    return true;
  };
  auto lengthInside = [&](double x, double y) {
    // Transitions located by bisection between 2000 samples.
    double length = 0;
    const int n = 2000;
    double start = inside(x, y, 0) ? 0.0 : -1.0;
    for (int k = 1; k <= n; ++k) {
      const double z0 = double(k - 1) / n, z1 = double(k) / n;
      if (inside(x, y, z0) == inside(x, y, z1)) continue;
      double lo = z0, hi = z1;
      const bool first = inside(x, y, z0);
      for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (inside(x, y, mid) == first ? lo : hi) = mid;
      }
      if (first)
        length += lo - start, start = -1;
      else
        start = lo;
    }
    if (start >= 0) length += 1.0 - start;
    return length;
  };
  const auto segments = ref.traceRay({{0.1, 0.1, -1}, {0, 0, 1}});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_EQ(segments[0].tet, 0u);
  EXPECT_EQ(segments[1].tet, 0u);
  EXPECT_GT(segments[1].tIn - segments[0].tOut, 0.1);
  EXPECT_NEAR(totalLength(segments), lengthInside(0.1, 0.1), 1e-9);
  const std::vector<Patch> patches = boundaryPatches(m);
  EXPECT_NEAR(totalLength(segments), chordThroughPatches(patches, {0.1, 0.1, -1}, {0, 0, 1}), 1e-9);
  // The scalar s = z at the piece ends (the twist keeps z).
  for (const RaySegment& s : segments) {
    EXPECT_NEAR(s.sIn, s.tIn - 1, 1e-9);
    EXPECT_NEAR(s.sOut, s.tOut - 1, 1e-9);
  }
  // And a grid of vertical rays: lengths against the cross-sections.
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) {
      const double x = 0.03 + 0.117 * i, y = 0.05 + 0.113 * j;
      EXPECT_NEAR(totalLength(ref.traceRay({{x, y, -1}, {0, 0, 1}})), lengthInside(x, y), 1e-9) << x << "," << y;
    }
}

TEST(TrilinearReference, RayLeavesACellIntoItsNeighbourAndComesBack) {
  // Two twisted hexahedra side by side share a saddle-shaped face; rays that
  // cross it twice go from cell C into D and back into C without leaving the
  // mesh. Some of the rays below do; all must match the independent chord.
  LoadedMesh mesh = box({2, 1, 1}, {0, 0, 1}, 90);
  TrilinearReference ref(mesh.mesh, field(mesh));
  const std::vector<Patch> patches = boundaryPatches(mesh.mesh);
  int backAndForth = 0;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 400; ++n) {
    const Vec3 from{unit(random), unit(random), -0.5}, to{unit(random), unit(random), 1.5};
    const Ray ray{from, glm::normalize(to - from)};
    const auto segments = ref.traceRay(ray);
    EXPECT_NEAR(totalLength(segments), chordThroughPatches(patches, ray.origin, ray.direction), 1e-9) << n;
    for (size_t k = 2; k < segments.size(); ++k)
      if (segments[k].tet == segments[k - 2].tet && segments[k - 1].tet != segments[k].tet &&
          segments[k - 1].tIn == segments[k - 2].tOut && segments[k].tIn == segments[k - 1].tOut)
        ++backAndForth;
  }
  EXPECT_GT(backAndForth, 0);
}

// ------------------------------------------------------------------ quadrature tolerance

TEST(TrilinearReference, QuadratureToleranceOnATwistedShell) {
  // A coarse twisted shell (non-planar quads, smooth non-linear field) with
  // the shell scene's transfer function: the default tolerance against a
  // reference 1e4 times tighter agrees to 1e-6 per pixel and channel.
  TwistedShellParams params;
  params.cells = {10, 6, 5};
  LoadedMesh mesh = makeTwistedShell(params);
  const TransferFunction transfer = shellTransfer();
  TrilinearSettings normal, fine;
  normal.breakpoints = fine.breakpoints = breakpointsOf(transfer);
  fine.tolerance = 1e-10;
  fine.maxDepth = 24;
  Camera camera = perspectiveCamera({8.5217, 3.1342, 3.9404}, {-0.0368, 0.0191, 1.5}, 30, 32, 24);
  TrilinearStats a, b;
  ReferenceStats stats;
  const Image coarse =
      TrilinearReference(mesh.mesh, field(mesh), normal).render(camera, transferIntegral(transfer), {}, &stats, &a);
  const Image precise =
      TrilinearReference(mesh.mesh, field(mesh), fine).render(camera, transferIntegral(transfer), {}, nullptr, &b);
  int covered = 0;
  EXPECT_LT(maxDifference(coarse, precise, &covered), 1e-6);
  EXPECT_GT(covered, 150);
  EXPECT_GT(b.pieces, 2 * a.pieces);  // the finer one really is finer
  EXPECT_EQ(stats.lostRays, 0u);
  EXPECT_EQ(a.newtonFailures, 0u);
  EXPECT_EQ(a.depthCapped, 0u);
}

// ------------------------------------------------------------------ benchmark (not a test)

// Run with --gtest_also_run_disabled_tests in a Release build.
TEST(TrilinearReference, DISABLED_TwistedShellSceneBenchmark) {
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  const LoadedMesh loaded = loadSceneMesh(scene);
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  TrilinearSettings settings;
  settings.breakpoints = breakpointsOf(transfer);
  Timer build;
  TrilinearReference ref(loaded.mesh, sceneScalar(scene, loaded.mesh), settings);
  const double buildMs = build.elapsedMs();
  ReferenceStats stats;
  TrilinearStats details;
  const Image image = ref.render(scene.camera, transferIntegral(transfer), {}, &stats, &details);
  std::printf(
      "trilinear twisted shell %dx%d: build %.0f ms, render %.0f ms; %llu rays, %llu cell segments, "
      "%llu pieces, %llu breakpoint splits, %llu depth-capped, %llu Newton failures, %llu tie fallbacks, "
      "%llu lost\n",
      image.width, image.height, buildMs, stats.milliseconds, (unsigned long long)stats.rays,
      (unsigned long long)stats.segments, (unsigned long long)details.pieces,
      (unsigned long long)details.breakpointSplits, (unsigned long long)details.depthCapped,
      (unsigned long long)details.newtonFailures, (unsigned long long)stats.tieFallbacks,
      (unsigned long long)stats.lostRays);
  ReferenceStats linearStats;
  const Image linear = LinearReference(loaded.mesh, sceneScalar(scene, loaded.mesh))
                           .render(scene.camera, transferIntegral(transfer), {}, &linearStats);
  double diff = 0, mean = 0;
  for (size_t k = 0; k < image.pixels.size(); ++k) {
    const double d = std::abs(image.pixels[k].a - linear.pixels[k].a);
    diff = std::max(diff, d);
    mean += d;
  }
  std::printf("linear truth: %.0f ms; trilinear - linear alpha: max %.4g, mean %.4g\n", linearStats.milliseconds, diff,
              mean / double(image.pixels.size()));
  EXPECT_EQ(stats.lostRays, 0u);
}

}  // namespace
}  // namespace cellproj
