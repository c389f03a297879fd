// The overlay of a cell's projected front and back faces (cell_projection.h
// explains the construction). Each non-empty piece is fanned from its first
// vertex into triangles, handed to emitTriangle(a, b, c) one by one, so no
// stage keeps a cell's triangles in a local array (lavapipe spills such
// arrays to memory and indexes them with long select chains).
//
// GLSL: the shader defines
//   void emitTriangle(ProjectedVertex a, ProjectedVertex b, ProjectedVertex c)
// after including cell_projection.h and before including this file.
// C++: triangles go to the thread-local vector triangleSink (if set); the
// twin helper projectCellOnCpu below sets it.
#ifndef CELLPROJ_CELL_OVERLAY_H
#define CELLPROJ_CELL_OVERLAY_H

#include "cell_projection.h"

#ifdef __cplusplus
#include <vector>
namespace cellproj::glsl {
inline thread_local std::vector<ProjectedVertex>* triangleSink = nullptr;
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
const int kMaxCellTriangles = 24;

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
      ProjectedVertex first = genericPieceVertex(cell, params, piece.points[0], faces.corners[f], faces.corners[b]);
      ProjectedVertex previous = genericPieceVertex(cell, params, piece.points[1], faces.corners[f], faces.corners[b]);
      for (int k = 2; k < kMaxPolygon; ++k) {
        if (k >= piece.count) break;
        ProjectedVertex current = genericPieceVertex(cell, params, piece.points[k], faces.corners[f], faces.corners[b]);
        if (triangles < maxTriangles) emitTriangle(first, previous, current);
        triangles += 1;
        previous = current;
      }
    }
  }
  return ivec2(triangles, pieces);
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
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_CELL_OVERLAY_H
