// engine/geom: the only translation unit that includes CGAL (STYLE.md 10:
// each CGAL TU costs ~15 s and 800 MB to compile, so keep it to this one).
//
// All predicates use CGAL's Exact_predicates_inexact_constructions_kernel:
// coordinates stay doubles, and orientation-type predicates are filtered
// (a static float filter, interval arithmetic, then exact arithmetic), so
// every "which side" answer below is exact for the double coordinates the
// mesh holds.
#include "engine/geom/geom.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "engine/core/error.h"

namespace cellproj {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Segment3 = Kernel::Segment_3;
using Triangle3 = Kernel::Triangle_3;

Point3 toPoint(const Vec3& v) { return Point3(v.x, v.y, v.z); }

// CGAL::orientation(p, q, r, s) is the sign of det[q - p, r - p, s - p],
// i.e. of ((q - p) x (r - p)) . (s - p): POSITIVE when s is on the side the
// right-hand normal of (p, q, r) points to, the same convention as
// tetVolume6 and Side (tests/geom check it on the unit tetrahedron).
Side toSide(CGAL::Orientation orientation) {
  switch (orientation) {
    case CGAL::POSITIVE:
      return Side::Positive;
    case CGAL::NEGATIVE:
      return Side::Negative;
    default:
      return Side::OnPlane;
  }
}

// One edge of a cell's triangulated boundary: the outward triangle
// (from, to, left) uses it as from -> to, the other outward triangle uses it
// as to -> from and has `right` as its third vertex. The edge is reflex
// when `right` lies strictly on the outer side of (from, to, left); the
// test is symmetric (swapping the roles of the two triangles swaps two
// pairs of arguments of the same orientation determinant).
struct BoundaryEdge {
  uint8_t from, to, left, right;
  bool cellEdge;  // one of the zoo edges; false: a quadrilateral's diagonal
};

// Per zoo type, derived once from the zoo tables and reference vertices
// (engine/mesh/zoo.h) rather than typed by hand.
struct TypeTables {
  // Corner tetrahedra (vertex, three edge neighbours) ordered so that their
  // orientation is positive on the reference shape. Every vertex of a
  // hexahedron or wedge, the four base vertices of a pyramid (the apex has
  // four neighbours and no corner), one corner for a tetrahedron (all four
  // of its corners are the tetrahedron itself).
  int cornerCount = 0;
  std::array<std::array<uint8_t, 4>, kMaxCellVertices> corners{};
  // Indexed by diagonal mask (zoo.h): the edges of the boundary
  // triangulated with those diagonals.
  std::vector<std::vector<BoundaryEdge>> edgesByMask;
  // Local face -> quadrilateral number q (bit q of the mask), -1 for triangles.
  std::array<int8_t, 6> quadOfFace{};
};

Vec3 referencePoint(CellType type, int localVertex) {
  const auto& p = referenceVertices(type)[localVertex];
  return {p[0], p[1], p[2]};
}

// The outward triangles of a local face under a diagonal choice: diagonal
// 0-2 gives (f0, f1, f2), (f0, f2, f3); diagonal 1-3 gives (f1, f2, f3),
// (f1, f3, f0). Both keep the face's outward orientation.
template <typename Id>
int faceTriangles(const ZooFace& face, bool oneThree, const Id* ids, std::array<std::array<Id, 3>, 2>* triangles) {
  auto at = [&](int k) { return ids[face.vertices[k]]; };
  if (face.vertexCount == 3) {
    (*triangles)[0] = {at(0), at(1), at(2)};
    return 1;
  }
  if (!oneThree) {
    (*triangles)[0] = {at(0), at(1), at(2)};
    (*triangles)[1] = {at(0), at(2), at(3)};
  } else {
    (*triangles)[0] = {at(1), at(2), at(3)};
    (*triangles)[1] = {at(1), at(3), at(0)};
  }
  return 2;
}

TypeTables buildTypeTables(CellType type) {
  const ZooType& zt = zoo(type);
  TypeTables tables;
  const int vertexCount = zt.vertexCount;

  for (int vertex = 0; vertex < vertexCount; ++vertex) {
    std::vector<uint8_t> neighbours;
    for (int edge = 0; edge < zt.edgeCount; ++edge) {
      if (zt.edges[edge][0] == vertex) neighbours.push_back(zt.edges[edge][1]);
      if (zt.edges[edge][1] == vertex) neighbours.push_back(zt.edges[edge][0]);
    }
    if (neighbours.size() != 3) continue;
    std::array<uint8_t, 4> corner{uint8_t(vertex), neighbours[0], neighbours[1], neighbours[2]};
    double volume6 = tetVolume6(referencePoint(type, corner[0]), referencePoint(type, corner[1]),
                                referencePoint(type, corner[2]), referencePoint(type, corner[3]));
    CELLPROJ_CHECK(volume6 != 0.0, "flat reference corner of ", cellTypeName(type), " at vertex ", vertex);
    if (volume6 < 0) std::swap(corner[2], corner[3]);
    tables.corners[tables.cornerCount++] = corner;
    if (type == CellType::Tetra) break;
  }

  tables.quadOfFace.fill(-1);
  for (int q = 0; q < zt.quadCount; ++q) tables.quadOfFace[zt.quadFaces[q]] = int8_t(q);

  std::array<uint8_t, kMaxCellVertices> identity{};
  for (int vertex = 0; vertex < vertexCount; ++vertex) identity[vertex] = uint8_t(vertex);
  auto isCellEdge = [&](int a, int b) {
    for (int edge = 0; edge < zt.edgeCount; ++edge)
      if ((zt.edges[edge][0] == a && zt.edges[edge][1] == b) || (zt.edges[edge][0] == b && zt.edges[edge][1] == a))
        return true;
    return false;
  };

  const uint32_t maskCount = 1u << zt.quadCount;
  tables.edgesByMask.resize(maskCount);
  for (uint32_t mask = 0; mask < maskCount; ++mask) {
    std::vector<std::array<uint8_t, 3>> triangles;
    for (int localFace = 0; localFace < zt.faceCount; ++localFace) {
      int q = tables.quadOfFace[localFace];
      bool oneThree = q >= 0 && ((mask >> q) & 1u);
      std::array<std::array<uint8_t, 3>, 2> faceTris;
      int count = faceTriangles(zt.faces[localFace], oneThree, identity.data(), &faceTris);
      for (int t = 0; t < count; ++t) triangles.push_back(faceTris[t]);
    }
    // third[a][b]: the third vertex of the triangle that uses a -> b.
    std::array<std::array<int, kMaxCellVertices>, kMaxCellVertices> third;
    for (auto& row : third) row.fill(-1);
    for (const auto& tri : triangles)
      for (int k = 0; k < 3; ++k) {
        int& slot = third[tri[k]][tri[(k + 1) % 3]];
        CELLPROJ_CHECK(slot == -1, cellTypeName(type), " boundary uses an edge twice in one direction");
        slot = tri[(k + 2) % 3];
      }
    for (int a = 0; a < vertexCount; ++a)
      for (int b = a + 1; b < vertexCount; ++b) {
        if (third[a][b] < 0 && third[b][a] < 0) continue;
        CELLPROJ_CHECK(third[a][b] >= 0 && third[b][a] >= 0, cellTypeName(type), " boundary is not closed");
        tables.edgesByMask[mask].push_back(
            {uint8_t(a), uint8_t(b), uint8_t(third[a][b]), uint8_t(third[b][a]), isCellEdge(a, b)});
      }
  }
  return tables;
}

const TypeTables& typeTables(CellType type) {
  static const std::array<TypeTables, 4> tables{buildTypeTables(CellType::Tetra), buildTypeTables(CellType::Pyramid),
                                                buildTypeTables(CellType::Wedge),
                                                buildTypeTables(CellType::Hexahedron)};
  switch (type) {
    case CellType::Tetra:
      return tables[0];
    case CellType::Pyramid:
      return tables[1];
    case CellType::Wedge:
      return tables[2];
    case CellType::Hexahedron:
      return tables[3];
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

// Which edges of the cell's boundary (triangulated with `mask`'s diagonals)
// are reflex: a cell edge, or a quadrilateral's diagonal (a fold).
struct Reflex {
  bool cellEdge = false, diagonal = false;
};
Reflex reflexEdges(const TypeTables& tables, const std::array<Point3, kMaxCellVertices>& cellPoints, uint32_t mask) {
  Reflex reflex;
  for (const BoundaryEdge& edge : tables.edgesByMask[mask]) {
    if (CGAL::orientation(cellPoints[edge.from], cellPoints[edge.to], cellPoints[edge.left],
                          cellPoints[edge.right]) != CGAL::POSITIVE)
      continue;
    (edge.cellEdge ? reflex.cellEdge : reflex.diagonal) = true;
  }
  return reflex;
}

// GeometryReport::cellsByType order.
int typeSlot(CellType type) {
  switch (type) {
    case CellType::Tetra:
      return 0;
    case CellType::Pyramid:
      return 1;
    case CellType::Wedge:
      return 2;
    case CellType::Hexahedron:
      return 3;
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

// Counts the calls of orient_polygon_soup's visitor for edges used by more
// than two polygons; the visitor is copied inside CGAL, hence the pointer.
struct NonManifoldEdgeCounter : CGAL::Polygon_mesh_processing::Default_orientation_visitor {
  uint64_t* count;
  explicit NonManifoldEdgeCounter(uint64_t* target) : count(target) {}
  void non_manifold_edge(std::size_t, std::size_t, std::size_t) { ++*count; }
};

// The exterior surface: exterior faces, quadrilaterals split by the
// lowest-index diagonal, outward from their cell; vertices are global point
// indices. Triangles with a repeated point index (only a cell that
// bypassed MeshAssembler can have one) are left out and counted.
std::vector<std::array<uint32_t, 3>> exteriorTriangles(const Mesh& mesh, const FaceTopology& topology,
                                                       uint64_t* repeatedIds) {
  std::vector<std::array<uint32_t, 3>> triangles;
  triangles.reserve(topology.exteriorFaces.size() * 2);
  for (uint32_t faceIndex : topology.exteriorFaces) {
    const FaceRecord& record = topology.faces[faceIndex];
    const uint32_t cellIndex = record.cells[0];
    const CellType type = mesh.cellTypes[cellIndex];
    const ZooType& zt = zoo(type);
    auto vertices = mesh.cellVertices(cellIndex);
    const int q = typeTables(type).quadOfFace[record.localFaces[0]];
    const bool oneThree = q >= 0 && ((diagonalMask(type, vertices) >> q) & 1u);
    std::array<std::array<uint32_t, 3>, 2> faceTris;
    const int count = faceTriangles(zt.faces[record.localFaces[0]], oneThree, vertices.data(), &faceTris);
    for (int t = 0; t < count; ++t) {
      // By the ids the topology knows (Mesh::identity), so that triangles of
      // neighbouring cells share their vertices.
      const std::array<uint32_t, 3> tri{mesh.identity(faceTris[t][0]), mesh.identity(faceTris[t][1]),
                                        mesh.identity(faceTris[t][2])};
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
        ++*repeatedIds;
        continue;
      }
      triangles.push_back(tri);
    }
  }
  return triangles;
}

// "Closed" as GeometryReport documents it: every edge of the exterior
// triangles bounds exactly two of them. CGAL's orient_polygon_soup splits
// an edge used by more than two triangles into manifold copies (so
// is_closed alone would accept it); its visitor reports such edges, which
// are not closed in our sense. is_closed then finds edges used once.
bool surfaceClosed(const Mesh& mesh, const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::unordered_map<uint32_t, size_t> compact;
  compact.reserve(triangles.size());
  std::vector<Point3> points;
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(triangles.size());
  for (const auto& tri : triangles) {
    std::array<std::size_t, 3> polygon;
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = compact.try_emplace(tri[k], points.size());
      if (inserted) points.push_back(toPoint(mesh.points[tri[k]]));
      polygon[k] = it->second;
    }
    polygons.push_back(polygon);
  }
  uint64_t nonManifoldEdges = 0;
  namespace PMP = CGAL::Polygon_mesh_processing;
  PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(NonManifoldEdgeCounter(&nonManifoldEdges)));
  if (nonManifoldEdges > 0) return false;
  CGAL::Surface_mesh<Point3> surface;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, surface);
  return CGAL::is_closed(surface);
}

// Pairs of exterior triangles that intersect anywhere other than in the
// vertices or edge they share (by point index). Candidate pairs come from
// CGAL's box intersection (closed boxes, so touching triangles are
// candidates); each is then decided by exact predicates:
//  - no shared vertex: triangle-triangle do_intersect;
//  - one shared vertex v: the two triangles are convex, so if they meet
//    beyond v, the segment from v to a further common point can be
//    extended until it leaves one of them, through that triangle's edge
//    opposite v; hence they meet beyond v iff one triangle's opposite edge
//    meets the other triangle;
//  - a shared edge: two planes through a common line meet only in it, so
//    they overlap iff the four points are coplanar and the third vertices
//    lie on the same side of the edge;
//  - three shared vertices: the same triangle twice.
// Degenerate (collinear) triangles are skipped: CGAL's triangle predicates
// require proper triangles, and such a triangle comes from a degenerate
// cell, which the cheap checks already count.
uint64_t countSelfIntersections(const Mesh& mesh, const std::vector<std::array<uint32_t, 3>>& triangles) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, size_t>;
  std::vector<Triangle3> shapes;
  std::vector<Box> boxes;
  std::vector<size_t> triangleOf;  // shape index -> index into `triangles`
  shapes.reserve(triangles.size());
  boxes.reserve(triangles.size());
  for (size_t triangleIndex = 0; triangleIndex < triangles.size(); ++triangleIndex) {
    const auto& tri = triangles[triangleIndex];
    Triangle3 shape(toPoint(mesh.points[tri[0]]), toPoint(mesh.points[tri[1]]), toPoint(mesh.points[tri[2]]));
    if (shape.is_degenerate()) continue;
    boxes.emplace_back(shape.bbox(), shapes.size());
    shapes.push_back(shape);
    triangleOf.push_back(triangleIndex);
  }

  uint64_t count = 0;
  auto decide = [&](const Box& boxA, const Box& boxB) {
    const size_t shapeA = boxA.info(), shapeB = boxB.info();
    const auto& idsA = triangles[triangleOf[shapeA]];
    const auto& idsB = triangles[triangleOf[shapeB]];
    const Triangle3& triA = shapes[shapeA];
    const Triangle3& triB = shapes[shapeB];
    int shared = 0;
    int sharedA[3], sharedB[3];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (idsA[a] == idsB[b]) {
          sharedA[shared] = a;
          sharedB[shared] = b;
          ++shared;
        }
    bool intersects = false;
    if (shared == 0) {
      intersects = CGAL::do_intersect(triA, triB);
    } else if (shared == 1) {
      const int a = sharedA[0], b = sharedB[0];
      Segment3 oppositeA(triA[(a + 1) % 3], triA[(a + 2) % 3]);
      Segment3 oppositeB(triB[(b + 1) % 3], triB[(b + 2) % 3]);
      intersects = CGAL::do_intersect(oppositeA, triB) || CGAL::do_intersect(oppositeB, triA);
    } else if (shared == 2) {
      const int thirdA = 3 - sharedA[0] - sharedA[1];
      const int thirdB = 3 - sharedB[0] - sharedB[1];
      const Point3& p = triA[sharedA[0]];
      const Point3& q = triA[sharedA[1]];
      intersects = CGAL::coplanar(p, q, triA[thirdA], triB[thirdB]) &&
                   CGAL::coplanar_orientation(p, q, triA[thirdA], triB[thirdB]) == CGAL::POSITIVE;
    } else {
      intersects = true;
    }
    if (intersects) ++count;
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), decide);
  return count;
}

}  // namespace

Side sideOfDirection(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  // Exact rationals: the callers filter first, this decides the rest.
  using Q = CGAL::Exact_rational;
  const Q ux = Q(b.x) - Q(a.x), uy = Q(b.y) - Q(a.y), uz = Q(b.z) - Q(a.z);
  const Q vx = Q(c.x) - Q(a.x), vy = Q(c.y) - Q(a.y), vz = Q(c.z) - Q(a.z);
  const Q det = (uy * vz - uz * vy) * Q(d.x) + (uz * vx - ux * vz) * Q(d.y) + (ux * vy - uy * vx) * Q(d.z);
  return det > 0 ? Side::Positive : det < 0 ? Side::Negative : Side::OnPlane;
}

std::vector<uint8_t> cellsReflexAtCellEdges(const Mesh& mesh) {
  std::vector<uint8_t> result(mesh.cellCount(), 0);
  std::array<Point3, kMaxCellVertices> cellPoints;
  for (size_t cellIndex = 0; cellIndex < mesh.cellCount(); ++cellIndex) {
    const CellType type = mesh.cellTypes[cellIndex];
    auto vertices = mesh.cellVertices(cellIndex);
    for (size_t local = 0; local < vertices.size(); ++local) cellPoints[local] = toPoint(mesh.points[vertices[local]]);
    result[cellIndex] = reflexEdges(typeTables(type), cellPoints, diagonalMask(type, vertices)).cellEdge ? 1 : 0;
  }
  return result;
}

Side sideOfPlane(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  return toSide(CGAL::orientation(toPoint(a), toPoint(b), toPoint(c), toPoint(p)));
}

double quadWarp(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 diagonal02 = p2 - p0, diagonal13 = p3 - p1;
  const double longer = std::max(glm::length(diagonal02), glm::length(diagonal13));
  const Vec3 normal = glm::cross(diagonal02, diagonal13);
  const double normalLength = glm::length(normal);
  // Parallel diagonals lie in one plane (two parallel lines span a plane),
  // and a quad with both diagonals of length zero is a point: planar.
  if (longer == 0.0 || normalLength == 0.0) return 0.0;
  const Vec3 centroid = 0.25 * (p0 + p1 + p2 + p3);
  double farthest = 0.0;
  for (const Vec3* p : {&p0, &p1, &p2, &p3}) farthest = std::max(farthest, std::abs(glm::dot(*p - centroid, normal)));
  return farthest / normalLength / longer;
}

GeometryReport checkGeometry(const Mesh& mesh, const FaceTopology& topology, const CheckOptions& options) {
  GeometryReport report;
  report.cells = mesh.cellCount();
  report.points = mesh.pointCount();
  CELLPROJ_CHECK(topology.cellFaceOffsets.size() == mesh.cellCount() + 1,
                 "face topology of another mesh: ", topology.cellFaceOffsets.size(), " offsets for ", mesh.cellCount(),
                 " cells");

  if (!mesh.points.empty()) {
    report.boundsMin = Vec3(std::numeric_limits<double>::infinity());
    report.boundsMax = Vec3(-std::numeric_limits<double>::infinity());
    for (const Vec3& point : mesh.points) {
      report.boundsMin = glm::min(report.boundsMin, point);
      report.boundsMax = glm::max(report.boundsMax, point);
    }
  }

  // Per cell, O(1) exact predicates: corners (inverted / degenerate) and
  // the reflex edges of the boundary triangulated by the lowest-index rule
  // (DESIGN.md §1-2: the fold of a quadrilateral is reflex for the cell that
  // a ray can cross in two pieces).
  const size_t pointCount = mesh.pointCount();
  std::array<Point3, kMaxCellVertices> cellPoints;
  for (size_t cellIndex = 0; cellIndex < mesh.cellCount(); ++cellIndex) {
    const CellType type = mesh.cellTypes[cellIndex];
    const ZooType& zt = zoo(type);
    const TypeTables& tables = typeTables(type);
    ++report.cellsByType[typeSlot(type)];
    auto vertices = mesh.cellVertices(cellIndex);
    CELLPROJ_CHECK(vertices.size() == zt.vertexCount, "cell ", cellIndex, " (", cellTypeName(type), ") has ",
                   vertices.size(), " vertices");
    for (int local = 0; local < zt.vertexCount; ++local) {
      CELLPROJ_CHECK(vertices[local] < pointCount, "cell ", cellIndex, " uses point ", vertices[local], " of ",
                     pointCount);
      cellPoints[local] = toPoint(mesh.points[vertices[local]]);
    }

    bool negative = false, flat = false;
    for (int c = 0; c < tables.cornerCount; ++c) {
      const auto& corner = tables.corners[c];
      CGAL::Orientation orientation =
          CGAL::orientation(cellPoints[corner[0]], cellPoints[corner[1]], cellPoints[corner[2]], cellPoints[corner[3]]);
      negative |= orientation == CGAL::NEGATIVE;
      flat |= orientation == CGAL::ZERO;
    }
    if (negative)
      ++report.invertedCells;
    else if (flat)
      ++report.degenerateCells;

    const Reflex reflex = reflexEdges(tables, cellPoints, diagonalMask(type, vertices));
    if (reflex.cellEdge)
      ++report.nonConvexCells;
    else if (reflex.diagonal)
      ++report.foldOnlyNonConvexCells;
  }

  // Warp over distinct quadrilaterals, each taken from its first cell.
  std::vector<double> warps;
  warps.reserve(topology.faces.size());
  report.warp.tolerance = options.warpTolerance;
  for (const FaceRecord& record : topology.faces) {
    if (record.vertexCount != 4 || record.cells[0] == kNoCell) continue;
    const ZooFace& face = zoo(mesh.cellTypes[record.cells[0]]).faces[record.localFaces[0]];
    auto vertices = mesh.cellVertices(record.cells[0]);
    auto at = [&](int k) -> const Vec3& { return mesh.points[vertices[face.vertices[k]]]; };
    const double warp = quadWarp(at(0), at(1), at(2), at(3));
    warps.push_back(warp);
    report.warp.max = std::max(report.warp.max, warp);
    if (warp > options.warpTolerance) ++report.warp.overTolerance;
  }
  report.warp.quadFaces = warps.size();
  report.warp.median = median(std::move(warps));

  report.faces = topology.faces.size();
  report.exteriorFaces = topology.exteriorFaces.size();
  report.nonManifoldFaces = topology.nonManifoldFaces.size();
  report.otherDiagonalQuads = topology.otherDiagonalQuads.size();

  if (options.expensive) {
    report.expensiveRun = true;
    uint64_t repeatedIds = 0;
    std::vector<std::array<uint32_t, 3>> triangles = exteriorTriangles(mesh, topology, &repeatedIds);
    // A left-out triangle leaves a hole in the surface.
    report.exteriorClosed = repeatedIds == 0 && surfaceClosed(mesh, triangles);
    report.selfIntersections = countSelfIntersections(mesh, triangles);
  }
  return report;
}

}  // namespace cellproj
