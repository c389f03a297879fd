// The overlay of a cell's projected front and back faces (cell_projection.h
// explains the construction). Each non-empty piece is fanned from its first
// vertex into triangles. Vertices and triangles leave through two hooks, so
// no stage keeps a cell's output in a local array (lavapipe spills such
// arrays to memory and indexes them with long select chains), and a vertex
// shared by several triangles (the thick vertex of a fan) is made, coloured
// and stored once:
//   uint emitVertex(ProjectedVertex v): stores the cell's next vertex (the
//     shaders colour it first) and returns its index within the cell
//     (0, 1, ...);
//   uint emitCornerVertex(ProjectedVertex v, int corner): the same for a
//     vertex that is the cell's local vertex `corner` seen edge-on (a
//     profile vertex: zero thickness), whose colour is the transfer
//     function at that mesh point (the shaders read it per point instead of
//     evaluating it);
//   void emitTriangle(uint a, uint b, uint c): the cell's next triangle, by
//     those indices;
//   bool wantPiecePlanes() and void setPiecePlanes(PiecePlanes planes):
//     where the colour method needs them (pixel-exact), the overlay gives
//     the planes of the piece whose triangles follow (cell_projection.h),
//     and each triangle carries them.
// A cell emits at most 3 vertices per triangle (a piece of k vertices has
// k - 2 triangles), so a cell's vertex slots are 3 times its triangle slots.
// GLSL: the shader defines both after including cell_projection.h and
// before including this file. C++: they append to the thread-local
// overlaySink (if set); the twin helpers at the end set it.
#ifndef CELLPROJ_CELL_OVERLAY_H
#define CELLPROJ_CELL_OVERLAY_H

#include "cell_projection.h"
#include "zoo_faces.h"

#ifdef __cplusplus
#include <vector>
namespace cellproj::glsl {
struct OverlaySink {
  std::vector<ProjectedVertex> vertices;
  std::vector<uint> indices;  // 3 per triangle, into vertices
  std::vector<PiecePlanes> planes;  // per triangle
  PiecePlanes current{};
};
inline thread_local OverlaySink* overlaySink = nullptr;
inline bool wantPiecePlanes() { return overlaySink != nullptr; }
inline void setPiecePlanes(PiecePlanes planes) {
  if (overlaySink) overlaySink->current = planes;
}
inline uint emitVertex(ProjectedVertex v) {
  if (!overlaySink) return 0u;
  overlaySink->vertices.push_back(v);
  return uint(overlaySink->vertices.size() - 1);
}
inline uint emitCornerVertex(ProjectedVertex v, int) { return emitVertex(v); }
inline void emitTriangle(uint a, uint b, uint c) {
  if (!overlaySink) return;
  overlaySink->indices.push_back(a);
  overlaySink->indices.push_back(b);
  overlaySink->indices.push_back(c);
  overlaySink->planes.push_back(overlaySink->current);
}
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// The plane of a face: a triangle's own, a planar quadrilateral's (its
// fourth corner within float rounding of the plane of the other three, and
// its scalar on the plane's affine form). A warped quadrilateral taken
// whole has none (noPlane): a piece may span both halves of its diagonal,
// which the interpolated surfaces follow vertex by vertex (the paper's §4)
// and one plane would not.
const float kPlanarQuad = 1e-5f;

CELLPROJ_FN SurfacePlane facePlane(CellGeometry cell, ivec4 face) {
  SurfacePlane surface = planeThrough(cell.points[face.x], cell.scalars[face.x], cell.points[face.y],
                                      cell.scalars[face.y], cell.points[face.z], cell.scalars[face.z]);
  if (face.w < 0) return surface;
  vec3 n = vec3(surface.plane);
  vec3 offset = cell.points[face.w] - cell.points[face.x];
  float scalarThere = dot(vec3(surface.scalar), cell.points[face.w]) + surface.scalar.w;
  float scalarRange = abs(cell.scalars[face.x]) + abs(cell.scalars[face.y]) + abs(cell.scalars[face.z]) + 1e-30f;
  bool planar = abs(dot(n, offset)) <= kPlanarQuad * length(n) * length(offset) &&
                abs(scalarThere - cell.scalars[face.w]) <= kPlanarQuad * scalarRange;
  return planar ? surface : noPlane();
}

CELLPROJ_FN PiecePlanes twoPlanes(SurfacePlane front, SurfacePlane back) {
  PiecePlanes planes;
  planes.frontPlane = front.plane;
  planes.frontScalar = front.scalar;
  planes.backPlane = back.plane;
  planes.backScalar = back.scalar;
  return planes;
}

CELLPROJ_FN PiecePlanes piecePlanes(CellGeometry cell, ivec4 front, ivec4 back) {
  return twoPlanes(facePlane(cell, front), facePlane(cell, back));
}

// A tetrahedron's face through its local vertices i, j, k.
CELLPROJ_FN SurfacePlane tetraPlane(CellGeometry cell, int i, int j, int k) {
  return planeThrough(cell.points[i], cell.scalars[i], cell.points[j], cell.scalars[j], cell.points[k], cell.scalars[k]);
}

// Triangle slots a cell may use (the count pass caps its count there).
const int kMaxCellTriangles = 48;

// x: triangles, y: pieces (the paper's Figure 1 has 7 for a hexahedron).
// With emit false nothing is computed beyond the clipped outlines (the
// count pass); the counts are the same either way. The first maxTriangles
// triangles are emitted (a piece is started only while one more fits, so
// the vertices stay within 3 per emitted triangle); the count says how many
// the pieces needed.
CELLPROJ_FN ivec2 overlayCell(ProjectionParams params, CellGeometry cell, CellFaces faces, bool emit, int maxTriangles) {
  int triangles = 0;
  int pieces = 0;
  ScreenCell screen = screenCell(params, cell);
  // The loops visit the front faces and, per front face, the back faces
  // directly (lowest set bit first), and skip pairs whose projected
  // bounding boxes are apart: on a SIMD device each loop runs as often as
  // its busiest invocation needs, not once per face.
  uint allFaces = (1u << uint(faces.count)) - 1u;
  uint frontBits = faces.frontMask & allFaces;
  for (int i = 0; i < kMaxCellFaces; ++i) {
    if (frontBits == 0u) break;
    int f = findLSB(frontBits);
    frontBits &= frontBits - 1u;
    Polygon2 front = facePolygon(screen, faces.corners[f]);
    vec4 frontBox = polygonBox(front);
    uint backBits = ~faces.frontMask & allFaces;
    for (int j = 0; j < kMaxCellFaces; ++j) {
      if (backBits == 0u) break;
      int b = findLSB(backBits);
      backBits &= backBits - 1u;
      Polygon2 back = facePolygon(screen, faces.corners[b]);
      vec4 backBox = polygonBox(back);
      if (backBox.x > frontBox.z || frontBox.x > backBox.z || backBox.y > frontBox.w || frontBox.y > backBox.w) continue;
      Polygon2 piece = clipConvex(front, back);
      if (piece.count < 3 || abs(signedArea2(piece)) <= 1e-12f) continue;
      pieces += 1;
      if (!emit || triangles >= maxTriangles) {
        triangles += piece.count - 2;
        continue;
      }
      if (wantPiecePlanes()) setPiecePlanes(piecePlanes(cell, faces.corners[f], faces.corners[b]));
      uint first = emitVertex(genericPieceVertex(screen, params, piece.points[0], faces.corners[f], faces.corners[b]));
      uint previous = emitVertex(genericPieceVertex(screen, params, piece.points[1], faces.corners[f], faces.corners[b]));
      for (int k = 2; k < kMaxPolygon; ++k) {
        if (k >= piece.count) break;
        if (triangles < maxTriangles) {
          uint current =
              emitVertex(genericPieceVertex(screen, params, piece.points[k], faces.corners[f], faces.corners[b]));
          emitTriangle(first, previous, current);
          previous = current;
        }
        triangles += 1;
      }
    }
  }
  return ivec2(triangles, pieces);
}

// Tetrahedra without clipping: Shirley–Tuchman's classes, in screen space.
// Class 1 (one or three front faces): the vertex opposite the lone face
// projects inside it, three triangles share that thick vertex. Class 2 (two
// front faces): the projections of the front faces' common edge and the
// back faces' common edge cross at the thick vertex I, four triangles share
// it. The pieces are those of overlayCell, found directly, and the surface
// attributes at the thick vertex are the affine combination (in ndc) of the
// corners' (surfaceAttributes, exact for the planar faces). The four cell
// vertices are profile vertices (zero thickness). Every triangle is
// emitted, even a degenerate one: 3 triangles on 4 vertices in class 1, 4
// on 5 in class 2 (tetraTriangleCount), which the CPU knows from the
// arrows.
CELLPROJ_FN int tetraTriangleCount(uint frontMask) { return bitCount(frontMask & 15u) == 2 ? 4 : 3; }

// The local vertex that face f (as zooFace(4u, f)) lacks: its apex.
CELLPROJ_FN int tetraFaceLacks(int f) {
  if (f == 0) return 2;
  if (f == 1) return 0;
  if (f == 2) return 1;
  return 3;
}

CELLPROJ_FN float cross2(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }

CELLPROJ_FN uint emitProfileVertex(ProjectionParams params, vec2 ndc, vec2 attributes, int corner) {
  return emitCornerVertex(screenPieceVertex(params, ndc, attributes, attributes), corner);
}

CELLPROJ_FN void overlayTetra(ProjectionParams params, CellGeometry cell, uint frontMask) {
  vec2 ndc0 = projectToNdc(params, cell.points[0]);
  vec2 ndc1 = projectToNdc(params, cell.points[1]);
  vec2 ndc2 = projectToNdc(params, cell.points[2]);
  vec2 ndc3 = projectToNdc(params, cell.points[3]);
  vec2 at0 = surfaceAttributes(params, cell.points[0], cell.scalars[0]);
  vec2 at1 = surfaceAttributes(params, cell.points[1], cell.scalars[1]);
  vec2 at2 = surfaceAttributes(params, cell.points[2], cell.scalars[2]);
  vec2 at3 = surfaceAttributes(params, cell.points[3], cell.scalars[3]);
  int fronts = bitCount(frontMask & 15u);
  if (fronts != 2) {
    // The lone face (the one front face, or the one back face) is opposite
    // the apex (tetraFaceLacks).
    int lone = 0;
    for (int f = 0; f < 4; ++f) {
      bool isFront = ((frontMask >> uint(f)) & 1u) != 0u;
      if (isFront == (fronts == 1)) lone = f;
    }
    // Apex A and the lone face's corners X, Y, Z in its outward order.
    vec2 A = ndc3, X = ndc0, Y = ndc2, Z = ndc1;
    vec2 aA = at3, aX = at0, aY = at2, aZ = at1;
    int cX = 0, cY = 2, cZ = 1;
    if (lone == 0) { A = ndc2; X = ndc0; Y = ndc1; Z = ndc3; aA = at2; aX = at0; aY = at1; aZ = at3; cX = 0; cY = 1; cZ = 3; }
    if (lone == 1) { A = ndc0; X = ndc1; Y = ndc2; Z = ndc3; aA = at0; aX = at1; aY = at2; aZ = at3; cX = 1; cY = 2; cZ = 3; }
    if (lone == 2) { A = ndc1; X = ndc2; Y = ndc0; Z = ndc3; aA = at1; aX = at2; aY = at0; aZ = at3; cX = 2; cY = 0; cZ = 3; }
    float area = cross2(Y - X, Z - X);
    float wy = area != 0.0f ? cross2(A - X, Z - X) / area : 1.0f / 3.0f;
    float wz = area != 0.0f ? cross2(Y - X, A - X) / area : 1.0f / 3.0f;
    vec2 onFace = aX + wy * (aY - aX) + wz * (aZ - aX);
    // Each triangle lies between the lone face and the face through its
    // outline edge and the apex. On the snapped grid (snapToPixelGrid) a
    // triangle that turns against the outline (the apex a step across one
    // of its edges) is drawn empty: the other two then cover the outline
    // once, where three would cover a sliver twice.
    vec2 sA = snapToPixelGrid(params, A), sX = snapToPixelGrid(params, X);
    vec2 sY = snapToPixelGrid(params, Y), sZ = snapToPixelGrid(params, Z);
    uint thick = emitVertex(screenPieceVertex(params, sA, fronts == 1 ? onFace : aA, fronts == 1 ? aA : onFace));
    uint x = emitProfileVertex(params, sX, aX, cX);
    uint y = emitProfileVertex(params, sY, aY, cY);
    uint z = emitProfileVertex(params, sZ, aZ, cZ);
    float turn = cross2(sY - sX, sZ - sX);
    bool keepXY = cross2(sX - sA, sY - sA) * turn > 0.0f;
    bool keepYZ = cross2(sY - sA, sZ - sA) * turn > 0.0f;
    bool keepZX = cross2(sZ - sA, sX - sA) * turn > 0.0f;
    bool planes = wantPiecePlanes();
    int apex = tetraFaceLacks(lone);
    SurfacePlane loneFace = planes ? tetraPlane(cell, cX, cY, cZ) : noPlane();
    if (planes) {
      SurfacePlane side = tetraPlane(cell, apex, cX, cY);
      setPiecePlanes(fronts == 1 ? twoPlanes(loneFace, side) : twoPlanes(side, loneFace));
    }
    emitTriangle(thick, keepXY ? x : thick, keepXY ? y : thick);
    if (planes) {
      SurfacePlane side = tetraPlane(cell, apex, cY, cZ);
      setPiecePlanes(fronts == 1 ? twoPlanes(loneFace, side) : twoPlanes(side, loneFace));
    }
    emitTriangle(thick, keepYZ ? y : thick, keepYZ ? z : thick);
    if (planes) {
      SurfacePlane side = tetraPlane(cell, apex, cZ, cX);
      setPiecePlanes(fronts == 1 ? twoPlanes(loneFace, side) : twoPlanes(side, loneFace));
    }
    emitTriangle(thick, keepZX ? z : thick, keepZX ? x : thick);
    return;
  }
  // Class 2: the front faces share the edge (p, q), the back faces (r, s):
  // r is the vertex only the first front face has (the second lacks it), s
  // the one only the second has.
  int r = -1;
  int s = -1;
  for (int f = 0; f < 4; ++f) {
    if (((frontMask >> uint(f)) & 1u) == 0u) continue;
    if (s < 0) s = tetraFaceLacks(f); else r = tetraFaceLacks(f);
  }
  vec2 P = ndc0, Q = ndc0, R = ndc0, S = ndc0;
  vec2 aP = at0, aQ = at0, aR = at0, aS = at0;
  int p = -1;
  int q = -1;
  for (int v = 0; v < 4; ++v) {
    vec2 n = v == 0 ? ndc0 : (v == 1 ? ndc1 : (v == 2 ? ndc2 : ndc3));
    vec2 at = v == 0 ? at0 : (v == 1 ? at1 : (v == 2 ? at2 : at3));
    if (v == r) { R = n; aR = at; }
    else if (v == s) { S = n; aS = at; }
    else if (p < 0) { P = n; aP = at; p = v; }
    else { Q = n; aQ = at; q = v; }
  }
  // I = P + t (Q - P) = R + u (S - R).
  vec2 pq = Q - P;
  vec2 rs = S - R;
  float denominator = cross2(pq, rs);
  float t = denominator != 0.0f ? clamp(cross2(R - P, rs) / denominator, 0.0f, 1.0f) : 0.5f;
  float u = denominator != 0.0f ? clamp(cross2(R - P, pq) / denominator, 0.0f, 1.0f) : 0.5f;
  vec2 sI = snapToPixelGrid(params, P + t * pq), sP = snapToPixelGrid(params, P), sQ = snapToPixelGrid(params, Q);
  vec2 sR = snapToPixelGrid(params, R), sS = snapToPixelGrid(params, S);
  uint thick = emitVertex(screenPieceVertex(params, sI, aP + t * (aQ - aP), aR + u * (aS - aR)));
  uint vp = emitProfileVertex(params, sP, aP, p);
  uint vq = emitProfileVertex(params, sQ, aQ, q);
  uint vr = emitProfileVertex(params, sR, aR, r);
  uint vs = emitProfileVertex(params, sS, aS, s);
  // Outline (p, r, q, s): each edge lies in one front and one back face:
  // the front faces are (p, q, r) and (p, q, s), the back ones (p, r, s)
  // and (q, r, s). As in class 1, a triangle that turns against the
  // outline on the snapped grid is drawn empty.
  float turn = cross2(sR - sP, sQ - sP) + cross2(sQ - sP, sS - sP);  // the outline's orientation
  bool keepPR = cross2(sP - sI, sR - sI) * turn > 0.0f;
  bool keepRQ = cross2(sR - sI, sQ - sI) * turn > 0.0f;
  bool keepQS = cross2(sQ - sI, sS - sI) * turn > 0.0f;
  bool keepSP = cross2(sS - sI, sP - sI) * turn > 0.0f;
  bool planes = wantPiecePlanes();
  SurfacePlane frontR = planes ? tetraPlane(cell, p, q, r) : noPlane();
  SurfacePlane frontS = planes ? tetraPlane(cell, p, q, s) : frontR;
  SurfacePlane backP = planes ? tetraPlane(cell, p, r, s) : frontR;
  SurfacePlane backQ = planes ? tetraPlane(cell, q, r, s) : frontR;
  if (planes) setPiecePlanes(twoPlanes(frontR, backP));
  emitTriangle(thick, keepPR ? vp : thick, keepPR ? vr : thick);
  if (planes) setPiecePlanes(twoPlanes(frontR, backQ));
  emitTriangle(thick, keepRQ ? vr : thick, keepRQ ? vq : thick);
  if (planes) setPiecePlanes(twoPlanes(frontS, backQ));
  emitTriangle(thick, keepQS ? vq : thick, keepQS ? vs : thick);
  if (planes) setPiecePlanes(twoPlanes(frontS, backP));
  emitTriangle(thick, keepSP ? vs : thick, keepSP ? vp : thick);
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
namespace cellproj::glsl {
// The twin's convenience: a cell's triangles (3 vertices each) and counts.
struct CellProjection {
  std::vector<ProjectedVertex> vertices;
  std::vector<PiecePlanes> planes;  // per triangle
  int triangleCount = 0;
  int pieceCount = 0;
};
// The sink's triangles as a soup (3 vertices each), as the tests read them.
inline std::vector<ProjectedVertex> triangleSoup(const OverlaySink& sink) {
  std::vector<ProjectedVertex> soup;
  soup.reserve(sink.indices.size());
  for (uint index : sink.indices) soup.push_back(sink.vertices[index]);
  return soup;
}
inline CellProjection projectCellOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces) {
  OverlaySink sink;
  overlaySink = &sink;
  const ivec2 counts = overlayCell(params, cell, faces, true, 1 << 30);
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.planes = sink.planes;
  result.triangleCount = counts.x;
  result.pieceCount = counts.y;
  return result;
}
inline CellProjection projectTetraOnCpu(ProjectionParams params, CellGeometry cell, uint frontMask) {
  OverlaySink sink;
  overlaySink = &sink;
  overlayTetra(params, cell, frontMask);
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.planes = sink.planes;
  result.triangleCount = int(result.vertices.size() / 3);
  result.pieceCount = result.triangleCount;
  return result;
}
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_CELL_OVERLAY_H
