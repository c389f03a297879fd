// The faces a cell takes part with in the projection (DESIGN.md §2 step 4),
// decoded from a cell record on the GPU and in its C++ twin alike. The zoo
// face tables here must equal engine/mesh/zoo.cpp's (tests/render check it).
#ifndef CELLPROJ_ZOO_FACES_H
#define CELLPROJ_ZOO_FACES_H

#include "cell_projection.h"
#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// 48 bytes per sorted cell in std430.
struct CellRecord {
  uvec4 pointsLow;   // local vertices 0-3: indices into the frame's point buffer
  uvec4 pointsHigh;  // local vertices 4-7 (unused ones 0)
  uvec4 info;        // x: vertex count (4 tetra, 5 pyramid, 6 wedge, 8 hexahedron)
                     // y: bit f: quad face f is split into two triangles
                     // z: bit f: quad face f's lowest-index diagonal runs from face
                     //    vertex 1 to 3 (else 0 to 2), split or not
                     // w: front bits, one per face taken whole or per half of a split
                     //    quad, in face order (bit set: the eye is outside)
};

// The face a triangle of the per-pixel methods lies in (TriangleRecord,
// cell_walk.h): its local corners, a byte each, lowest first, 0xFF past a
// triangle's third; kNoFace for the overlay's triangles.
const uint kNoFace = 0xFFFFFFFFu;

CELLPROJ_FN uint faceCornerWord(ivec4 corners) {
  return uint(corners.x) | (uint(corners.y) << 8u) | (uint(corners.z) << 16u) |
         ((corners.w >= 0 ? uint(corners.w) : 255u) << 24u);
}

CELLPROJ_FN bool faceHasCorner(uint word, uint local) {
  return (word & 255u) == local || ((word >> 8u) & 255u) == local || ((word >> 16u) & 255u) == local ||
         (word >> 24u) == local;
}

// Local face f of a zoo cell with `vertexCount` vertices, VTK order,
// outward; w = -1 for triangles. Same tables as engine/mesh/zoo.cpp.
CELLPROJ_FN ivec4 zooFace(uint vertexCount, int f) {
  if (vertexCount == 4u) {
    if (f == 0) return ivec4(0, 1, 3, -1);
    if (f == 1) return ivec4(1, 2, 3, -1);
    if (f == 2) return ivec4(2, 0, 3, -1);
    return ivec4(0, 2, 1, -1);
  }
  if (vertexCount == 5u) {
    if (f == 0) return ivec4(0, 3, 2, 1);
    if (f == 1) return ivec4(0, 1, 4, -1);
    if (f == 2) return ivec4(1, 2, 4, -1);
    if (f == 3) return ivec4(2, 3, 4, -1);
    return ivec4(3, 0, 4, -1);
  }
  if (vertexCount == 6u) {
    if (f == 0) return ivec4(0, 1, 2, -1);
    if (f == 1) return ivec4(3, 5, 4, -1);
    if (f == 2) return ivec4(0, 3, 4, 1);
    if (f == 3) return ivec4(1, 4, 5, 2);
    return ivec4(2, 5, 3, 0);
  }
  if (f == 0) return ivec4(0, 4, 7, 3);
  if (f == 1) return ivec4(1, 2, 6, 5);
  if (f == 2) return ivec4(0, 1, 5, 4);
  if (f == 3) return ivec4(3, 7, 6, 2);
  if (f == 4) return ivec4(0, 3, 2, 1);
  return ivec4(4, 5, 6, 7);
}

CELLPROJ_FN int zooFaceCount(uint vertexCount) {
  if (vertexCount == 4u) return 4;
  if (vertexCount == 8u) return 6;
  return 5;
}

// The faces of a record, split quads as their two triangles (diagonal 0-2:
// (0,1,2), (0,2,3); diagonal 1-3: (1,2,3), (1,3,0)), in face order.
CELLPROJ_FN CellFaces decodeCellFaces(uvec4 info) {
  CellFaces faces;
  for (int k = 0; k < kMaxCellFaces; ++k) faces.corners[k] = ivec4(0, 0, 0, -1);
  faces.count = 0;
  faces.frontMask = info.w;
  int faceCount = zooFaceCount(info.x);
  for (int f = 0; f < 6; ++f) {
    if (f >= faceCount) break;
    ivec4 face = zooFace(info.x, f);
    bool split = face.w >= 0 && ((info.y >> uint(f)) & 1u) != 0u;
    bool oneThree = face.w >= 0 && ((info.z >> uint(f)) & 1u) != 0u;
    if (!split) {
      // Whole: rotated so that its diagonal runs from corner x to corner z
      // (carrierTriangle, cell_projection.h); the orientation is kept.
      faces.corners[faces.count] = oneThree ? ivec4(face.y, face.z, face.w, face.x) : face;
      faces.count += 1;
    } else if (((info.z >> uint(f)) & 1u) != 0u) {
      faces.corners[faces.count] = ivec4(face.y, face.z, face.w, -1);
      faces.corners[faces.count + 1] = ivec4(face.y, face.w, face.x, -1);
      faces.count += 2;
    } else {
      faces.corners[faces.count] = ivec4(face.x, face.y, face.z, -1);
      faces.corners[faces.count + 1] = ivec4(face.x, face.z, face.w, -1);
      faces.count += 2;
    }
  }
  return faces;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_ZOO_FACES_H
