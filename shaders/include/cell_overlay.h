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
// Each triangle also carries its cell record's index, which the shaders
// and the twin's sink attach: the per-pixel colour methods walk the
// record's tetrahedra (cell_walk.h), so for them the pieces only say which
// pixels the cell covers.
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
  std::vector<uint> records;  // per triangle: the cell record's index
  uint record = 0u;           // the current cell's
};
inline thread_local OverlaySink* overlaySink = nullptr;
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
  overlaySink->records.push_back(overlaySink->record);
}
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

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
    // outline edge and the apex. A triangle that turns against the outline
    // (the apex a rounding error across one of its edges) is drawn empty:
    // the other two then cover the outline once, where three would cover a
    // sliver twice.
    uint thick = emitVertex(screenPieceVertex(params, A, fronts == 1 ? onFace : aA, fronts == 1 ? aA : onFace));
    uint x = emitProfileVertex(params, X, aX, cX);
    uint y = emitProfileVertex(params, Y, aY, cY);
    uint z = emitProfileVertex(params, Z, aZ, cZ);
    float turn = cross2(Y - X, Z - X);
    bool keepXY = cross2(X - A, Y - A) * turn > 0.0f;
    bool keepYZ = cross2(Y - A, Z - A) * turn > 0.0f;
    bool keepZX = cross2(Z - A, X - A) * turn > 0.0f;
    emitTriangle(thick, keepXY ? x : thick, keepXY ? y : thick);
    emitTriangle(thick, keepYZ ? y : thick, keepYZ ? z : thick);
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
  vec2 I = P + t * pq;
  uint thick = emitVertex(screenPieceVertex(params, I, aP + t * (aQ - aP), aR + u * (aS - aR)));
  uint vp = emitProfileVertex(params, P, aP, p);
  uint vq = emitProfileVertex(params, Q, aQ, q);
  uint vr = emitProfileVertex(params, R, aR, r);
  uint vs = emitProfileVertex(params, S, aS, s);
  // Outline (p, r, q, s): each edge lies in one front and one back face:
  // the front faces are (p, q, r) and (p, q, s), the back ones (p, r, s)
  // and (q, r, s). As in class 1, a triangle that turns against the
  // outline is drawn empty.
  float turn = cross2(R - P, Q - P) + cross2(Q - P, S - P);  // the outline's orientation
  bool keepPR = cross2(P - I, R - I) * turn > 0.0f;
  bool keepRQ = cross2(R - I, Q - I) * turn > 0.0f;
  bool keepQS = cross2(Q - I, S - I) * turn > 0.0f;
  bool keepSP = cross2(S - I, P - I) * turn > 0.0f;
  emitTriangle(thick, keepPR ? vp : thick, keepPR ? vr : thick);
  emitTriangle(thick, keepRQ ? vr : thick, keepRQ ? vq : thick);
  emitTriangle(thick, keepQS ? vq : thick, keepQS ? vs : thick);
  emitTriangle(thick, keepSP ? vs : thick, keepSP ? vp : thick);
}

// The per-pixel colour methods need of a cell only the pixels it covers,
// once each (their fragments walk the cell, cell_walk.h): its front faces,
// as triangles over its projected corners, a quadrilateral taken whole as
// the two of its diagonal (they cover its projection once: the CPU takes
// a quadrilateral whole only where that is convex). A ray enters a convex
// cell once, through one of them, and faces that meet share their
// corners' positions bit for bit, so the rasterizer's top-left rule gives
// each pixel to one. Every corner of a front face is emitted per face.
CELLPROJ_FN int frontFaceTriangles(CellFaces faces) {
  int triangles = 0;
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    triangles += faces.corners[f].w >= 0 ? 2 : 1;
  }
  return triangles;
}

CELLPROJ_FN uint emitFaceCorner(ProjectionParams params, CellGeometry cell, int corner) {
  ProjectedVertex v;
  vec2 ndc = projectToNdc(params, cell.points[corner]);
  v.position = vec4(ndc.x, ndc.y, 0.0f, 1.0f);
  v.surfaces = vec4(0.0f);
  v.color = vec4(0.0f);
  return emitVertex(v);
}

CELLPROJ_FN void emitFrontFaces(ProjectionParams params, CellGeometry cell, CellFaces faces) {
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    ivec4 c = faces.corners[f];
    uint x = emitFaceCorner(params, cell, c.x);
    uint y = emitFaceCorner(params, cell, c.y);
    uint z = emitFaceCorner(params, cell, c.z);
    emitTriangle(x, y, z);
    if (c.w >= 0) emitTriangle(x, z, emitFaceCorner(params, cell, c.w));
  }
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
namespace cellproj::glsl {
// The twin's convenience: a cell's triangles (3 vertices each) and counts.
struct CellProjection {
  std::vector<ProjectedVertex> vertices;
  std::vector<uint> records;  // per triangle: the record index given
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
// record: the index the triangles carry.
inline CellProjection projectCellOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces, uint record = 0u) {
  OverlaySink sink;
  sink.record = record;
  overlaySink = &sink;
  const ivec2 counts = overlayCell(params, cell, faces, true, 1 << 30);
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.records = sink.records;
  result.triangleCount = counts.x;
  result.pieceCount = counts.y;
  return result;
}
inline CellProjection projectFrontFacesOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces,
                                            uint record = 0u) {
  OverlaySink sink;
  sink.record = record;
  overlaySink = &sink;
  emitFrontFaces(params, cell, faces);
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.records = sink.records;
  result.triangleCount = int(result.vertices.size() / 3);
  result.pieceCount = result.triangleCount;
  return result;
}
inline CellProjection projectTetraOnCpu(ProjectionParams params, CellGeometry cell, uint frontMask, uint record = 0u) {
  OverlaySink sink;
  sink.record = record;
  overlaySink = &sink;
  overlayTetra(params, cell, frontMask);
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.records = sink.records;
  result.triangleCount = int(result.vertices.size() / 3);
  result.pieceCount = result.triangleCount;
  return result;
}
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_CELL_OVERLAY_H
