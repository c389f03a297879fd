// engine/reference: the CPU ray caster every error figure is measured
// against (DESIGN.md §1, the two truths).
//
// `linear`: each ray walks the consistent tetrahedralization (TetMesh) from
// face to face; the scalar is linear in each tetrahedron, so every segment
// integral is the exact closed form of engine/optics. The walk decides which
// face a ray leaves a tetrahedron by, and which exterior triangles it
// pierces, with Plücker side tests whose zero case is broken by one rule, a
// symbolic perturbation of the ray (antisymmetric, so every tetrahedron at an
// edge or vertex agrees): a ray through an edge or vertex is treated as if
// moved by an infinitesimal amount, never lost or counted twice. Entry and re-entry come
// from a bounding-volume hierarchy over the exterior triangles; a camera
// inside the mesh is handled by walking from the entry behind the eye and
// integrating only t >= 0 (nothing behind the eye is rendered).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/image.h"
#include "engine/mesh/mesh.h"

namespace cellproj {

// Premultiplied colour and opacity of one ray segment, front to back.
struct SegmentColor {
  double r = 0.0, g = 0.0, b = 0.0, alpha = 0.0;
};

// The optics of one segment of length `length` (world units) along which the
// scalar goes linearly from sFront to sBack.
using SegmentIntegral = std::function<SegmentColor(double sFront, double sBack, double length)>;

struct ReferenceOptions {
  int threads = 0;          // 0: all hardware threads
  bool progress = false;    // a progress line on stderr (callers set it for terminals and renders > 1 s)
};

struct ReferenceStats {
  uint64_t rays = 0;
  uint64_t segments = 0;        // tetrahedron segments integrated
  uint64_t tieFallbacks = 0;    // exits where the Plücker tests found no unique face
  uint64_t lostRays = 0;        // walks cut short by the step bound (should be 0)
  double milliseconds = 0.0;
};

// One ray's crossing of one tetrahedron, for tests and order checks.
struct RaySegment {
  uint32_t tet;
  double tIn, tOut;   // world lengths from the ray origin, tIn <= tOut
  double sIn, sOut;   // scalar at entry and exit
};

class LinearReference {
 public:
  // scalar: one value per mesh point.
  LinearReference(const Mesh& mesh, std::vector<double> scalar);
  ~LinearReference();

  // Renders the whole image (premultiplied RGBA over a transparent black
  // background).
  Image render(const Camera& camera, const SegmentIntegral& integral, const ReferenceOptions& options,
               ReferenceStats* stats) const;

  // The segments of one ray with t >= 0, in order (front to back).
  std::vector<RaySegment> traceRay(const Ray& ray) const;

  uint64_t tetCount() const;
  uint32_t parentCell(uint32_t tet) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellproj
