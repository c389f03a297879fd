#include "engine/view/view_state.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "engine/core/error.h"
#include "engine/mesh/zoo.h"

namespace cellproj {

namespace {

// Shewchuk's orient3d static bound, (7 + 56 eps) eps with eps = 2^-53: the
// computed determinant of three difference vectors is within it times the
// permanent of the exact one. The differences here are taken from the
// face's first vertex (b - a, c - a made once, eye - a per frame), the same
// arithmetic with the roles of the vertices permuted.
constexpr double kEpsilon = 1.1102230246251565e-16;
constexpr double kOrient3dBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;


}  // namespace

FilteredPlane::FilteredPlane(const Vec3& a, const Vec3& b, const Vec3& c) : a_(a) {
  const Vec3 u = b - a, v = c - a;
  normal_ = glm::cross(u, v);
  permanent_ = Vec3(std::abs(u.y * v.z) + std::abs(u.z * v.y), std::abs(u.z * v.x) + std::abs(u.x * v.z),
                    std::abs(u.x * v.y) + std::abs(u.y * v.x));
}

Side FilteredPlane::sideOfEye(const Vec3& eye, const Vec3& b, const Vec3& c, bool* exact, double* slack) const {
  const Vec3 w = eye - a_;
  const double det = glm::dot(normal_, w);
  const double bound = kOrient3dBound * glm::dot(permanent_, glm::abs(w));
  if (slack) {
    // The exact determinant D(eye) is affine in the eye with gradient the
    // exact normal, within 8 eps of the permanent of the computed one per
    // component (the differences' and the products' roundings); |D| is at
    // least |det| - bound. So the sign holds while the eye moves less than
    // (|det| - bound) / |n|, with |n| bounded by the computed normal's
    // length (its rounding, a few eps, covered by 1e-14) plus that error's
    // 1-norm; the last factor covers the rounding of this quotient and of
    // the caller's path length. (The 1-norm in place of the length, which
    // saved a square root, kept 0.80 of the planes at 931,000 cells
    // against 0.85: BM_ViewUpdate/7/2, 31 -> 29 ms.)
    const double gradient = glm::length(normal_) * (1.0 + 1e-14) +
                            8.0 * kEpsilon * (permanent_.x + permanent_.y + permanent_.z);
    *slack = std::abs(det) > bound && gradient > 0 ? (std::abs(det) - bound) / gradient * (1.0 - 1e-9) : 0.0;
  }
  if (det > bound) return Side::Positive;
  if (det < -bound) return Side::Negative;
  *exact = true;
  return sideOfPlane(a_, b, c, eye);
}

Side FilteredPlane::sideOfViewDirection(const Vec3& viewDirection, const Vec3& b, const Vec3& c, bool* exact) const {
  // The eye at infinity along -viewDirection: the sign of n . (-d). The
  // direction is exact, so the bound of the differences-free product holds.
  const Vec3 d = -viewDirection;
  const double det = glm::dot(normal_, d);
  const double bound = kOrient3dBound * glm::dot(permanent_, glm::abs(d));
  if (det > bound) return Side::Positive;
  if (det < -bound) return Side::Negative;
  *exact = true;
  return sideOfDirection(a_, b, c, d);
}

std::array<uint8_t, 3> quadHalf(const std::array<uint8_t, 4>& q, bool oneThree, int half) {
  if (!oneThree) return half == 0 ? std::array<uint8_t, 3>{q[0], q[1], q[2]} : std::array<uint8_t, 3>{q[0], q[2], q[3]};
  return half == 0 ? std::array<uint8_t, 3>{q[1], q[2], q[3]} : std::array<uint8_t, 3>{q[1], q[3], q[0]};
}

namespace {

// The face's corners (local) and, for a quadrilateral, whether its
// lowest-index diagonal runs from corner 1 to 3.
struct LocalFace {
  std::array<uint8_t, 4> corners{};
  int count = 3;
  bool oneThree = false;
};

LocalFace localFace(const Mesh& mesh, uint32_t cell, int f) {
  const ZooType& zt = zoo(mesh.cellTypes[cell]);
  const ZooFace& face = zt.faces[f];
  LocalFace result;
  result.count = face.vertexCount;
  for (int k = 0; k < face.vertexCount; ++k) result.corners[k] = face.vertices[k];
  if (face.vertexCount == 4) {
    int quad = 0;
    while (zt.quadFaces[quad] != f) ++quad;
    result.oneThree = (diagonalMask(mesh.cellTypes[cell], mesh.cellVertices(cell)) >> quad) & 1u;
  }
  return result;
}

// The global ids of plane `half` of a cell's local face, as the topology
// knows them (Mesh::identity): both cells of a face name it alike.
std::array<uint32_t, 3> planeIdsOf(const Mesh& mesh, uint32_t cell, const LocalFace& face, int half) {
  auto ids = mesh.cellVertices(cell);
  std::array<uint8_t, 3> local = face.count == 3 ? std::array<uint8_t, 3>{face.corners[0], face.corners[1], face.corners[2]}
                                                 : quadHalf(face.corners, face.oneThree, half);
  return {mesh.identity(ids[local[0]]), mesh.identity(ids[local[1]]), mesh.identity(ids[local[2]])};
}

// 0: the same triangle, same orientation; 1: reversed; -1: another triangle.
int compareTriangles(const std::array<uint32_t, 3>& a, const std::array<uint32_t, 3>& b) {
  for (int r = 0; r < 3; ++r) {
    if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return 0;
    if (a[0] == b[r] && a[1] == b[(r + 2) % 3] && a[2] == b[(r + 1) % 3]) return 1;
  }
  return -1;
}

}  // namespace

// Where cameraRay's pixel rays pierce the image plane: the pixel coordinates
// (x right, y down, pixel centres at k + 0.5) of a world point; false when
// it is not in front of the eye (perspective).
struct PixelProjector {
  const Camera& camera;
  CameraFrame frame;
  double tanHalf, aspect;
  explicit PixelProjector(const Camera& c)
      : camera(c),
        frame(cameraFrame(c)),
        tanHalf(std::tan(c.fovYDeg * 3.14159265358979323846 / 360.0)),
        aspect(double(c.width) / double(c.height)) {}
  bool project(const Vec3& point, glm::dvec2* pixel) const {
    const Vec3 d = point - camera.eye;
    const double x = glm::dot(d, frame.right), y = glm::dot(d, frame.trueUp), z = glm::dot(d, frame.forward);
    double u, v;
    if (camera.ortho) {
      const double half = camera.orthoHeight / 2.0;
      u = x / (half * aspect);
      v = y / half;
    } else {
      if (!(z > 0.0)) return false;
      u = x / (z * tanHalf * aspect);
      v = y / (z * tanHalf);
    }
    *pixel = glm::dvec2((u + 1.0) * 0.5 * camera.width, (1.0 - v) * 0.5 * camera.height);
    return true;
  }
};

namespace {

// Rows a sliver may span before the test stops looking and says yes (a
// cell close to the eye).
constexpr int64_t kMaxSliverRows = 4096;

// The x-interval where the row at height y crosses triangle (a, b, c),
// edges included; false when the row misses it.
bool rowSpan(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, double y, double* low, double* high) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const glm::dvec2* corners[3] = {&a, &b, &c};
  for (int k = 0; k < 3; ++k) {
    const glm::dvec2& p = *corners[k];
    const glm::dvec2& q = *corners[(k + 1) % 3];
    if (y < std::min(p.y, q.y) || y > std::max(p.y, q.y)) continue;
    if (p.y == q.y) {
      lo = std::min({lo, p.x, q.x});
      hi = std::max({hi, p.x, q.x});
      continue;
    }
    const double x = p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  *low = lo;
  *high = hi;
  return lo <= hi;
}

}  // namespace

ViewState::ViewState(const Mesh& mesh, const FaceTopology& topology) : mesh_(mesh), topology_(topology) {
  const size_t faceCount = topology.faces.size();
  planeIds_.resize(2 * faceCount);
  arrows_.assign(2 * faceCount, 0);
  quads_.resize(faceCount);
  for (size_t fi = 0; fi < faceCount; ++fi) {
    const FaceRecord& record = topology.faces[fi];
    quads_[fi] = record.vertexCount == 4;
    const uint32_t cell = record.cells[0];
    const LocalFace face = localFace(mesh, cell, record.localFaces[0]);
    for (int half = 0; half < (face.count == 4 ? 2 : 1); ++half) {
      const std::array<uint32_t, 3> ids = planeIdsOf(mesh, cell, face, half);
      planeIds_[2 * fi + half] = ids;
    }
  }
  const size_t cellCount = mesh.cellCount();
  cellFaceRefs_.resize(topology.cellFaces.size());
  reflexFolds_.assign(cellCount, 0);
  for (uint32_t cell = 0; cell < cellCount; ++cell) {
    const ZooType& zt = zoo(mesh.cellTypes[cell]);
    for (int f = 0; f < zt.faceCount; ++f) {
      const uint32_t fi = topology.faceOf(cell, f);
      const LocalFace face = localFace(mesh, cell, f);
      const std::array<uint32_t, 3> mine = planeIdsOf(mesh, cell, face, 0);
      int orientation = compareTriangles(mine, planeIds_[2 * fi]);
      uint32_t swap = 0;
      if (orientation < 0 && face.count == 4) {
        orientation = compareTriangles(mine, planeIds_[2 * fi + 1]);
        swap = 1;
      }
      CELLPROJ_CHECK(orientation >= 0, "cell ", cell, " face ", f, " does not match its distinct face ", fi);
      cellFaceRefs_[topology.cellFaceOffsets[cell] + f] = uint32_t(fi) << 2 | swap << 1 | uint32_t(orientation);
      if (face.count != 4) continue;
      // The fold is reflex for this cell when half 1's off-diagonal corner
      // lies outside (strictly on the outer side of) half 0's plane.
      const std::array<uint8_t, 3> h0 = quadHalf(face.corners, face.oneThree, 0);
      const uint8_t off = face.oneThree ? face.corners[0] : face.corners[3];
      auto ids = mesh.cellVertices(cell);
      if (sideOfPlane(mesh.points[ids[h0[0]]], mesh.points[ids[h0[1]]], mesh.points[ids[h0[2]]],
                      mesh.points[ids[off]]) == Side::Positive)
        reflexFolds_[cell] |= uint8_t(1u << f);
    }
  }
  alwaysSubdivide_ = cellsReflexAtCellEdges(mesh);
  problemCells_.assign(cellCount, 0);
  foldConflicts_.assign(cellCount, 0);
  exteriorConvex_ = checkExteriorConvex();
}

bool ViewState::checkExteriorConvex() const {
  // The exterior triangles (outward: a face's planes are oriented as its
  // first, here only, cell sees it), each undirected edge with the
  // triangles on it.
  std::vector<std::array<uint32_t, 3>> triangles;
  for (uint32_t fi : topology_.exteriorFaces) {
    triangles.push_back(planeIds_[2 * fi]);
    if (topology_.faces[fi].vertexCount == 4) triangles.push_back(planeIds_[2 * fi + 1]);
  }
  if (triangles.empty()) return false;
  std::unordered_map<uint64_t, std::array<uint32_t, 3>> edges;  // edge -> (count, triangle, triangle)
  edges.reserve(triangles.size() * 3);
  for (uint32_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      auto& entry = edges.try_emplace(key, std::array<uint32_t, 3>{0, 0, 0}).first->second;
      if (entry[0] < 2) entry[1 + entry[0]] = t;
      ++entry[0];
    }
  // Closed (two triangles per edge), no reflex edge, one piece.
  std::vector<uint32_t> parent(triangles.size());
  for (uint32_t t = 0; t < parent.size(); ++t) parent[t] = t;
  auto root = [&](uint32_t t) {
    while (parent[t] != t) t = parent[t] = parent[parent[t]];
    return t;
  };
  for (const auto& [key, entry] : edges) {
    if (entry[0] != 2) return false;
    const std::array<uint32_t, 3>& first = triangles[entry[1]];
    const std::array<uint32_t, 3>& second = triangles[entry[2]];
    uint32_t opposite = second[0];
    for (uint32_t v : second)
      if (v != uint32_t(key >> 32) && v != uint32_t(key & 0xffffffffu)) opposite = v;
    if (sideOfPlane(mesh_.points[first[0]], mesh_.points[first[1]], mesh_.points[first[2]], mesh_.points[opposite]) ==
        Side::Positive)
      return false;
    parent[root(entry[1])] = root(entry[2]);
  }
  const uint32_t one = root(0);
  for (uint32_t t = 1; t < parent.size(); ++t)
    if (root(t) != one) return false;
  return true;
}

bool ViewState::foldSliverHoldsPixel(uint32_t cell, int f, const PixelProjector& projector) const {
  // A ray crosses the cell in two pieces only through both halves of the
  // fold, so only where their projections overlap; pixel rays sample that
  // sliver at the pixel centres (cameraRay's), on its edges included.
  const LocalFace face = localFace(mesh_, cell, f);
  const std::array<uint8_t, 3> h0 = quadHalf(face.corners, face.oneThree, 0);
  const uint8_t off = face.oneThree ? face.corners[0] : face.corners[3];
  auto ids = mesh_.cellVertices(cell);
  glm::dvec2 p, q, r, s;
  if (!projector.project(mesh_.points[ids[h0[0]]], &p) || !projector.project(mesh_.points[ids[h0[1]]], &q) ||
      !projector.project(mesh_.points[ids[h0[2]]], &r) || !projector.project(mesh_.points[ids[off]], &s))
    return true;  // reaching behind the eye: no claim
  // Halves (p, q, r) and (p, r, s) share the diagonal p-r.
  // Rows of pixel centres that both halves reach; in each, the overlap of
  // the two halves' spans holds a pixel centre or not.
  const Camera& camera = projector.camera;
  const double low = std::max(std::min({p.y, q.y, r.y}), std::min({p.y, r.y, s.y}));
  const double high = std::min(std::max({p.y, q.y, r.y}), std::max({p.y, r.y, s.y}));
  const int64_t y0 = std::max<int64_t>(0, int64_t(std::ceil(low - 0.5)));
  const int64_t y1 = std::min<int64_t>(camera.height - 1, int64_t(std::floor(high - 0.5)));
  if (y1 - y0 > kMaxSliverRows) return true;
  for (int64_t y = y0; y <= y1; ++y) {
    const double centre = double(y) + 0.5;
    double lo0, hi0, lo1, hi1;
    if (!rowSpan(p, q, r, centre, &lo0, &hi0) || !rowSpan(p, r, s, centre, &lo1, &hi1)) continue;
    const double lo = std::max(lo0, lo1), hi = std::min(hi0, hi1);
    if (lo > hi) continue;
    const int64_t x0 = std::max<int64_t>(0, int64_t(std::ceil(lo - 0.5)));
    const int64_t x1 = std::min<int64_t>(camera.width - 1, int64_t(std::floor(hi - 0.5)));
    if (x0 <= x1) return true;
  }
  return false;
}

void ViewState::update(const Camera& camera, ThreadPool* pool, std::span<const glm::vec2> screen) {
  ThreadPool serial(1);
  ThreadPool& threads = pool ? *pool : serial;
  // Partial statistics per worker (integer counts: any order sums alike).
  chunkStats_.assign(size_t(threads.threads()), ViewStats{});
  const size_t faceCount = topology_.faces.size();
  const Vec3 direction = camera.lookAt - camera.eye;
  if (!screen.empty()) quadConvex_.resize(faceCount);
  // Work in proportion to what changed: a face whose arrows cannot have
  // changed since they were decided (the eye has moved less than its
  // distance from either plane, measured along the eye's path) keeps them.
  // Orthographic views decide every face; so does every 256th frame, which
  // bounds the path length a float `until_` must hold.
  const bool coherent = !camera.ortho && lastPerspective_ && (++coherentFrames_ & 255u) != 0;
  if (coherent) {
    odometer_ += glm::length(camera.eye - lastEye_);
  } else {
    odometer_ = 0;
    coherentFrames_ = 0;
  }
  lastEye_ = camera.eye;
  lastPerspective_ = !camera.ortho;
  until_.resize(faceCount);
  const double odometer = odometer_;
  threads.parallelFor(faceCount, [&](size_t begin, size_t end, int worker) {
    // Counted here and added once: the workers' entries share cache lines.
    ViewStats stats;
    for (size_t fi = begin; fi < end; ++fi) {
      const int planes = quads_[fi] ? 2 : 1;
      stats.planes += planes;
      const int8_t* sides = &arrows_[2 * fi];
      if (coherent && odometer < double(until_[fi])) {
        stats.planesKept += planes;
      } else {
        double faceSlack = std::numeric_limits<double>::infinity();
        for (int half = 0; half < planes; ++half) {
          const size_t p = 2 * fi + half;
          const std::array<uint32_t, 3>& ids = planeIds_[p];
          const Vec3 &b = mesh_.points[ids[1]], &c = mesh_.points[ids[2]];
          const FilteredPlane plane(mesh_.points[ids[0]], b, c);
          bool exact = false;
          double slack = 0;
          const Side side = camera.ortho ? plane.sideOfViewDirection(direction, b, c, &exact)
                                         : plane.sideOfEye(camera.eye, b, c, &exact, &slack);
          faceSlack = std::min(faceSlack, slack);
          arrows_[p] = int8_t(side);
          stats.exactFallbacks += exact;
          stats.onPlane += side == Side::OnPlane;
        }
        // As a float, rounded below: nearest rounding moves a positive x
        // by at most 2^-24 x, less than the 2^-22 x taken off first.
        const double until = (odometer + faceSlack) * (1.0 - 0x1p-22);
        until_[fi] = faceSlack > 0 ? float(until) : -std::numeric_limits<float>::infinity();
      }
      stats.problemFaces += planes == 2 && sides[0] != sides[1];
      if (planes == 2 && !screen.empty()) {
        // The halves hold the corners in the face's order from some corner:
        // (q0 q1 q2), (q0 q2 q3) or (q1 q2 q3), (q1 q3 q0).
        const std::array<uint32_t, 3>&h0 = planeIds_[2 * fi], &h1 = planeIds_[2 * fi + 1];
        const std::array<uint32_t, 4> q = canonicalQuad({h0[0], h0[1], h0[2], h1[2]});
        int positive = 0, negative = 0;
        for (int k = 0; k < 4; ++k) {
          const glm::vec2 e0 = screen[q[(k + 1) % 4]] - screen[q[k]], e1 = screen[q[(k + 2) % 4]] - screen[q[(k + 1) % 4]];
          const float cross = e0.x * e1.y - e0.y * e1.x;
          positive += cross > 0;
          negative += cross < 0;
        }
        quadConvex_[fi] = positive == 4 || negative == 4;
      }
    }
    chunkStats_[size_t(worker)].add(stats);
  });
  const size_t cellCount = mesh_.cellCount();
  const PixelProjector projector(camera);
  threads.parallelFor(cellCount, [&](size_t begin, size_t end, int worker) {
    ViewStats stats;
    for (uint32_t cell = uint32_t(begin); cell < uint32_t(end); ++cell) {
      uint8_t problem = 0, conflict = 0;
      for (uint8_t folds = reflexFolds_[cell]; folds != 0 && !problem; folds &= uint8_t(folds - 1)) {
        const int f = __builtin_ctz(folds);
        if (arrow(cell, f, 0) == arrow(cell, f, 1)) continue;
        stats.foldsSeenFromBothSides += 1;
        conflict = 1;
        problem = foldSliverHoldsPixel(cell, f, projector);
      }
      problemCells_[cell] = problem;
      foldConflicts_[cell] = conflict;
      stats.foldConflictCells += conflict;
      stats.problemCells += problem;
      stats.alwaysSubdivided += alwaysSubdivide_[cell];
    }
    chunkStats_[size_t(worker)].add(stats);
  });
  ViewStats total;
  for (const ViewStats& part : chunkStats_) total.add(part);
  stats_ = total;
}

}  // namespace cellproj
