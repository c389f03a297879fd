// engine/geom: the only code that includes CGAL. Exact geometric
// predicates and the geometry checks of `cellproj check` and the scene
// loader.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/math.h"
#include "engine/mesh/mesh.h"
#include "engine/mesh/topology.h"

namespace cellproj {

// Which side of the oriented plane through a, b, c (right-hand normal
// (b - a) x (c - a)) the point p lies on, decided exactly (CGAL's filtered
// orientation predicate: a floating-point filter, exact arithmetic only
// when the filter cannot decide). OnPlane is its own answer: the per-frame
// arrows of DESIGN.md §2 step 1 treat the eye on a face plane as a case.
enum class Side : int8_t { Negative = -1, OnPlane = 0, Positive = 1 };
Side sideOfPlane(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p);

// The sign of ((b - a) x (c - a)) . d, exactly (rational arithmetic; slow:
// callers filter first). Orthographic arrows: the eye at infinity along -d.
Side sideOfDirection(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Per cell: 1 when it is reflex at one of its own edges (not only at a
// quadrilateral's fold; DESIGN.md §2: such a cell is always subdivided).
std::vector<uint8_t> cellsReflexAtCellEdges(const Mesh& mesh);

// Warp of a quadrilateral (the convention of shared/data/SOURCES.md): the
// plane through the centroid of its 4 vertices with the normal given by the
// cross product of the two diagonals; the largest vertex distance from that
// plane divided by the longer diagonal. 0 for a planar quad.
double quadWarp(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

struct CheckOptions {
  bool expensive = false;         // exterior surface closed / self-intersection (CGAL PMP)
  double warpTolerance = 1e-3;    // quads above it are counted as non-planar
};

struct WarpSummary {
  uint64_t quadFaces = 0;          // distinct quadrilateral faces (shared ones once)
  double median = 0.0, max = 0.0;  // of quadWarp over them
  uint64_t overTolerance = 0;
  double tolerance = 0.0;
};

struct GeometryReport {
  uint64_t cells = 0, points = 0;
  std::array<uint64_t, 4> cellsByType{};  // tetra, pyramid, wedge, hexahedron
  uint64_t invertedCells = 0;     // a corner (vertex and its edge neighbours) with negative orientation, exact
  uint64_t degenerateCells = 0;   // a corner with zero orientation (flat), exact
  uint64_t nonConvexCells = 0;    // reflex at one of the cell's own edges (always subdivided, DESIGN.md §2)
  uint64_t foldOnlyNonConvexCells = 0;  // reflex only at quad diagonals (view-dependent problem cells)
  WarpSummary warp;
  uint64_t faces = 0, exteriorFaces = 0, nonManifoldFaces = 0;
  uint64_t otherDiagonalQuads = 0;  // FaceTopology::otherDiagonalQuads: neighbours split along different diagonals
  Vec3 boundsMin{0.0}, boundsMax{0.0};
  bool expensiveRun = false;
  bool exteriorClosed = false;      // every exterior edge bounds exactly two exterior triangles
  uint64_t selfIntersections = 0;   // pairs of intersecting exterior triangles (not sharing a vertex or edge)
};

GeometryReport checkGeometry(const Mesh& mesh, const FaceTopology& topology, const CheckOptions& options);

}  // namespace cellproj
