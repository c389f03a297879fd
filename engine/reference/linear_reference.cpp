#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>

#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/reference/line_bvh.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"

namespace cellproj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A hit of the ray's line with an exterior triangle.
struct ExteriorHit {
  double t;
  uint32_t exteriorIndex;
  bool entering;  // the ray crosses the triangle inwards
};

}  // namespace

struct LinearReference::Impl {
  TetMesh tm;
  std::vector<double> scalar;
  // Per tet: s(p) = gradient . p + offset (world coordinates); linear
  // interpolation of the four vertex scalars.
  std::vector<glm::dvec4> linearScalar;
  // Exterior triangles in outward order, as point ids.
  std::vector<std::array<uint32_t, 3>> exteriorTriangles;
  LineBvh bvh;  // over exteriorTriangles

  // The ray's direction and two unit vectors perpendicular to it: the
  // directions of the symbolic perturbation that breaks ties.
  struct RayFrame {
    Vec3 d, u, w;
    explicit RayFrame(const Vec3& direction) : d(direction) {
      const Vec3 axis = std::abs(d.x) < 0.5 ? Vec3{1, 0, 0} : (std::abs(d.y) < 0.5 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
      u = glm::normalize(glm::cross(d, axis));
      w = glm::cross(d, u);
    }
  };

  // Side of the ray (origin o, direction d) against the directed edge a->b,
  // given a = A - o and b = B - o: the Plücker product d . (a x b). The
  // products are the same for (b, a) with the subtraction reversed, so
  // side(b, a) == -side(a, b) bit for bit. An exact zero (the ray meets the
  // edge's line) is decided as if the origin were moved by eps u + eps^2 w
  // (Simulation of Simplicity): the product becomes
  //   d.(a x b) - eps (b - a).w + eps^2 (b - a).u,
  // still antisymmetric, and a real motion of the ray, so every tetrahedron
  // and exterior triangle around an edge or a vertex sees the same moved ray.
  // The ids settle what is left (an edge parallel to the ray).
  static double side(const RayFrame& ray, const Vec3& a, const Vec3& b, uint32_t idA, uint32_t idB) {
    const double s = glm::dot(ray.d, glm::cross(a, b));
    if (s != 0.0) return s;
    const Vec3 e = b - a;
    const double first = -glm::dot(e, ray.w);
    if (first != 0.0) return first;
    const double second = glm::dot(e, ray.u);
    if (second != 0.0) return second;
    return idA < idB ? 1.0 : -1.0;
  }

  // +1: the ray leaves through the outward triangle (a, b, c); -1: enters
  // through it; 0: misses it.
  static int pierce(const RayFrame& ray, const Vec3 p[3], const uint32_t id[3]) {
    const double s0 = side(ray, p[0], p[1], id[0], id[1]);
    const double s1 = side(ray, p[1], p[2], id[1], id[2]);
    const double s2 = side(ray, p[2], p[0], id[2], id[0]);
    if (s0 > 0 && s1 > 0 && s2 > 0) return 1;
    if (s0 < 0 && s1 < 0 && s2 < 0) return -1;
    return 0;
  }

  // Ray parameter where the line meets the plane of (a, b, c), given
  // camera-relative points; the ray's origin is 0.
  static double planeT(const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 n = glm::cross(b - a, c - a);
    const double denominator = glm::dot(n, d);
    if (denominator == 0.0) return std::numeric_limits<double>::quiet_NaN();
    return glm::dot(n, a) / denominator;
  }

  void buildBvh() {
    std::vector<Box> boxes(exteriorTriangles.size());
    for (size_t k = 0; k < boxes.size(); ++k)
      for (uint32_t id : exteriorTriangles[k]) boxes[k].grow(tm.points[id]);
    bvh.build(boxes);
  }

  // Every crossing of the ray's line (both sides of the eye) with the
  // exterior triangles.
  void collectHits(const Ray& ray, std::vector<ExteriorHit>* hits) const {
    hits->clear();
    const RayFrame frame(ray.direction);
    bvh.visitLine(ray.origin, ray.direction, [&](uint32_t index) {
      const auto& tri = exteriorTriangles[index];
      const Vec3 p[3] = {tm.points[tri[0]] - ray.origin, tm.points[tri[1]] - ray.origin, tm.points[tri[2]] - ray.origin};
      const int crossing = pierce(frame, p, tri.data());
      if (crossing == 0) return;
      const double t = planeT(ray.direction, p[0], p[1], p[2]);
      if (std::isnan(t)) return;
      hits->push_back({t, index, crossing < 0});
    });
    std::sort(hits->begin(), hits->end(), [](const ExteriorHit& a, const ExteriorHit& b) {
      return a.t < b.t || (a.t == b.t && a.entering < b.entering);
    });
  }

  // Walks from an entering exterior triangle until the ray leaves the mesh;
  // calls emit(tet, tIn, tOut) for every tetrahedron crossed. Returns the
  // exit parameter.
  template <typename Emit>
  double walk(const Ray& ray, uint32_t exteriorIndex, double tEnter, ReferenceStats* stats, Emit&& emit) const {
    const RayFrame frame(ray.direction);
    uint32_t tet = tm.exterior[exteriorIndex][0];
    uint32_t entryFace = tm.exterior[exteriorIndex][1];
    double tIn = tEnter;
    const uint64_t stepLimit = tm.tets.size() + 64;
    for (uint64_t step = 0; step < stepLimit; ++step) {
      const auto& ids = tm.tets[tet];
      const Vec3 p[4] = {tm.points[ids[0]] - ray.origin, tm.points[ids[1]] - ray.origin,
                         tm.points[ids[2]] - ray.origin, tm.points[ids[3]] - ray.origin};
      int exitFace = -1;
      for (int f = 0; f < 4 && exitFace < 0; ++f) {
        if (f == int(entryFace)) continue;
        const auto& lf = kTetFaces[f];
        const Vec3 q[3] = {p[lf[0]], p[lf[1]], p[lf[2]]};
        const uint32_t qid[3] = {ids[lf[0]], ids[lf[1]], ids[lf[2]]};
        if (pierce(frame, q, qid) > 0) exitFace = f;
      }
      double tOut = tIn;
      if (exitFace < 0) {
        // No face passed the side tests (a degenerate tetrahedron, or a tie
        // the id rule could not make consistent): leave through the nearest
        // plane the ray crosses outwards, at or after tIn.
        ++stats->tieFallbacks;
        double best = kInf;
        for (int f = 0; f < 4; ++f) {
          if (f == int(entryFace)) continue;
          const auto& lf = kTetFaces[f];
          const Vec3 n = glm::cross(p[lf[1]] - p[lf[0]], p[lf[2]] - p[lf[0]]);
          if (glm::dot(n, ray.direction) <= 0) continue;
          const double t = glm::dot(n, p[lf[0]]) / glm::dot(n, ray.direction);
          if (t < best) {
            best = t;
            exitFace = f;
          }
        }
        if (exitFace < 0) {
          ++stats->lostRays;
          return tIn;
        }
        tOut = std::max(best, tIn);
      } else {
        const auto& lf = kTetFaces[exitFace];
        const double t = planeT(ray.direction, p[lf[0]], p[lf[1]], p[lf[2]]);
        tOut = std::isnan(t) ? tIn : std::max(t, tIn);
      }
      emit(tet, tIn, tOut);
      const uint32_t next = tm.across[tet][exitFace];
      if (next == kNoTet) return tOut;
      // The neighbour's entry face is the one it shares with `tet`.
      uint32_t nextEntry = 0;
      for (uint32_t f = 0; f < 4; ++f)
        if (tm.across[next][f] == tet) nextEntry = f;
      tet = next;
      entryFace = nextEntry;
      tIn = tOut;
    }
    ++stats->lostRays;
    return tIn;
  }

  // All segments with t >= ray.tMin (the near plane) along the ray, in order.
  template <typename Emit>
  void trace(const Ray& ray, std::vector<ExteriorHit>* hits, ReferenceStats* stats, Emit&& emit) const {
    collectHits(ray, hits);
    double cursor = -kInf;
    for (size_t h = 0; h < hits->size(); ++h) {
      const ExteriorHit& hit = (*hits)[h];
      if (!hit.entering || hit.t < cursor) continue;
      if (hit.t < ray.tMin) {
        // The interval may lie wholly before the near plane: then skip its walk.
        bool reachesFront = false;
        for (size_t k = h + 1; k < hits->size() && !reachesFront; ++k)
          reachesFront = !(*hits)[k].entering ? (*hits)[k].t > ray.tMin : false;
        if (!reachesFront) continue;
      }
      cursor = walk(ray, hit.exteriorIndex, hit.t, stats, [&](uint32_t tet, double tIn, double tOut) {
        if (tOut <= ray.tMin || tOut <= tIn) return;
        emit(tet, std::max(tIn, ray.tMin), tOut);
      });
    }
  }

  double scalarAt(uint32_t tet, const Ray& ray, double t) const {
    const glm::dvec4& ls = linearScalar[tet];
    const Vec3 p = ray.origin + t * ray.direction;
    return ls.x * p.x + ls.y * p.y + ls.z * p.z + ls.w;
  }
};

LinearReference::LinearReference(const Mesh& mesh, std::vector<double> scalar) : impl_(std::make_unique<Impl>()) {
  CELLPROJ_CHECK(scalar.size() == mesh.pointCount(), "one scalar per point");
  Impl& m = *impl_;
  m.tm = buildTetMesh(mesh);
  m.scalar = std::move(scalar);
  m.linearScalar.resize(m.tm.tets.size());
  for (size_t t = 0; t < m.tm.tets.size(); ++t) {
    const auto& ids = m.tm.tets[t];
    const Vec3 p0 = m.tm.points[ids[0]];
    const glm::dmat3 edges(m.tm.points[ids[1]] - p0, m.tm.points[ids[2]] - p0, m.tm.points[ids[3]] - p0);
    const double det = glm::determinant(edges);
    const double s0 = m.scalar[ids[0]];
    if (det == 0.0 || !std::isfinite(det)) {
      // A flat tetrahedron has no interior for a ray to cross: a constant will do.
      m.linearScalar[t] = {0.0, 0.0, 0.0, (s0 + m.scalar[ids[1]] + m.scalar[ids[2]] + m.scalar[ids[3]]) / 4.0};
      continue;
    }
    // s(p) = s0 + g . (p - p0), with edgesᵀ g = (s1 - s0, s2 - s0, s3 - s0).
    const Vec3 ds{m.scalar[ids[1]] - s0, m.scalar[ids[2]] - s0, m.scalar[ids[3]] - s0};
    const Vec3 g = glm::inverse(glm::transpose(edges)) * ds;
    m.linearScalar[t] = {g.x, g.y, g.z, s0 - glm::dot(g, p0)};
  }
  for (const auto& [tet, face] : m.tm.exterior) {
    const auto& ids = m.tm.tets[tet];
    const auto& lf = kTetFaces[face];
    m.exteriorTriangles.push_back({ids[lf[0]], ids[lf[1]], ids[lf[2]]});
  }
  m.buildBvh();
}

LinearReference::~LinearReference() = default;

uint64_t LinearReference::tetCount() const { return impl_->tm.tets.size(); }
uint32_t LinearReference::parentCell(uint32_t tet) const { return impl_->tm.parentCells[tet]; }

std::vector<RaySegment> LinearReference::traceRay(const Ray& ray) const {
  std::vector<RaySegment> segments;
  std::vector<ExteriorHit> hits;
  ReferenceStats stats;
  impl_->trace(ray, &hits, &stats, [&](uint32_t tet, double tIn, double tOut) {
    segments.push_back({tet, tIn, tOut, impl_->scalarAt(tet, ray, tIn), impl_->scalarAt(tet, ray, tOut)});
  });
  return segments;
}

Image LinearReference::render(const Camera& camera, const SegmentIntegral& integral, const ReferenceOptions& options,
                              ReferenceStats* statsOut) const {
  Timer timer;
  Image image(camera.width, camera.height);
  const CameraFrame frame = cameraFrame(camera);
  const int threadCount =
      options.threads > 0 ? options.threads : std::max(1, int(std::thread::hardware_concurrency()));
  std::atomic<int> nextRow{0}, rowsDone{0};
  bool printedProgress = false;  // written by thread 0 only
  std::vector<ReferenceStats> threadStats(static_cast<size_t>(threadCount));
  auto worker = [&](int threadIndex) {
    std::vector<ExteriorHit> hits;
    hits.reserve(64);
    ReferenceStats& stats = threadStats[size_t(threadIndex)];
    for (int y; (y = nextRow.fetch_add(1)) < camera.height;) {
      for (int x = 0; x < camera.width; ++x) {
        const Ray ray = cameraRay(camera, frame, x + 0.5, y + 0.5);
        double r = 0, g = 0, b = 0, alpha = 0;
        impl_->trace(ray, &hits, &stats, [&](uint32_t tet, double tIn, double tOut) {
          const SegmentColor c =
              integral(impl_->scalarAt(tet, ray, tIn), impl_->scalarAt(tet, ray, tOut), tOut - tIn);
          const double transmit = 1.0 - alpha;
          r += transmit * c.r;
          g += transmit * c.g;
          b += transmit * c.b;
          alpha += transmit * c.alpha;
          ++stats.segments;
        });
        image.at(x, y) = glm::vec4(float(r), float(g), float(b), float(alpha));
        ++stats.rays;
      }
      const int done = ++rowsDone;
      // Progress only for renders that last: after the first second.
      if (options.progress && threadIndex == 0 && timer.elapsedMs() > 1000.0) {
        std::fprintf(stderr, "\rreference: %3d%%", int(100.0 * done / camera.height));
        printedProgress = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int k = 1; k < threadCount; ++k) threads.emplace_back(worker, k);
  worker(0);
  for (std::thread& thread : threads) thread.join();
  if (printedProgress) std::fprintf(stderr, "\rreference: 100%%\n");
  if (statsOut) {
    *statsOut = {};
    for (const ReferenceStats& s : threadStats) {
      statsOut->rays += s.rays;
      statsOut->segments += s.segments;
      statsOut->tieFallbacks += s.tieFallbacks;
      statsOut->lostRays += s.lostRays;
    }
    statsOut->milliseconds = timer.elapsedMs();
  }
  return image;
}

}  // namespace cellproj
