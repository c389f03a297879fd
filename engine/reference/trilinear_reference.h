// engine/reference: the `trilinear` truth (DESIGN.md §1): the isoparametric
// finite-element shape of every zoo cell, ray cast on the CPU.
//
// Geometry. Every quadrilateral face is the bilinear patch through its four
// vertices (a hyperbolic paraboloid, planar when the quad is); triangles are
// flat. A ray meets a patch at up to two points, so a cell need not be convex
// and a ray may cross one cell in several pieces, leave it into a neighbour
// and come back. Each ray walks from cell to cell: it enters through an
// exterior face (a bounding-volume hierarchy over the exterior faces), and
// inside cell C leaves at the nearest crossing of C's boundary after the entry
// that runs outwards (any of C's faces, the entry face included). The
// neighbour across that face comes from FaceTopology; at an exterior face the
// walk ends and the next exterior entry along the ray (re-entry) starts a new
// one. A camera inside the mesh is handled as the linear truth does: walks
// start at the entries behind the eye and only t >= 0 is integrated. A quad
// shared with a neighbour split into tetrahedra (a patch on one side, two
// triangles on the other) counts as exterior on both sides; where the two
// surfaces leave a sliver of overlap it is counted once.
//
// Field. The scalar inside a cell is VTK's isoparametric interpolation with
// the cell's shape functions, as a function of the position: hexahedron
// trilinear, wedge linear-in-triangle times linear, pyramid VTK's degenerate
// hexahedron (singular at the apex, see the .cpp), tetrahedron linear. Along a
// ray the position is mapped back to parametric coordinates by Newton's
// method, warm-started from the neighbouring sample (the ends of each cell
// segment are known exactly from the face parameters of the crossing).
//
// Optics. Each cell segment is integrated adaptively: pieces on which the
// scalar is replaced by its least-squares line (exact for a linear scalar),
// each integrated by the caller's SegmentIntegral, are halved until the
// halves agree with the whole within the quadrature tolerance; pieces are
// also split where the scalar crosses a transfer-function breakpoint when the
// breakpoints are given. Composited front to back.
//
// RaySegment::tet holds the CELL index (mesh cell order) for this truth.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/image.h"
#include "engine/mesh/mesh.h"
#include "engine/reference/reference.h"

namespace cellproj {

struct TrilinearSettings {
  // The scalars at which the transfer function has kinks (its breakpoints,
  // TransferFunction::breakpoints(), in the scalar the SegmentIntegral
  // receives), non-decreasing. Empty: unknown; the adaptive quadrature then
  // refines around kinks by itself (correct, slower).
  std::vector<double> breakpoints;
  // Target absolute error on each of r, g, b and alpha per pixel, relative to
  // an infinitely fine subdivision of every cell segment. The quadrature
  // spends it along the ray in proportion to length (over the mesh's bounding
  // box diagonal, an upper bound on a line's length inside the mesh) and
  // weighted by the transmittance in front of each piece. Measured on the
  // twisted shell scene (160x116): the default differs from a run at 1e-11
  // by 6e-8 at most, the float rounding of the image.
  double tolerance = 1e-6;
  // Halvings of one cell segment at most (a piece is at least 2^-maxDepth of
  // its segment); a piece that reaches the cap is accepted and counted.
  int maxDepth = 16;
};

// Work counters of the trilinear truth, beside ReferenceStats.
struct TrilinearStats {
  uint64_t pieces = 0;            // SegmentIntegral calls
  uint64_t breakpointSplits = 0;  // pieces split where the scalar crosses a breakpoint
  uint64_t depthCapped = 0;       // pieces accepted at maxDepth
  uint64_t newtonFailures = 0;    // parametric inversions that did not converge (should be 0)
};

class TrilinearReference {
 public:
  // scalar: one value per mesh point.
  TrilinearReference(const Mesh& mesh, std::vector<double> scalar, TrilinearSettings settings = {});
  ~TrilinearReference();
  TrilinearReference(TrilinearReference&&) noexcept;
  TrilinearReference& operator=(TrilinearReference&&) noexcept;

  // The whole image: premultiplied RGBA over a transparent black background.
  // stats->segments counts cell segments; tieFallbacks the walk steps whose
  // exit was found only with a relaxed test, or by crossing a planar face the
  // ray lies in; lostRays the walks cut short (should be 0).
  Image render(const Camera& camera, const SegmentIntegral& integral, const ReferenceOptions& options,
               ReferenceStats* stats, TrilinearStats* details = nullptr) const;

  // The cell segments of one ray with t >= 0, front to back; `tet` is the
  // cell index; sIn and sOut the interpolated scalar at the ends. A cell the
  // ray crosses in several pieces appears once per piece.
  std::vector<RaySegment> traceRay(const Ray& ray) const;

  // The interpolated scalar at a point of a cell (Newton from the cell's
  // parametric centre); NaN if the inversion does not converge. For tests.
  double interpolate(uint32_t cell, const Vec3& point) const;

  size_t cellCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellproj
