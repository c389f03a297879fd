// The overlay of a cell's projected front and back faces (cell_projection.h
// explains the construction). Each non-empty piece is fanned from its first
// vertex into triangles, handed to emitTriangle(a, b, c) one by one, so no
// stage keeps a cell's triangles in a local array (lavapipe spills such
// arrays to memory and indexes them with long select chains).
//
// GLSL: the shader defines
//   void emitTriangle(ProjectedVertex a, ProjectedVertex b, ProjectedVertex c)
//   ProjectedVertex preparePieceVertex(ProjectedVertex v)  (called once per
//     distinct piece vertex before it is emitted; the shaders colour it)
// after including cell_projection.h and before including this file.
// C++: triangles go to the thread-local vector triangleSink (if set); the
// twin helper projectCellOnCpu below sets it.
#ifndef CELLPROJ_CELL_OVERLAY_H
#define CELLPROJ_CELL_OVERLAY_H

#include "cell_projection.h"
#include "zoo_faces.h"

#ifdef __cplusplus
#include <vector>
namespace cellproj::glsl {
inline thread_local std::vector<ProjectedVertex>* triangleSink = nullptr;
inline ProjectedVertex preparePieceVertex(ProjectedVertex v) { return v; }
inline void emitTriangle(ProjectedVertex a, ProjectedVertex b, ProjectedVertex c) {
  if (!triangleSink) return;
  triangleSink->push_back(a);
  triangleSink->push_back(b);
  triangleSink->push_back(c);
}
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// Triangle slots a cell may use (the count pass caps its count there).
const int kMaxCellTriangles = 48;

// x: triangles, y: pieces (the paper's Figure 1 has 7 for a hexahedron).
// With emit false nothing is computed beyond the clipped outlines (the
// count pass); the counts are the same either way. At most maxTriangles
// triangles are emitted; the count says how many the pieces needed.
CELLPROJ_FN ivec2 overlayCell(ProjectionParams params, CellGeometry cell, CellFaces faces, bool emit, int maxTriangles) {
  int triangles = 0;
  int pieces = 0;
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    Polygon2 front = facePolygon(cell, params, faces.corners[f]);
    for (int b = 0; b < kMaxCellFaces; ++b) {
      if (b >= faces.count) break;
      if (((faces.frontMask >> uint(b)) & 1u) != 0u) continue;
      Polygon2 piece = clipConvex(front, facePolygon(cell, params, faces.corners[b]));
      if (piece.count < 3 || abs(signedArea2(piece)) <= 1e-12f) continue;
      pieces += 1;
      if (!emit) {
        triangles += piece.count - 2;
        continue;
      }
      ProjectedVertex first =
          preparePieceVertex(genericPieceVertex(cell, params, piece.points[0], faces.corners[f], faces.corners[b]));
      ProjectedVertex previous =
          preparePieceVertex(genericPieceVertex(cell, params, piece.points[1], faces.corners[f], faces.corners[b]));
      for (int k = 2; k < kMaxPolygon; ++k) {
        if (k >= piece.count) break;
        ProjectedVertex current =
            preparePieceVertex(genericPieceVertex(cell, params, piece.points[k], faces.corners[f], faces.corners[b]));
        if (triangles < maxTriangles) emitTriangle(first, previous, current);
        triangles += 1;
        previous = current;
      }
    }
  }
  return ivec2(triangles, pieces);
}

// Tetrahedra without clipping: Shirley–Tuchman's classes. Class 1 (one or
// three front faces): the vertex opposite the lone face projects inside it,
// three triangles share that thick vertex. Class 2 (two front faces): the
// projections of the front faces' common edge and the back faces' common
// edge cross at the thick vertex I, four triangles share it. The pieces
// are those of overlayCell, found directly; every triangle is emitted, even
// a degenerate one, so the count is tetraTriangleCount(frontMask).
CELLPROJ_FN int tetraTriangleCount(uint frontMask) { return bitCount(frontMask & 15u) == 2 ? 4 : 3; }

// The face opposite local vertex v (faces as zooFace(4u, f)).
CELLPROJ_FN int tetraFaceOpposite(int v) {
  if (v == 0) return 1;
  if (v == 1) return 2;
  if (v == 2) return 0;
  return 3;
}

// A tetrahedron has at most 5 distinct piece vertices: its 4 vertices and
// the thick vertex. Each is made once and handed to preparePieceVertex()
// once (the shader colours it there), then the triangles are emitted from
// them. A cell vertex on the outline is a profile vertex (zero thickness):
// any front and back face through it give it the same surfaces; the class-1
// apex lies on all three side faces likewise.
CELLPROJ_FN void overlayTetra(ProjectionParams params, CellGeometry cell, uint frontMask) {
  int fronts = bitCount(frontMask & 15u);
  if (fronts != 2) {
    // The lone face: the one front face, or the one back face.
    int lone = 0;
    for (int f = 0; f < 4; ++f) {
      bool isFront = ((frontMask >> uint(f)) & 1u) != 0u;
      if (isFront == (fronts == 1)) lone = f;
    }
    ivec4 face = zooFace(4u, lone);
    int apex = 6 - face.x - face.y - face.z;  // vertices are 0..3
    ivec4 side = zooFace(4u, tetraFaceOpposite(face.z));  // through face.x, face.y and the apex
    ivec4 front = fronts == 1 ? face : side;
    ivec4 back = fronts == 1 ? side : face;
    ProjectedVertex thick = preparePieceVertex(
        genericPieceVertex(cell, params, projectToNdc(params, cell.points[apex]), front, back));
    ProjectedVertex corner0 = preparePieceVertex(
        genericPieceVertex(cell, params, projectToNdc(params, cell.points[face.x]), front, back));
    ProjectedVertex corner1 = preparePieceVertex(
        genericPieceVertex(cell, params, projectToNdc(params, cell.points[face.y]), front, back));
    ProjectedVertex corner2 = preparePieceVertex(
        genericPieceVertex(cell, params, projectToNdc(params, cell.points[face.z]), face, face));
    emitTriangle(thick, corner0, corner1);
    emitTriangle(thick, corner1, corner2);
    emitTriangle(thick, corner2, corner0);
    return;
  }
  // Class 2: front faces share the edge (p, q); back faces share (r, s).
  int f0 = -1;
  int f1 = -1;
  int b0 = -1;
  int b1 = -1;
  for (int f = 0; f < 4; ++f) {
    bool isFront = ((frontMask >> uint(f)) & 1u) != 0u;
    if (isFront) {
      if (f0 < 0) f0 = f; else f1 = f;
    } else {
      if (b0 < 0) b0 = f; else b1 = f;
    }
  }
  ivec4 front0 = zooFace(4u, f0);
  ivec4 front1 = zooFace(4u, f1);
  ivec4 back0 = zooFace(4u, b0);
  // Each front face lacks one vertex, which only the other front face has;
  // the two vertices they share are the common edge (p, q).
  int r = 6 - front1.x - front1.y - front1.z;  // in front0 only
  int s = 6 - front0.x - front0.y - front0.z;  // in front1 only
  int p = -1;
  int q = -1;
  for (int v = 0; v < 4; ++v) {
    if (v == r || v == s) continue;
    if (p < 0) p = v; else q = v;
  }
  vec2 P = projectToNdc(params, cell.points[p]);
  vec2 Q = projectToNdc(params, cell.points[q]);
  vec2 R = projectToNdc(params, cell.points[r]);
  vec2 S = projectToNdc(params, cell.points[s]);
  // I = P + t (Q - P) on the line R + u (S - R).
  vec2 pq = Q - P;
  vec2 rs = S - R;
  float denominator = pq.x * rs.y - pq.y * rs.x;
  float t = denominator != 0.0f ? ((R.x - P.x) * rs.y - (R.y - P.y) * rs.x) / denominator : 0.5f;
  // The thick vertex lies in both front faces and both back faces.
  ProjectedVertex thick = preparePieceVertex(genericPieceVertex(cell, params, P + clamp(t, 0.0f, 1.0f) * pq, front0, back0));
  ProjectedVertex vp = preparePieceVertex(genericPieceVertex(cell, params, P, front0, front0));
  ProjectedVertex vq = preparePieceVertex(genericPieceVertex(cell, params, Q, front0, front0));
  ProjectedVertex vr = preparePieceVertex(genericPieceVertex(cell, params, R, front0, front0));
  ProjectedVertex vs = preparePieceVertex(genericPieceVertex(cell, params, S, front1, front1));
  // Outline (p, r, q, s): each edge lies in one front and one back face.
  emitTriangle(thick, vp, vr);
  emitTriangle(thick, vr, vq);
  emitTriangle(thick, vq, vs);
  emitTriangle(thick, vs, vp);
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
namespace cellproj::glsl {
// The twin's convenience: a cell's triangles (3 vertices each) and counts.
struct CellProjection {
  std::vector<ProjectedVertex> vertices;
  int triangleCount = 0;
  int pieceCount = 0;
};
inline CellProjection projectCellOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces) {
  CellProjection result;
  triangleSink = &result.vertices;
  const ivec2 counts = overlayCell(params, cell, faces, true, 1 << 30);
  triangleSink = nullptr;
  result.triangleCount = counts.x;
  result.pieceCount = counts.y;
  return result;
}
inline CellProjection projectTetraOnCpu(ProjectionParams params, CellGeometry cell, uint frontMask) {
  CellProjection result;
  triangleSink = &result.vertices;
  overlayTetra(params, cell, frontMask);
  triangleSink = nullptr;
  result.triangleCount = int(result.vertices.size() / 3);
  result.pieceCount = result.triangleCount;
  return result;
}
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_CELL_OVERLAY_H
