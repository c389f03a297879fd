// The `trilinear` truth (see trilinear_reference.h for the model).
//
// Conventions used throughout this file.
//
// Faces. Every distinct face of FaceTopology is computed in one canonical
// form: its vertices in the order of the local face of FaceRecord::cells[0]
// (outward for that cell). Both cells of an interior face therefore get
// bit-identical crossings (t, face parameters, direction), which is what lets
// the walk hand a crossing from one cell to the next without gaps or double
// counting. Each (cell, local face) "slot" records whether the cell's outward
// normal agrees with the canonical one (orient = +1) or not (-1).
//
// Patch parameters. A quadrilateral with canonical vertices P0..P3 is
//   P(u, v) = (1-u)(1-v) P0 + u(1-v) P1 + u v P2 + (1-u) v P3,  (u, v) in [0,1]^2,
// with normal Pu x Pv, outward for cells[0] (P0..P3 counter-clockwise from
// outside). A triangle's parameters (u, v) are the barycentrics of P1 and P2.
//
// Parametric coordinates of the cells (xi). Hexahedron, wedge, tetrahedron:
// VTK's (r, s, t) and VTK's shape functions
//   hexahedron  N = (1-r)(1-s)(1-t), r(1-s)(1-t), rs(1-t), (1-r)s(1-t), (1-r)(1-s)t, r(1-s)t, rst, (1-r)st
//   wedge       N = (1-r-s)(1-t), r(1-t), s(1-t), (1-r-s)t, rt, st
//   tetrahedron N = 1-r-s-t, r, s, t.
// Pyramid: VTK's shape functions N = (1-r)(1-s)(1-t), r(1-s)(1-t), rs(1-t),
// (1-r)s(1-t), t, whose map collapses the whole top of the unit cube onto the
// apex, so (r, s) are undefined there and Newton in (r, s, t) degrades near
// it. We use the collapsed coordinates (a, b, t) = ((1-t) r, (1-t) s, t):
//   x = X0 + a E + b F + t (X4 - X0) + (a b / (1-t)) G,  E = X1-X0, F = X3-X0, G = X0-X1+X2-X3,
// the same field, with derivatives bounded on the whole cell (a, b <= 1-t), so
// the inversion is as well conditioned at the apex as at the base. In these
// coordinates every face of every type is the affine image of the face's own
// parameters, so a face crossing gives the cell's xi exactly.
//
// Orientation tests. Which face a ray pierces near an edge or a vertex is
// decided by the same Plücker side test as the linear truth, with its
// symbolic perturbation (so every face around an edge or vertex sees the same
// infinitesimally moved ray): a patch crossing farther than kEdgeBand (in
// parameter units) from an edge is decided by its (u, v); one nearer is
// decided for that edge by the sign of side(edge) x (d . n), which is the
// planar rule applied to the tangent plane (a patch's edges are straight
// lines lying in its tangent planes). A ray lying in the plane of a planar
// face meets that face's edges with products that are rounding noise rather
// than exact zeros; the decisions stay consistent edge by edge, and the walk
// crosses such a face with no length where they disagree across it (see
// walk). A crossing at a grazing angle (sine below kGrazing) is none.
#include "engine/reference/trilinear_reference.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>
#include <type_traits>

#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/mesh/topology.h"
#include "engine/reference/line_bvh.h"

namespace cellproj {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint32_t kNone = UINT32_MAX;

// Preliminary window for roots of the patch quadratic, before Newton polish.
constexpr double kRootWindow = 1e-3;
// Parameter distance to an edge below which the edge's side test decides
// (far above the 1e-15 error of the polished parameters, far below anything
// a real crossing needs).
constexpr double kEdgeBand = 1e-7;
// A crossing at an angle whose sine is below this is a ray lying in the face:
// no crossing (the face is computed canonically, so both cells agree).
constexpr double kGrazing = 1e-11;
// The root id that marks a crossing of a face the ray lies in (see walk).
constexpr uint8_t kGrazingRoot = 7;

double sq(double x) { return x * x; }

// ---------------------------------------------------------------- ray frame

struct RayContext {
  Vec3 o, d;  // origin, unit direction
  Vec3 u, w;  // unit vectors perpendicular to d: projection axes and the perturbation directions
  double tMin;  // where the ray starts (the near plane)
  explicit RayContext(const Ray& ray) : o(ray.origin), d(ray.direction), tMin(ray.tMin) {
    const Vec3 axis = std::abs(d.x) < 0.5 ? Vec3{1, 0, 0} : (std::abs(d.y) < 0.5 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    u = glm::normalize(glm::cross(d, axis));
    w = glm::cross(d, u);
  }
};

// The linear truth's side test (engine/reference/linear_reference.cpp): the
// Plücker product d . (a x b) of the ray against the directed edge a->b
// (origin-relative points), an exact zero decided by the symbolic
// perturbation of the origin by eps u + eps^2 w, then by the ids. side(b, a)
// == -side(a, b) bit for bit.
double side(const RayContext& ray, const Vec3& a, const Vec3& b, uint32_t idA, uint32_t idB) {
  const double s = glm::dot(ray.d, glm::cross(a, b));
  if (s != 0.0) return s;
  const Vec3 e = b - a;
  const double first = -glm::dot(e, ray.w);
  if (first != 0.0) return first;
  const double second = glm::dot(e, ray.u);
  if (second != 0.0) return second;
  return idA < idB ? 1.0 : -1.0;
}

// Solves [c0 c1 c2] x = r by Cramer's rule; false when singular.
bool solve3(const Vec3& c0, const Vec3& c1, const Vec3& c2, const Vec3& r, Vec3* x) {
  const Vec3 c12 = glm::cross(c1, c2);
  const double det = glm::dot(c0, c12);
  if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
  *x = Vec3{glm::dot(r, c12), glm::dot(c0, glm::cross(r, c2)), glm::dot(c0, glm::cross(c1, r))} / det;
  return std::isfinite(x->x) && std::isfinite(x->y) && std::isfinite(x->z);
}

// ---------------------------------------------------------------- face crossings

// One crossing of the ray's line with a face, in the face's canonical form.
struct FaceHit {
  double t;      // ray parameter (world length from the origin)
  double u, v;   // patch parameters, or barycentrics of P1, P2 for a triangle
  int8_t dir;    // +1: along the canonical normal (out of cells[0]); -1: against it
  uint8_t root;  // index of the crossing on its face, in order of t
};

// p: origin-relative vertices.
int intersectTriangle(const RayContext& ray, const Vec3 p[3], const uint32_t id[3], FaceHit* out) {
  const double s0 = side(ray, p[0], p[1], id[0], id[1]);
  const double s1 = side(ray, p[1], p[2], id[1], id[2]);
  const double s2 = side(ray, p[2], p[0], id[2], id[0]);
  int dir = 0;
  if (s0 > 0 && s1 > 0 && s2 > 0) dir = 1;
  if (s0 < 0 && s1 < 0 && s2 < 0) dir = -1;
  if (dir == 0) return 0;
  const Vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
  const double den = glm::dot(n, ray.d);
  if (!(std::abs(den) > kGrazing * glm::length(n))) return 0;
  // Barycentrics from the unperturbed Plücker products (areas of the
  // projected sub-triangles); clamped, they only seed the cell's xi.
  const double b0 = std::max(0.0, dir * glm::dot(ray.d, glm::cross(p[1], p[2])));
  const double b1 = std::max(0.0, dir * glm::dot(ray.d, glm::cross(p[2], p[0])));
  const double b2 = std::max(0.0, dir * glm::dot(ray.d, glm::cross(p[0], p[1])));
  const double sum = b0 + b1 + b2;
  out->t = glm::dot(n, p[0]) / den;
  out->u = sum > 0 ? b1 / sum : 1.0 / 3.0;
  out->v = sum > 0 ? b2 / sum : 1.0 / 3.0;
  out->dir = int8_t(dir);
  out->root = 0;
  return 1;
}

Vec3 bilinear(const Vec3 p[4], double u, double v) {
  return (1 - u) * (1 - v) * p[0] + u * (1 - v) * p[1] + u * v * p[2] + (1 - u) * v * p[3];
}

// Ray against the bilinear patch p[0..3] (origin-relative): at most two
// crossings, sorted by t, with alternating directions. The line is projected
// onto the plane perpendicular to it (axes u, w), where the patch equation
// A + uE + vF + uvG = 0 gives a quadratic in u (solved without cancellation);
// v follows, and Newton on P(u, v) = t d in 3-D polishes (u, v, t) to
// rounding level, which makes planar quads agree with their plane to ~1e-15.
int intersectPatch(const RayContext& ray, const Vec3 p[4], const uint32_t id[4], FaceHit out[2]) {
  double px[4], py[4];
  for (int k = 0; k < 4; ++k) {
    px[k] = glm::dot(p[k], ray.u);
    py[k] = glm::dot(p[k], ray.w);
  }
  // The patch lies in the convex hull of its corners: a line strictly
  // outside their projected box misses it (for the perturbed line too).
  auto allPositive = [](const double* a) { return a[0] > 0 && a[1] > 0 && a[2] > 0 && a[3] > 0; };
  auto allNegative = [](const double* a) { return a[0] < 0 && a[1] < 0 && a[2] < 0 && a[3] < 0; };
  if (allPositive(px) || allNegative(px) || allPositive(py) || allNegative(py)) return 0;

  const double ax = px[0], ay = py[0];
  const double ex = px[1] - px[0], ey = py[1] - py[0];
  const double fx = px[3] - px[0], fy = py[3] - py[0];
  const double gx = px[0] - px[1] + px[2] - px[3], gy = py[0] - py[1] + py[2] - py[3];
  // (A + uE) x (F + uG) = 0.
  const double c2 = ex * gy - ey * gx;
  const double c1 = (ax * gy - ay * gx) + (ex * fy - ey * fx);
  const double c0 = ax * fy - ay * fx;
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (!(disc >= 0)) return 0;
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  double roots[2];
  int rootCount = 0;
  if (c2 != 0) roots[rootCount++] = q / c2;
  if (q != 0) roots[rootCount++] = c0 / q;

  struct Candidate {
    double t, u, v, dn;
  } found[2];
  int foundCount = 0;
  for (int k = 0; k < rootCount; ++k) {
    double u = roots[k];
    if (!(u >= -kRootWindow && u <= 1 + kRootWindow)) continue;
    const double dx = fx + u * gx, dy = fy + u * gy;
    const double nx = ax + u * ex, ny = ay + u * ey;
    const double dd = dx * dx + dy * dy;
    if (!(dd > 0)) continue;
    double v = -(nx * dx + ny * dy) / dd;
    if (!(v >= -kRootWindow && v <= 1 + kRootWindow)) continue;
    // Newton on F(u, v, t) = P(u, v) - t d.
    Vec3 point = bilinear(p, u, v);
    double t = glm::dot(point, ray.d);
    bool ok = true;
    for (int iteration = 0; iteration < 6; ++iteration) {
      const Vec3 pu = (1 - v) * (p[1] - p[0]) + v * (p[2] - p[3]);
      const Vec3 pv = (1 - u) * (p[3] - p[0]) + u * (p[2] - p[1]);
      Vec3 step;
      if (!solve3(pu, pv, -ray.d, -(point - t * ray.d), &step)) {
        ok = false;
        break;
      }
      u += step.x;
      v += step.y;
      t += step.z;
      point = bilinear(p, u, v);
      if (std::abs(step.x) + std::abs(step.y) < 1e-15) break;
    }
    if (!ok || !std::isfinite(t)) continue;
    const Vec3 pu = (1 - v) * (p[1] - p[0]) + v * (p[2] - p[3]);
    const Vec3 pv = (1 - u) * (p[3] - p[0]) + u * (p[2] - p[1]);
    const Vec3 normal = glm::cross(pu, pv);
    const double dn = glm::dot(ray.d, normal);
    if (!(std::abs(dn) > kGrazing * glm::length(normal))) continue;
    // Inside test, edge by edge: edge k runs from P[k] to P[k+1]; c is the
    // parameter distance to it, positive inside.
    const double distance[4] = {v, 1 - u, 1 - v, u};
    bool inside = true;
    for (int e = 0; e < 4 && inside; ++e) {
      if (distance[e] > kEdgeBand) continue;
      if (distance[e] < -kEdgeBand) {
        inside = false;
        break;
      }
      const int f = (e + 1) & 3;
      inside = side(ray, p[e], p[f], id[e], id[f]) * dn > 0;
    }
    if (!inside) continue;
    found[foundCount++] = {t, u, v, dn};
  }
  if (foundCount == 2) {
    // A tangent line: the two roots are one touching point. No crossing.
    if (std::abs(found[0].u - found[1].u) < 1e-9 && std::abs(found[0].v - found[1].v) < 1e-9) return 0;
    if (found[1].t < found[0].t) std::swap(found[0], found[1]);
    // A hyperbolic paraboloid separates space: its crossings alternate in
    // direction. Near tangency the sign of the smaller d.n is the doubtful one.
    if ((found[0].dn > 0) == (found[1].dn > 0)) {
      Candidate& weak = std::abs(found[0].dn) < std::abs(found[1].dn) ? found[0] : found[1];
      weak.dn = -weak.dn;
    }
  }
  for (int k = 0; k < foundCount; ++k)
    out[k] = {found[k].t, found[k].u, found[k].v, int8_t(found[k].dn > 0 ? 1 : -1), uint8_t(k)};
  return foundCount;
}

// ---------------------------------------------------------------- cell maps

// Parametric coordinates of each type's local vertices (see the top).
constexpr double kHexXi[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                 {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
constexpr double kWedgeXi[6][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
constexpr double kTetXi[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
constexpr double kPyramidXi[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}};

const double (*parametricVertices(CellType type))[3] {
  switch (type) {
    case CellType::Hexahedron:
      return kHexXi;
    case CellType::Wedge:
      return kWedgeXi;
    case CellType::Pyramid:
      return kPyramidXi;
    case CellType::Tetra:
      break;
  }
  return kTetXi;
}

Vec3 parametricCentre(CellType type) {
  switch (type) {
    case CellType::Hexahedron:
      return {0.5, 0.5, 0.5};
    case CellType::Wedge:
      return {1.0 / 3, 1.0 / 3, 0.5};
    case CellType::Pyramid:
      return {0.4, 0.4, 0.2};  // (r, s, t) = (0.5, 0.5, 0.2)
    case CellType::Tetra:
      break;
  }
  return {0.25, 0.25, 0.25};
}

// The shape map of one cell and its scalar, in monomial form over
//   1, r, s, t, rs, rt, st, rst            (hexahedron, wedge, tetrahedron)
//   1, a, b, t, ab/(1-t)                   (pyramid, collapsed coordinates)
// with positions relative to the ray origin (small numbers near the camera).
struct CellMap {
  bool pyramid = false;
  Vec3 c[8];
  double k[8];
  double scale = 1.0;  // the cell's bounding-box diagonal
};

void buildCellMap(CellType type, const Vec3* x, const double* s, double scale, CellMap* m) {
  m->pyramid = type == CellType::Pyramid;
  m->scale = scale;
  auto fill = [&](auto* c, const auto* X) {
    using T = std::remove_reference_t<decltype(c[0])>;
    for (int i = 0; i < 8; ++i) c[i] = T(0);
    switch (type) {
      case CellType::Hexahedron:
        c[0] = X[0];
        c[1] = X[1] - X[0];
        c[2] = X[3] - X[0];
        c[3] = X[4] - X[0];
        c[4] = X[0] - X[1] + X[2] - X[3];
        c[5] = X[0] - X[1] - X[4] + X[5];
        c[6] = X[0] - X[3] - X[4] + X[7];
        c[7] = -X[0] + X[1] - X[2] + X[3] + X[4] - X[5] + X[6] - X[7];
        break;
      case CellType::Wedge:
        c[0] = X[0];
        c[1] = X[1] - X[0];
        c[2] = X[2] - X[0];
        c[3] = X[3] - X[0];
        c[5] = X[0] - X[1] - X[3] + X[4];
        c[6] = X[0] - X[2] - X[3] + X[5];
        break;
      case CellType::Pyramid:
        c[0] = X[0];
        c[1] = X[1] - X[0];
        c[2] = X[3] - X[0];
        c[3] = X[4] - X[0];
        c[4] = X[0] - X[1] + X[2] - X[3];
        break;
      case CellType::Tetra:
        c[0] = X[0];
        c[1] = X[1] - X[0];
        c[2] = X[2] - X[0];
        c[3] = X[3] - X[0];
        break;
    }
  };
  fill(m->c, x);
  fill(m->k, s);
}

// 1 - t for the pyramid's collapsed term, kept away from 0: inside the cell
// a, b <= 1 - t, so the term and its derivatives stay bounded as t -> 1.
inline double apexGap(double t) { return std::max(1.0 - t, 1e-12); }

// Position and its derivatives with respect to xi.
void evaluate(const CellMap& m, const Vec3& xi, Vec3* x, Vec3* dr, Vec3* ds, Vec3* dt) {
  const double r = xi.x, s = xi.y, t = xi.z;
  if (m.pyramid) {
    const double g = apexGap(t);
    const double ra = r / g, sb = s / g;  // VTK's (r, s)
    *x = m.c[0] + r * m.c[1] + s * m.c[2] + t * m.c[3] + (r * sb) * m.c[4];
    *dr = m.c[1] + sb * m.c[4];
    *ds = m.c[2] + ra * m.c[4];
    *dt = m.c[3] + (ra * sb) * m.c[4];
    return;
  }
  *x = m.c[0] + r * m.c[1] + s * m.c[2] + t * m.c[3] + (r * s) * m.c[4] + (r * t) * m.c[5] + (s * t) * m.c[6] +
       (r * s * t) * m.c[7];
  *dr = m.c[1] + s * m.c[4] + t * m.c[5] + (s * t) * m.c[7];
  *ds = m.c[2] + r * m.c[4] + t * m.c[6] + (r * t) * m.c[7];
  *dt = m.c[3] + r * m.c[5] + s * m.c[6] + (r * s) * m.c[7];
}

double scalarAt(const CellMap& m, const Vec3& xi) {
  const double r = xi.x, s = xi.y, t = xi.z;
  if (m.pyramid) return m.k[0] + r * m.k[1] + s * m.k[2] + t * m.k[3] + (r * s / apexGap(t)) * m.k[4];
  return m.k[0] + r * m.k[1] + s * m.k[2] + t * m.k[3] + r * s * m.k[4] + r * t * m.k[5] + s * t * m.k[6] +
         r * s * t * m.k[7];
}

// Newton's method for x(xi) = target from the start in *xi, damped by step
// halving when the residual grows. Converged: residual below 1e-12 of the
// cell's size (or rounding of the coordinates); then the scalar's error is
// ~1e-12 of its variation across the cell.
bool invert(const CellMap& m, const Vec3& target, Vec3* xi) {
  const double tolerance2 = sq(std::max(1e-12 * m.scale, 1e-15 * glm::length(target)));
  Vec3 x, dr, ds, dt;
  evaluate(m, *xi, &x, &dr, &ds, &dt);
  Vec3 residual = target - x;
  double r2 = glm::dot(residual, residual);
  for (int iteration = 0; iteration < 40; ++iteration) {
    if (r2 <= tolerance2) return true;
    Vec3 step;
    if (!solve3(dr, ds, dt, residual, &step)) return false;
    double lambda = 1.0;
    bool improved = false;
    for (int halving = 0; halving < 12; ++halving, lambda *= 0.5) {
      const Vec3 trial = *xi + lambda * step;
      Vec3 tx, tr, ts, tt;
      evaluate(m, trial, &tx, &tr, &ts, &tt);
      const Vec3 trialResidual = target - tx;
      const double trial2 = glm::dot(trialResidual, trialResidual);
      if (trial2 < r2) {
        *xi = trial;
        x = tx, dr = tr, ds = ts, dt = tt;
        residual = trialResidual;
        r2 = trial2;
        improved = true;
        break;
      }
    }
    if (!improved) return r2 <= 1e6 * tolerance2;  // stalled at rounding level
  }
  return r2 <= 1e6 * tolerance2;
}

// ---------------------------------------------------------------- BVH (line_bvh.h)

// A crossing of the ray's line with an exterior face, from the cell's side.
struct BoundaryHit {
  FaceHit hit;
  uint32_t slot;
  bool entering;
};

// The crossings a walk has made most recently: a crossing is used once, even
// when rounding puts a later crossing at the same t.
struct RecentCrossings {
  uint32_t face[8];
  uint8_t root[8];
  int count = 0, next = 0;
  void add(uint32_t f, uint8_t r) {
    face[next] = f;
    root[next] = r;
    next = (next + 1) & 7;
    count = std::min(count + 1, 8);
  }
  bool has(uint32_t f, uint8_t r) const {
    for (int k = 0; k < count; ++k)
      if (face[k] == f && root[k] == r) return true;
    return false;
  }
};

// One sample of the scalar along a cell segment.
struct Sample {
  double t;
  double s;
  Vec3 xi;
};

SegmentColor composite(const SegmentColor& front, const SegmentColor& back) {
  const double transmit = 1.0 - front.alpha;
  return {front.r + transmit * back.r, front.g + transmit * back.g, front.b + transmit * back.b,
          front.alpha + transmit * back.alpha};
}

double colorDistance(const SegmentColor& a, const SegmentColor& b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b), std::abs(a.alpha - b.alpha)});
}

}  // namespace

// ================================================================= Impl

struct TrilinearReference::Impl {
  std::vector<Vec3> points;
  std::vector<double> scalar;
  std::vector<CellType> types;
  std::vector<uint32_t> cellOffsets, connectivity;
  std::vector<double> cellScale;  // bounding-box diagonal per cell
  TrilinearSettings settings;
  double lengthScale = 1.0;  // the mesh's bounding-box diagonal

  // Per distinct face: its canonical vertices.
  struct Face {
    uint8_t count;
    uint32_t ids[4];
  };
  std::vector<Face> faces;
  // Per (cell, local face), at slotOffsets[cell] + localFace.
  struct Slot {
    uint32_t face;
    uint32_t across;  // the other cell's slot of the same face; kNone: a boundary slot (see build)
    uint32_t cell;
    int8_t orient;     // +1: the cell's outward normal is the canonical one
    uint8_t local[4];  // cell-local vertex index of canonical vertex k
  };
  std::vector<uint32_t> slotOffsets;
  std::vector<Slot> slots;

  std::vector<uint32_t> boundarySlots;  // slots of faces with one cell, or three and more
  LineBvh bvh;  // over boundarySlots

  // ------------------------------------------------------------ construction

  void build(const Mesh& mesh) {
    points = mesh.points;
    types = mesh.cellTypes;
    cellOffsets = mesh.cellOffsets;
    connectivity = mesh.connectivity;
    const size_t cellCount = mesh.cellCount();
    Box all;
    cellScale.resize(cellCount);
    for (size_t c = 0; c < cellCount; ++c) {
      Box box;
      for (uint32_t id : mesh.cellVertices(c)) box.grow(points[id]);
      all.grow(box);
      cellScale[c] = glm::length(box.hi - box.lo);
    }
    lengthScale = cellCount ? std::max(glm::length(all.hi - all.lo), 1e-300) : 1.0;

    const FaceTopology topology = buildFaceTopology(mesh);
    slotOffsets = topology.cellFaceOffsets;
    faces.resize(topology.faces.size());
    for (size_t f = 0; f < topology.faces.size(); ++f) {
      const FaceRecord& record = topology.faces[f];
      const uint32_t cell = record.cells[0];
      const ZooFace& zf = zoo(types[cell]).faces[record.localFaces[0]];
      Face& face = faces[f];
      face.count = zf.vertexCount;
      for (int k = 0; k < 4; ++k)
        face.ids[k] = k < zf.vertexCount ? connectivity[cellOffsets[cell] + zf.vertices[k]] : kNone;
    }
    // A quadrilateral met by the two triangles of a neighbour split into
    // tetrahedra (FaceTopology::splitQuads) is, for this truth, a bilinear
    // patch on one side and two flat triangles on the other: different
    // surfaces when the quad is not planar, with slivers of gap or overlap
    // between them. All three faces are treated as exterior faces: each
    // side's walk ends there and the other side is entered from the
    // boundary hits (trace() counts overlaps once).
    std::vector<bool> split(faces.size(), false);
    for (const auto& quad : topology.splitQuads)
      for (uint32_t f : quad) split[f] = true;

    slots.resize(topology.cellFaces.size());
    for (size_t c = 0; c < cellCount; ++c) {
      const ZooType& zt = zoo(types[c]);
      auto ids = mesh.cellVertices(c);
      for (int lf = 0; lf < zt.faceCount; ++lf) {
        const uint32_t index = slotOffsets[c] + uint32_t(lf);
        Slot& slot = slots[index];
        slot.face = topology.cellFaces[index];
        slot.cell = uint32_t(c);
        const Face& face = faces[slot.face];
        const ZooFace& zf = zt.faces[lf];
        uint32_t own[4];
        for (int k = 0; k < zf.vertexCount; ++k) own[k] = ids[zf.vertices[k]];
        for (int k = 0; k < face.count; ++k) {
          slot.local[k] = 0;
          for (int v = 0; v < zt.vertexCount; ++v)
            if (ids[v] == face.ids[k]) slot.local[k] = uint8_t(v);
        }
        // Same cyclic order as the canonical loop?
        int at = 0;
        for (int k = 0; k < face.count; ++k)
          if (own[k] == face.ids[0]) at = k;
        slot.orient = own[(at + 1) % face.count] == face.ids[1] ? 1 : -1;
        const FaceRecord& record = topology.faces[slot.face];
        slot.across = kNone;
        if (record.cellCount == 2 && !split[slot.face]) {
          const int other = record.cells[0] == c ? 1 : 0;
          slot.across = slotOffsets[record.cells[other]] + record.localFaces[other];
        } else {
          boundarySlots.push_back(index);
        }
      }
    }
    buildBvh();
  }

  void buildBvh() {
    std::vector<Box> boxes(boundarySlots.size());
    for (size_t k = 0; k < boxes.size(); ++k) {
      const Face& face = faces[slots[boundarySlots[k]].face];
      for (int v = 0; v < face.count; ++v) boxes[k].grow(points[face.ids[v]]);
    }
    bvh.build(boxes);
  }

  // ------------------------------------------------------------ geometry queries

  int faceHits(uint32_t faceIndex, const RayContext& ray, FaceHit out[2]) const {
    const Face& face = faces[faceIndex];
    Vec3 p[4];
    for (int k = 0; k < face.count; ++k) p[k] = points[face.ids[k]] - ray.o;
    return face.count == 3 ? intersectTriangle(ray, p, face.ids, out) : intersectPatch(ray, p, face.ids, out);
  }

  // The cell's xi at a crossing of one of its faces: exact, because each face
  // of each type is the affine image of its parameters in xi (see the top).
  Vec3 xiAt(uint32_t slotIndex, const FaceHit& hit) const {
    const Slot& slot = slots[slotIndex];
    const auto* ref = parametricVertices(types[slot.cell]);
    const double u = hit.u, v = hit.v;
    Vec3 xi{0.0};
    if (faces[slot.face].count == 4) {
      const double weight[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
      for (int k = 0; k < 4; ++k)
        xi += weight[k] * Vec3{ref[slot.local[k]][0], ref[slot.local[k]][1], ref[slot.local[k]][2]};
    } else {
      const double weight[3] = {1 - u - v, u, v};
      for (int k = 0; k < 3; ++k)
        xi += weight[k] * Vec3{ref[slot.local[k]][0], ref[slot.local[k]][1], ref[slot.local[k]][2]};
    }
    return xi;
  }

  void cellMap(uint32_t cell, const Vec3& origin, CellMap* m) const {
    Vec3 x[kMaxCellVertices];
    double s[kMaxCellVertices];
    const uint32_t first = cellOffsets[cell], count = cellOffsets[cell + 1] - first;
    for (uint32_t k = 0; k < count; ++k) {
      x[k] = points[connectivity[first + k]] - origin;
      s[k] = scalar[connectivity[first + k]];
    }
    buildCellMap(types[cell], x, s, cellScale[cell], m);
  }

  // xi of the point at t in `cell` by Newton from the parametric centre (for
  // the rare entries whose face crossing is not known).
  Vec3 xiByNewton(uint32_t cell, const RayContext& ray, double t) const {
    CellMap m;
    cellMap(cell, ray.o, &m);
    Vec3 xi = parametricCentre(types[cell]);
    invert(m, t * ray.d, &xi);
    return xi;
  }

  // Does the ray lie in the plane of this planar face, touching it at t?
  bool rayInFacePlane(uint32_t faceIndex, const RayContext& ray, double t, double scale) const {
    const Face& face = faces[faceIndex];
    Vec3 p[4];
    Box box;
    for (int k = 0; k < face.count; ++k) {
      p[k] = points[face.ids[k]] - ray.o;
      box.grow(p[k]);
    }
    const Vec3 n = face.count == 3 ? glm::cross(p[1] - p[0], p[2] - p[0]) : glm::cross(p[2] - p[0], p[3] - p[1]);
    const double length = glm::length(n);
    if (!(length > 0)) return false;
    const Vec3 unit = n / length;
    const double tolerance = 1e-9 * (scale + glm::length(p[0]));
    if (std::abs(glm::dot(unit, ray.d)) > 1e-9) return false;
    for (int k = 0; k < face.count; ++k)
      if (std::abs(glm::dot(unit, p[k])) > tolerance) return false;  // not planar, or not through the ray
    const Vec3 x = t * ray.d;
    const Vec3 slack{1e-7 * scale};
    return glm::all(glm::greaterThanEqual(x, box.lo - slack)) && glm::all(glm::lessThanEqual(x, box.hi + slack));
  }

  // All crossings of the line with the exterior faces, sorted by t (leaving
  // before entering at equal t).
  void collectBoundaryHits(const RayContext& ray, std::vector<BoundaryHit>* hits) const {
    hits->clear();
    bvh.visitLine(ray.o, ray.d, [&](uint32_t item) {
      const uint32_t slotIndex = boundarySlots[item];
      const Slot& slot = slots[slotIndex];
      FaceHit found[2];
      const int n = faceHits(slot.face, ray, found);
      for (int h = 0; h < n; ++h) hits->push_back({found[h], slotIndex, found[h].dir * slot.orient < 0});
    });
    std::sort(hits->begin(), hits->end(), [](const BoundaryHit& a, const BoundaryHit& b) {
      return a.hit.t < b.hit.t || (a.hit.t == b.hit.t && a.entering < b.entering);
    });
  }

  // Walks from an entry into the mesh until the ray leaves it; calls
  // emit(cell, tIn, tOut, xiIn, xiOut) for every cell piece crossed, in
  // order. Returns the exit parameter.
  template <typename Emit>
  double walk(const RayContext& ray, uint32_t slotIndex, const FaceHit& entry, ReferenceStats* stats,
              Emit&& emit) const {
    RecentCrossings recent;
    recent.add(slots[slotIndex].face, entry.root);
    uint32_t cell = slots[slotIndex].cell;
    double tIn = entry.t;
    Vec3 xiIn = xiAt(slotIndex, entry);
    // The crossings of the face just passed, shared with the next cell.
    uint32_t cachedFace = kNone;
    FaceHit cached[2];
    int cachedCount = 0;
    const uint64_t stepLimit = 4 * uint64_t(types.size()) + 64;
    for (uint64_t step = 0; step < stepLimit; ++step) {
      const uint32_t first = slotOffsets[cell], last = slotOffsets[cell + 1];
      FaceHit hitsBySlot[6][2];
      int countBySlot[6];
      // The exit: the nearest outward crossing of the cell's boundary after
      // tIn, not one already used. A crossing a hair before tIn (rounding at
      // an edge) still counts; earlier crossings of this cell's faces are
      // genuine earlier visits and do not.
      const double slack = 1e-9 * cellScale[cell];
      int bestSlot = -1, bestHit = -1;
      double bestT = kInf;
      for (int pass = 0; pass < 2 && bestSlot < 0; ++pass) {
        const double allowed = pass == 0 ? slack : 1e-6 * cellScale[cell];
        for (uint32_t s = first; s < last; ++s) {
          const Slot& slot = slots[s];
          const int local = int(s - first);
          if (pass == 0) {
            if (slot.face == cachedFace) {
              countBySlot[local] = cachedCount;
              for (int h = 0; h < cachedCount; ++h) hitsBySlot[local][h] = cached[h];
            } else {
              countBySlot[local] = faceHits(slot.face, ray, hitsBySlot[local]);
            }
          }
          for (int h = 0; h < countBySlot[local]; ++h) {
            const FaceHit& hit = hitsBySlot[local][h];
            if (hit.dir * slot.orient <= 0) continue;
            if (recent.has(slot.face, hit.root)) continue;
            if (hit.t < tIn - allowed || hit.t >= bestT) continue;
            bestT = hit.t;
            bestSlot = local;
            bestHit = h;
          }
        }
        if (pass == 1 && bestSlot >= 0) ++stats->tieFallbacks;
      }
      if (bestSlot < 0) {
        // No crossing leaves the cell: the ray runs inside the plane of one
        // of its planar faces, where rounding (not the symbolic
        // perturbation: the products are tiny, not zero) decided the edges
        // at either end of that face for different sides. The field is
        // continuous across the face, so crossing it here, with no length,
        // keeps the integral right.
        uint32_t grazing = kNone;
        for (uint32_t s = first; s < last && grazing == kNone; ++s)
          if (!recent.has(slots[s].face, kGrazingRoot) && rayInFacePlane(slots[s].face, ray, tIn, cellScale[cell]))
            grazing = s;
        if (grazing == kNone) {
          ++stats->lostRays;
          return tIn;
        }
        ++stats->tieFallbacks;
        const Slot& along = slots[grazing];
        recent.add(along.face, kGrazingRoot);
        const uint32_t nextSlot = along.across;
        if (nextSlot == kNone) return tIn;  // along the mesh's boundary: the ray leaves here
        cell = slots[nextSlot].cell;
        xiIn = xiByNewton(cell, ray, tIn);
        cachedFace = kNone;
        continue;
      }
      const uint32_t exitSlot = first + uint32_t(bestSlot);
      const Slot& leaving = slots[exitSlot];
      const FaceHit& hit = hitsBySlot[bestSlot][bestHit];
      const double tOut = std::max(hit.t, tIn);
      emit(cell, tIn, tOut, xiIn, xiAt(exitSlot, hit));
      recent.add(leaving.face, hit.root);
      tIn = tOut;
      if (leaving.across != kNone) {
        cell = slots[leaving.across].cell;
        xiIn = xiAt(leaving.across, hit);
        cachedFace = leaving.face;
        cachedCount = countBySlot[bestSlot];
        for (int h = 0; h < cachedCount; ++h) cached[h] = hitsBySlot[bestSlot][h];
        continue;
      }
      return tOut;  // exterior, non-manifold, or shared with a split neighbour
    }
    ++stats->lostRays;
    return tIn;
  }

  // All cell pieces with t >= ray.tMin (the near plane), in order: emit(cell, tIn, tOut, xiIn, xiOut,
  // clip) with the piece to be integrated from max(tIn, clip) on. A walk
  // starts at every entering boundary hit; one that starts inside the part
  // already walked (only where cells overlap: across a quad shared with a
  // split neighbour, or at non-manifold faces) is clipped to what lies
  // beyond, so every stretch of the ray is counted once. Walks from entries
  // before the near plane are clipped to t >= ray.tMin.
  template <typename Emit>
  void trace(const RayContext& ray, std::vector<BoundaryHit>* hits, ReferenceStats* stats, Emit&& emit) const {
    collectBoundaryHits(ray, hits);
    double cursor = -kInf;
    for (size_t h = 0; h < hits->size(); ++h) {
      const BoundaryHit& hit = (*hits)[h];
      if (!hit.entering) continue;
      if (hit.hit.t < ray.tMin) {
        bool reachesFront = false;
        for (size_t k = h + 1; k < hits->size() && !reachesFront; ++k)
          reachesFront = !(*hits)[k].entering && (*hits)[k].hit.t > ray.tMin;
        if (!reachesFront) continue;
      }
      const double clip = std::max(cursor, ray.tMin);
      const double end = walk(ray, hit.slot, hit.hit, stats,
                              [&](uint32_t cell, double tIn, double tOut, const Vec3& xiIn, const Vec3& xiOut) {
                                if (tOut <= clip || tOut <= tIn) return;
                                emit(cell, tIn, tOut, xiIn, xiOut, clip);
                              });
      cursor = std::max(cursor, end);
    }
  }

  // The samples at the two ends of a cell piece, the front clipped to t >= clip.
  void pieceEnds(const CellMap& m, const Vec3& direction, double tIn, double tOut, const Vec3& xiIn, const Vec3& xiOut,
                 double clip, Sample* front, Sample* back, uint64_t* failures) const {
    *back = {tOut, scalarAt(m, xiOut), xiOut};
    if (tIn >= clip) {
      *front = {tIn, scalarAt(m, xiIn), xiIn};
      return;
    }
    const double f = (clip - tIn) / (tOut - tIn);
    Vec3 xi = xiIn + f * (xiOut - xiIn);
    if (!invert(m, clip * direction, &xi)) ++*failures;
    *front = {clip, scalarAt(m, xi), xi};
  }
};

// ================================================================= quadrature

namespace {

// Integrates cell segments of one ray into one pixel, front to back.
//
// A piece [a, b] carries five samples at a, a+h/4, a+h/2, a+3h/4, b. Its
// scalar is replaced by the least-squares line over the piece (the L2
// projection, by Boole's rule, exact for scalars up to degree 4), so the
// first-order error term of the optics cancels against constants and
// slopes: the piece's error is O(h^5) and a segment's O(h^4) for a smooth
// scalar (a linear scalar is reproduced exactly). The piece is accepted when
// its two halves, composited, agree with it within the piece's share of the
// tolerance; the halves' result is used (it is the better one). Where the
// samples show the scalar crossing a breakpoint, the piece is first split at
// the crossing (found by the Illinois method on the scalar), so that every
// accepted piece sees a transfer function linear in s.
struct PixelIntegrator {
  const SegmentIntegral& integral;
  const TrilinearSettings& settings;
  double lengthScale;
  TrilinearStats* stats;
  const CellMap* m = nullptr;
  Vec3 direction{0.0};
  double r = 0, g = 0, b = 0, alpha = 0;
  int splitsLeft = 0;

  // The scalar at t, Newton warm-started at `guess`.
  Sample sampleAt(double t, const Vec3& guess) {
    Vec3 xi = guess;
    if (!invert(*m, t * direction, &xi)) ++stats->newtonFailures;
    return {t, scalarAt(*m, xi), xi};
  }
  Sample between(const Sample& a, const Sample& c, double f) {
    return sampleAt(a.t + f * (c.t - a.t), a.xi + f * (c.xi - a.xi));
  }

  SegmentColor integrate(const Sample s[5]) {
    ++stats->pieces;
    const double mean = (7 * s[0].s + 32 * s[1].s + 12 * s[2].s + 32 * s[3].s + 7 * s[4].s) / 90.0;
    const double slope = 12.0 * (3.5 * (s[4].s - s[0].s) + 8.0 * (s[3].s - s[1].s)) / 90.0;
    return integral(mean - 0.5 * slope, mean + 0.5 * slope, s[4].t - s[0].t);
  }

  void emit(const SegmentColor& c) {
    const double transmit = 1.0 - alpha;
    r += transmit * c.r;
    g += transmit * c.g;
    b += transmit * c.b;
    alpha += transmit * c.alpha;
  }

  // The first breakpoint strictly between consecutive samples i, i+1 (not
  // one the piece already ends at); false if none.
  bool crossing(const Sample s[5], int* pair, double* breakpoint) const {
    if (splitsLeft <= 0 || settings.breakpoints.empty()) return false;
    for (int i = 0; i < 4; ++i) {
      const double lo = std::min(s[i].s, s[i + 1].s), hi = std::max(s[i].s, s[i + 1].s);
      auto it = std::upper_bound(settings.breakpoints.begin(), settings.breakpoints.end(), lo);
      for (; it != settings.breakpoints.end() && *it < hi; ++it) {
        const double margin = 1e-9 * (1.0 + std::abs(*it));
        if (*it - lo > margin && hi - *it > margin) {
          *pair = i;
          *breakpoint = *it;
          return true;
        }
      }
    }
    return false;
  }

  // The point between samples lo and hi where the scalar equals `value`
  // (s - value changes sign between them).
  Sample locate(Sample lo, Sample hi, double value) {
    double flo = lo.s - value, fhi = hi.s - value;
    const double width0 = hi.t - lo.t;
    int lastSide = 0;
    Sample best = std::abs(flo) < std::abs(fhi) ? lo : hi;
    for (int iteration = 0; iteration < 60; ++iteration) {
      double t = (lo.t * fhi - hi.t * flo) / (fhi - flo);
      if (!(t > lo.t && t < hi.t)) t = 0.5 * (lo.t + hi.t);
      const double f = (t - lo.t) / (hi.t - lo.t);
      const Sample c = sampleAt(t, lo.xi + f * (hi.xi - lo.xi));
      const double fc = c.s - value;
      if (std::abs(fc) < std::abs(best.s - value)) best = c;
      if (std::abs(fc) <= 1e-13 * (1.0 + std::abs(value)) || hi.t - lo.t <= 1e-14 * width0) break;
      if ((fc > 0) == (fhi > 0)) {
        hi = c;
        fhi = fc;
        if (lastSide == -1) flo *= 0.5;
        lastSide = -1;
      } else {
        lo = c;
        flo = fc;
        if (lastSide == 1) fhi *= 0.5;
        lastSide = 1;
      }
    }
    return best;
  }

  void piece(const Sample& a, const Sample& c, int depth) {
    if (!(c.t > a.t)) return;
    Sample s[5];
    s[0] = a;
    s[4] = c;
    s[2] = between(a, c, 0.5);
    s[1] = between(a, s[2], 0.5);
    s[3] = between(s[2], c, 0.5);
    handle(s, nullptr, depth);
  }

  void handle(const Sample s[5], const SegmentColor* whole, int depth) {
    int pair;
    double value;
    if (crossing(s, &pair, &value)) {
      --splitsLeft;
      ++stats->breakpointSplits;
      const Sample at = locate(s[pair], s[pair + 1], value);
      piece(s[0], at, depth + 1);
      piece(at, s[4], depth + 1);
      return;
    }
    const SegmentColor coarse = whole ? *whole : integrate(s);
    Sample left[5] = {s[0], between(s[0], s[1], 0.5), s[1], between(s[1], s[2], 0.5), s[2]};
    Sample right[5] = {s[2], between(s[2], s[3], 0.5), s[3], between(s[3], s[4], 0.5), s[4]};
    const SegmentColor l = integrate(left), rr = integrate(right);
    int unusedPair;
    double unusedValue;
    const bool split = crossing(left, &unusedPair, &unusedValue) || crossing(right, &unusedPair, &unusedValue);
    const double h = s[4].t - s[0].t;
    // This piece's share of the per-pixel tolerance, seen through the
    // transmittance in front of it. The halves' error is about 1/16 of
    // |coarse - halves| for a smooth scalar; 4x leaves a margin of 4.
    const double share = settings.tolerance * h / lengthScale / std::max(1.0 - alpha, 1e-6);
    // A NaN distance (NaN scalars: transparent) refines nothing either.
    const double distance = colorDistance(coarse, composite(l, rr));
    if (!split && (!(distance > 4.0 * share) || depth >= settings.maxDepth)) {
      if (depth >= settings.maxDepth) ++stats->depthCapped;
      emit(l);
      emit(rr);
      return;
    }
    handle(left, &l, depth + 1);
    handle(right, &rr, depth + 1);
  }

  void segment(const CellMap& map, const Vec3& d, const Sample& front, const Sample& back) {
    m = &map;
    direction = d;
    splitsLeft = 64;
    piece(front, back, 0);
  }
};

}  // namespace

// ================================================================= public

TrilinearReference::TrilinearReference(const Mesh& mesh, std::vector<double> scalar, TrilinearSettings settings)
    : impl_(std::make_unique<Impl>()) {
  CELLPROJ_CHECK(scalar.size() == mesh.pointCount(), "one scalar per point");
  CELLPROJ_CHECK(settings.tolerance > 0, "positive quadrature tolerance");
  CELLPROJ_CHECK(std::is_sorted(settings.breakpoints.begin(), settings.breakpoints.end()), "sorted breakpoints");
  impl_->scalar = std::move(scalar);
  impl_->settings = std::move(settings);
  impl_->build(mesh);
}

TrilinearReference::~TrilinearReference() = default;
TrilinearReference::TrilinearReference(TrilinearReference&&) noexcept = default;
TrilinearReference& TrilinearReference::operator=(TrilinearReference&&) noexcept = default;

size_t TrilinearReference::cellCount() const { return impl_->types.size(); }

double TrilinearReference::interpolate(uint32_t cell, const Vec3& point) const {
  CELLPROJ_CHECK(cell < impl_->types.size(), "cell index in range");
  CellMap m;
  impl_->cellMap(cell, Vec3{0.0}, &m);
  Vec3 xi = parametricCentre(impl_->types[cell]);
  if (!invert(m, point, &xi)) return std::numeric_limits<double>::quiet_NaN();
  return scalarAt(m, xi);
}

std::vector<RaySegment> TrilinearReference::traceRay(const Ray& ray) const {
  std::vector<RaySegment> segments;
  std::vector<BoundaryHit> hits;
  ReferenceStats stats;
  const RayContext context(ray);
  uint64_t failures = 0;
  impl_->trace(context, &hits, &stats,
               [&](uint32_t cell, double tIn, double tOut, const Vec3& xiIn, const Vec3& xiOut, double clip) {
                 CellMap m;
                 impl_->cellMap(cell, context.o, &m);
                 Sample front, back;
                 impl_->pieceEnds(m, context.d, tIn, tOut, xiIn, xiOut, clip, &front, &back, &failures);
                 segments.push_back({cell, front.t, back.t, front.s, back.s});
               });
  return segments;
}

Image TrilinearReference::render(const Camera& camera, const SegmentIntegral& integral, const ReferenceOptions& options,
                                 ReferenceStats* statsOut, TrilinearStats* detailsOut) const {
  Timer timer;
  Image image(camera.width, camera.height);
  const CameraFrame frame = cameraFrame(camera);
  const int threadCount = options.threads > 0 ? options.threads : std::max(1, int(std::thread::hardware_concurrency()));
  std::atomic<int> nextRow{0}, rowsDone{0};
  std::vector<ReferenceStats> threadStats(static_cast<size_t>(threadCount));
  std::vector<TrilinearStats> threadDetails(static_cast<size_t>(threadCount));
  const Impl& m = *impl_;
  auto worker = [&](int threadIndex) {
    // Per-thread buffers, reused for every ray.
    std::vector<BoundaryHit> hits;
    hits.reserve(256);
    ReferenceStats& stats = threadStats[size_t(threadIndex)];
    TrilinearStats& details = threadDetails[size_t(threadIndex)];
    CellMap map;
    for (int y; (y = nextRow.fetch_add(1)) < camera.height;) {
      for (int x = 0; x < camera.width; ++x) {
        const RayContext ray(cameraRay(camera, frame, x + 0.5, y + 0.5));
        PixelIntegrator pixel{integral, m.settings, m.lengthScale, &details};
        m.trace(ray, &hits, &stats,
                [&](uint32_t cell, double tIn, double tOut, const Vec3& xiIn, const Vec3& xiOut, double clip) {
                  m.cellMap(cell, ray.o, &map);
                  Sample front, back;
                  m.pieceEnds(map, ray.d, tIn, tOut, xiIn, xiOut, clip, &front, &back, &details.newtonFailures);
                  pixel.segment(map, ray.d, front, back);
                  ++stats.segments;
                });
        image.at(x, y) = glm::vec4(float(pixel.r), float(pixel.g), float(pixel.b), float(pixel.alpha));
        ++stats.rays;
      }
      const int done = ++rowsDone;
      if (options.progress && threadIndex == 0)
        std::fprintf(stderr, "\rreference: %3d%%", int(100.0 * done / camera.height));
    }
  };
  std::vector<std::thread> threads;
  for (int k = 1; k < threadCount; ++k) threads.emplace_back(worker, k);
  worker(0);
  for (std::thread& thread : threads) thread.join();
  if (options.progress) std::fprintf(stderr, "\rreference: 100%%\n");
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
  if (detailsOut) {
    *detailsOut = {};
    for (const TrilinearStats& s : threadDetails) {
      detailsOut->pieces += s.pieces;
      detailsOut->breakpointSplits += s.breakpointSplits;
      detailsOut->depthCapped += s.depthCapped;
      detailsOut->newtonFailures += s.newtonFailures;
    }
  }
  return image;
}

}  // namespace cellproj
