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
// Each triangle also carries its TriangleRecord (cell_walk.h): the cell
// record's index, which the shaders and the twin's sink attach, and the
// face it lies in, which emitFrontFaces sets through
//   void setTriangleFace(uint corners).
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
  std::vector<uvec2> records;  // per triangle: TriangleRecord (cell_walk.h)
  uint record = 0u;            // the current cell's
  uint face = kNoFace;         // the current face's corners
};
inline thread_local OverlaySink* overlaySink = nullptr;
inline void setTriangleFace(uint corners) {
  if (overlaySink) overlaySink->face = corners;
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
  overlaySink->records.push_back(uvec2(overlaySink->record, overlaySink->face));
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

CELLPROJ_FN uint emitProfileVertex(ProjectionParams params, vec2 ndc, vec2 attributes, int corner) {
  return emitCornerVertex(screenPieceVertex(params, ndc, attributes, attributes), corner);
}

// The fan triangle (thick, a, b) over outline edge A -> B, thick vertex at
// T; turn: the outline's orientation. A triangle that turns against the
// outline (T a rounding error across the edge) is emitted empty (all three
// vertices thick): the fan's others then cover the outline once, where it
// would cover a sliver twice.
CELLPROJ_FN void emitFanTriangle(uint thick, uint a, uint b, vec2 T, vec2 A, vec2 B, float turn) {
  bool keep = cross2(A - T, B - T) * turn > 0.0f;
  emitTriangle(thick, keep ? a : thick, keep ? b : thick);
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
  // Both classes take one code path, the class picked by selects: a SIMD
  // device (lavapipe) runs both sides of a branch for a group that holds
  // both classes, and the thick vertex's colour is most of a
  // tetrahedron's cost. The thick vertex T lies on a front and a back
  // surface; the outline O0 O1 O2 (O3), counter-clockwise or not (turn),
  // has 3 corners in class 1 and 4 in class 2.
  int fronts = bitCount(frontMask & 15u);
  bool lone = fronts != 2;
  // Class 1: the lone face (the one front face, or the one back face) is
  // opposite the apex A (tetraFaceLacks); X, Y, Z are its corners in its
  // outward order.
  int loneFace = 0;
  for (int f = 0; f < 4; ++f) {
    bool isFront = ((frontMask >> uint(f)) & 1u) != 0u;
    if (isFront == (fronts == 1)) loneFace = f;
  }
  vec2 A = ndc3, X = ndc0, Y = ndc2, Z = ndc1;
  vec2 aA = at3, aX = at0, aY = at2, aZ = at1;
  int cX = 0, cY = 2, cZ = 1;
  if (loneFace == 0) { A = ndc2; X = ndc0; Y = ndc1; Z = ndc3; aA = at2; aX = at0; aY = at1; aZ = at3; cX = 0; cY = 1; cZ = 3; }
  if (loneFace == 1) { A = ndc0; X = ndc1; Y = ndc2; Z = ndc3; aA = at0; aX = at1; aY = at2; aZ = at3; cX = 1; cY = 2; cZ = 3; }
  if (loneFace == 2) { A = ndc1; X = ndc2; Y = ndc0; Z = ndc3; aA = at1; aX = at2; aY = at0; aZ = at3; cX = 2; cY = 0; cZ = 3; }
  float area = cross2(Y - X, Z - X);
  float wy = area != 0.0f ? cross2(A - X, Z - X) / area : 1.0f / 3.0f;
  float wz = area != 0.0f ? cross2(Y - X, A - X) / area : 1.0f / 3.0f;
  vec2 onFace = aX + wy * (aY - aX) + wz * (aZ - aX);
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
  // Class 2's outline is (p, r, q, s): each edge lies in one front and one
  // back face (the front faces are (p, q, r) and (p, q, s), the back ones
  // (p, r, s) and (q, r, s)). Class 1's is the lone face's (X, Y, Z).
  vec2 T = lone ? A : P + t * pq;
  vec2 atFront = lone ? (fronts == 1 ? onFace : aA) : aP + t * (aQ - aP);
  vec2 atBack = lone ? (fronts == 1 ? aA : onFace) : aR + u * (aS - aR);
  vec2 O0 = lone ? X : P, O1 = lone ? Y : R, O2 = lone ? Z : Q;
  vec2 a0 = lone ? aX : aP, a1 = lone ? aY : aR, a2 = lone ? aZ : aQ;
  int c0 = lone ? cX : p, c1 = lone ? cY : r, c2 = lone ? cZ : q;
  float turn = cross2(O1 - O0, O2 - O0) + (lone ? 0.0f : cross2(O2 - O0, S - O0));
  uint thick = emitVertex(screenPieceVertex(params, T, atFront, atBack));
  uint v0 = emitProfileVertex(params, O0, a0, c0);
  uint v1 = emitProfileVertex(params, O1, a1, c1);
  uint v2 = emitProfileVertex(params, O2, a2, c2);
  emitFanTriangle(thick, v0, v1, T, O0, O1, turn);
  emitFanTriangle(thick, v1, v2, T, O1, O2, turn);
  if (lone) {
    emitFanTriangle(thick, v2, v0, T, O2, O0, turn);
  } else {
    uint v3 = emitProfileVertex(params, S, aS, s);
    emitFanTriangle(thick, v2, v3, T, O2, S, turn);
    emitFanTriangle(thick, v3, v0, T, S, O0, turn);
  }
}

// Hexahedra by class: the common view of a hexahedron whose six faces are
// taken whole, three front faces meeting at one corner P and three back
// faces at the opposite corner Q (78 % of the default shell's hexahedra;
// the paper's Figure 1). The other corners form the silhouette ring
// h0 ... h5, counter-clockwise on the screen: the front faces are
// F_i = (P, h(2i+1), h(2i+2), h(2i+3)), the back faces
// B_j = (Q, h(2j), h(2j+1), h(2j+2)) (indices mod 6). Inside the outline
// the only edges are the front spokes P-h(odd) and the back spokes
// Q-h(even), so every vertex of the overlay is a ring corner (a profile
// vertex), P, Q, or a crossing of a front spoke with a back spoke. Piece
// F_i n B_j is the convex hull of: the ring corners the two faces share
// (two for j = i and j = i + 1, none for j = i + 2), P where it lies in
// B_j, Q where it lies in F_i, and the crossings of F_i's two spokes with
// B_j's two. All of it follows from 24 orientations (hexTripodState): no
// clipping, each vertex made and coloured once, and the triangle count
// (each piece of n vertices fans into n - 2) without emitting anything.
// The CPU sends these cells to project_hex.comp (hexByClass), so a SIMD
// group never runs both this and the general overlay.

// Per corner P of a hexahedron (VTK order): its ring, h0 ... h5 three bits
// each; the local faces F_0, F_1, F_2 then B_0, B_1, B_2, three bits each;
// the front mask that makes P the front corner (its three faces); and the
// opposite corner Q (tests/reference/projection_twin_test.cpp derives the
// table again from zooFace).
CELLPROJ_FN uvec4 hexTripodTable(int corner) {
  if (corner == 0) return uvec4(0xa7e5u, 0xbaa0u, 0x15u, 6u);
  if (corner == 1) return uvec4(0x4b93u, 0x5711u, 0x16u, 7u);
  if (corner == 2) return uvec4(0x18377u, 0x2ae1u, 0x1au, 4u);
  if (corner == 3) return uvec4(0x16f01u, 0xd518u, 0x19u, 5u);
  if (corner == 4) return uvec4(0x290feu, 0xc750u, 0x25u, 2u);
  if (corner == 5) return uvec4(0x27c88u, 0x38a9u, 0x26u, 3u);
  if (corner == 6) return uvec4(0x3b46cu, 0x4559u, 0x2au, 0u);
  return uvec4(0x3581au, 0xa8e8u, 0x29u, 1u);
}

// The front corner P of a cell record drawn by class, or -1: a hexahedron
// with no split face whose front faces are the three at one corner.
CELLPROJ_FN int hexTripodCorner(uvec4 info) {
  if (info.x != 8u || (info.y & 63u) != 0u) return -1;
  for (int corner = 0; corner < 8; ++corner)
    if ((info.w & 63u) == hexTripodTable(corner).z) return corner;
  return -1;
}

CELLPROJ_FN int ringCorner(uint ring, int k) { return int((ring >> uint(3 * k)) & 7u); }

struct HexTripod {
  vec2 p;
  vec2 q;
  vec2 h[6];
  int corners[6];   // local corner of h_k
  int cornerP;
  int cornerQ;
  uint faceWord;    // hexTripodTable(P).y
  uint crossings;   // bit 3a + b: front spoke a (to h(2a+1)) crosses back spoke b (to h(2b))
  uint pInBack;     // bit j: P lies in B_j (closed)
  uint qInFront;    // bit i: Q lies in F_i (closed)
  int triangles;
  int pieces;
  vec2 crossingAt[9];  // the crossings' ndc, bit 3a + b (emitHexTripod places all nine once; only set bits are read)
};

// The vertex count of piece F_i n B_j (at most 8).
CELLPROJ_FN int tripodPieceSize(HexTripod t, int i, int j) {
  int ringCorners = j == i || j == (i + 1) % 3 ? 2 : 0;
  uint spokes = (1u << uint(3 * i + j)) | (1u << uint(3 * i + (j + 1) % 3)) | (1u << uint(3 * ((i + 1) % 3) + j)) |
                (1u << uint(3 * ((i + 1) % 3) + (j + 1) % 3));
  return ringCorners + int((t.pInBack >> uint(j)) & 1u) + int((t.qInFront >> uint(i)) & 1u) +
         bitCount(t.crossings & spokes);
}

CELLPROJ_FN HexTripod hexTripodState(ScreenCell screen, int corner) {
  HexTripod t;
  uvec4 table = hexTripodTable(corner);
  t.cornerP = corner;
  t.cornerQ = int(table.w);
  t.faceWord = table.y;
  t.p = screen.ndc[corner];
  t.q = screen.ndc[t.cornerQ];
  for (int k = 0; k < 6; ++k) {
    t.corners[k] = ringCorner(table.x, k);
    t.h[k] = screen.ndc[t.corners[k]];
  }
  // The ring's orientation on the screen (the front faces' common one).
  float area = 0.0f;
  for (int k = 0; k < 6; ++k) area += cross2(t.h[k] - t.p, t.h[(k + 1) % 6] - t.p);
  float turn = area < 0.0f ? -1.0f : 1.0f;
  // Front spoke a runs P -> h(2a+1), back spoke b runs Q -> h(2b).
  float sideOfQ[3];   // of Q from front spoke a
  float sideOfP[3];   // of P from back spoke b
  for (int a = 0; a < 3; ++a) sideOfQ[a] = turn * cross2(t.h[2 * a + 1] - t.p, t.q - t.p);
  for (int b = 0; b < 3; ++b) sideOfP[b] = turn * cross2(t.h[2 * b] - t.q, t.p - t.q);
  t.crossings = 0u;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      // Proper crossings only: a touch at an end is P, Q or a ring corner,
      // which the pieces already hold.
      float ofEnd = turn * cross2(t.h[2 * a + 1] - t.p, t.h[2 * b] - t.p);
      float ofStart = turn * cross2(t.h[2 * b] - t.q, t.h[2 * a + 1] - t.q);
      bool apart = (sideOfQ[a] < 0.0f && ofEnd > 0.0f) || (sideOfQ[a] > 0.0f && ofEnd < 0.0f);
      bool across = (sideOfP[b] < 0.0f && ofStart > 0.0f) || (sideOfP[b] > 0.0f && ofStart < 0.0f);
      if (apart && across) t.crossings |= 1u << uint(3 * a + b);
    }
  // The sectors are convex (each face's angle at P or Q is below pi), so
  // the closed cone test is exact; a point on a spoke lies in both.
  t.pInBack = 0u;
  t.qInFront = 0u;
  for (int j = 0; j < 3; ++j)
    if (sideOfP[j] >= 0.0f && sideOfP[(j + 1) % 3] <= 0.0f) t.pInBack |= 1u << uint(j);
  for (int i = 0; i < 3; ++i)
    if (sideOfQ[i] >= 0.0f && sideOfQ[(i + 1) % 3] <= 0.0f) t.qInFront |= 1u << uint(i);
  for (int m = 0; m < 9; ++m) t.crossingAt[m] = vec2(0.0f);
  t.triangles = 0;
  t.pieces = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      int n = tripodPieceSize(t, i, j);
      if (n >= 3) {
        t.triangles += n - 2;
        t.pieces += 1;
      }
    }
  // Every vertex is stored (8 plus the crossings) in the cell's 3 slots per
  // triangle: degenerate views (P on Q) pad with empty triangles.
  int vertices = 8 + bitCount(t.crossings);
  t.triangles = max(t.triangles, (vertices + 2) / 3);
  return t;
}

// Where front spoke a (P -> h(2a+1)) meets back spoke b (Q -> h(2b)): the
// parameters along each (x: front, y: back).
CELLPROJ_FN vec2 tripodCrossingParameters(HexTripod t, int a, int b) {
  vec2 front = t.h[2 * a + 1] - t.p;
  vec2 back = t.h[2 * b] - t.q;
  vec2 w = t.q - t.p;
  float denominator = cross2(front, back);
  if (denominator == 0.0f) return vec2(0.5f);
  return clamp(vec2(cross2(w, back) / denominator, cross2(w, front) / denominator), vec2(0.0f), vec2(1.0f));
}

// Monotone in the angle of d (a "diamond angle" in [0, 4)).
CELLPROJ_FN float diamondAngle(vec2 d) {
  float l = abs(d.x) + abs(d.y);
  if (!(l > 0.0f)) return 0.0f;
  float x = d.x / l;
  if (d.y >= 0.0f) return 1.0f - x;
  return 3.0f + x;
}

// A piece's vertices (cell indices) and their sort keys.
struct TripodPiece {
  float key[8];
  uint vertex[8];
};

CELLPROJ_FN TripodPiece tripodOrder(TripodPiece piece, int a, int b) {
  if (piece.key[b] < piece.key[a]) {
    float k = piece.key[a];
    piece.key[a] = piece.key[b];
    piece.key[b] = k;
    uint v = piece.vertex[a];
    piece.vertex[a] = piece.vertex[b];
    piece.vertex[b] = v;
  }
  return piece;
}

// Emits piece F_i n B_j: its vertices (emitHexTripod's indices) sorted by
// angle about their mean (the piece is convex), fanned from the first.
// emitted: the cell's triangles so far. Returns the triangles it counts.
CELLPROJ_FN int emitTripodPiece(HexTripod t, int i, int j, int emitted, int maxTriangles) {
  int n = tripodPieceSize(t, i, j);
  if (n < 3) return 0;
  TripodPiece piece;
  bool valid[8];
  vec2 at[8];
  for (int k = 0; k < 8; ++k) {
    valid[k] = false;
    piece.vertex[k] = 0u;
    at[k] = vec2(0.0f);
  }
  // The ring corners the faces share (j = i: h(2i+1), h(2i+2); j = i + 1:
  // h(2i+2), h(2i+3)); ring corner k is vertex k.
  if (j == i || j == (i + 1) % 3) {
    int first = (j == i ? 2 * i + 1 : 2 * i + 2) % 6;
    int second = (first + 1) % 6;
    valid[0] = true;
    piece.vertex[0] = uint(first);
    at[0] = t.h[first];
    valid[1] = true;
    piece.vertex[1] = uint(second);
    at[1] = t.h[second];
  }
  valid[2] = ((t.pInBack >> uint(j)) & 1u) != 0u;
  piece.vertex[2] = 6u;
  at[2] = t.p;
  valid[3] = ((t.qInFront >> uint(i)) & 1u) != 0u;
  piece.vertex[3] = 7u;
  at[3] = t.q;
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y) {
      int a = x == 0 ? i : (i + 1) % 3;
      int b = y == 0 ? j : (j + 1) % 3;
      uint bit = uint(3 * a + b);
      int slot = 4 + 2 * x + y;
      valid[slot] = ((t.crossings >> bit) & 1u) != 0u;
      piece.vertex[slot] = 8u + uint(bitCount(t.crossings & ((1u << bit) - 1u)));
      at[slot] = t.crossingAt[bit];
    }
  vec2 mean = vec2(0.0f);
  for (int k = 0; k < 8; ++k)
    if (valid[k]) mean += at[k];
  mean /= float(n);
  for (int k = 0; k < 8; ++k) piece.key[k] = valid[k] ? diamondAngle(at[k] - mean) : 8.0f;
  // Batcher's 19-comparator network for 8 keys (the absent ones last).
  piece = tripodOrder(piece, 0, 2); piece = tripodOrder(piece, 1, 3);
  piece = tripodOrder(piece, 4, 6); piece = tripodOrder(piece, 5, 7);
  piece = tripodOrder(piece, 0, 4); piece = tripodOrder(piece, 1, 5);
  piece = tripodOrder(piece, 2, 6); piece = tripodOrder(piece, 3, 7);
  piece = tripodOrder(piece, 0, 1); piece = tripodOrder(piece, 2, 3);
  piece = tripodOrder(piece, 4, 5); piece = tripodOrder(piece, 6, 7);
  piece = tripodOrder(piece, 2, 4); piece = tripodOrder(piece, 3, 5);
  piece = tripodOrder(piece, 1, 4); piece = tripodOrder(piece, 3, 6);
  piece = tripodOrder(piece, 1, 2); piece = tripodOrder(piece, 3, 4); piece = tripodOrder(piece, 5, 6);
  for (int k = 1; k < 7; ++k) {
    if (k + 1 >= n) break;
    if (emitted + k - 1 < maxTriangles) emitTriangle(piece.vertex[0], piece.vertex[k], piece.vertex[k + 1]);
  }
  return n - 2;
}

// The tripod's vertices, then its pieces' triangles; x: the triangles
// counted (hexTripodState, the count pass's), y: the pieces.
CELLPROJ_FN ivec2 emitHexTripod(ProjectionParams params, ScreenCell screen, CellFaces faces, HexTripod t,
                                int maxTriangles) {
  // Vertices 0-5: the ring, profile vertices (zero thickness).
  for (int k = 0; k < 6; ++k) emitProfileVertex(params, t.h[k], screen.attributes[t.corners[k]], t.corners[k]);
  // 6: P, on the front; its back in the back face that holds it. 7: Q, on
  // the back; its front in the front face that holds it (faceAttributes:
  // a whole quadrilateral's carrier half, as in the general overlay).
  vec2 atP = screen.attributes[t.cornerP];
  vec2 atQ = screen.attributes[t.cornerQ];
  int backOfP = findLSB(t.pInBack);
  int frontOfQ = findLSB(t.qInFront);
  vec2 behindP = backOfP >= 0 ? faceAttributes(screen, faces.corners[(t.faceWord >> uint(9 + 3 * backOfP)) & 7u], t.p) : atP;
  vec2 beforeQ = frontOfQ >= 0 ? faceAttributes(screen, faces.corners[(t.faceWord >> uint(3 * frontOfQ)) & 7u], t.q) : atQ;
  emitVertex(screenPieceVertex(params, t.p, atP, behindP));
  emitVertex(screenPieceVertex(params, t.q, beforeQ, atQ));
  // 8 on: the crossings in bit order; along a spoke (a cell edge) the
  // surface attributes are affine in ndc.
  // The crossings' places first, then one loop that colours them, as many
  // times as the cell has crossings: a SIMD device runs an unrolled
  // vertex colour for every possible crossing, present or not.
  vec2 crossingFront[9];
  vec2 crossingBack[9];
  for (int m = 0; m < 9; ++m) {
    int a = m / 3;
    int b = m % 3;
    vec2 uv = tripodCrossingParameters(t, a, b);
    crossingFront[m] = mix(atP, screen.attributes[t.corners[2 * a + 1]], uv.x);
    crossingBack[m] = mix(atQ, screen.attributes[t.corners[2 * b]], uv.y);
    t.crossingAt[m] = t.p + uv.x * (t.h[2 * a + 1] - t.p);
  }
  uint remaining = t.crossings;
  while (remaining != 0u) {
    int m = findLSB(remaining);
    remaining &= remaining - 1u;
    emitVertex(screenPieceVertex(params, t.crossingAt[m], crossingFront[m], crossingBack[m]));
  }
  int emitted = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) emitted += emitTripodPiece(t, i, j, emitted, maxTriangles);
  // Padding (hexTripodState): empty triangles.
  for (int k = 0; k < 6; ++k)
    if (emitted < t.triangles && emitted < maxTriangles) {
      emitTriangle(0u, 0u, 0u);
      emitted += 1;
    }
  return ivec2(t.triangles, t.pieces);
}

// The whole overlay of a cell hexTripodCorner gives `corner` (emit false:
// the counts only).
CELLPROJ_FN ivec2 overlayHexTripod(ProjectionParams params, CellGeometry cell, CellFaces faces, int corner, bool emit,
                                   int maxTriangles) {
  ScreenCell screen = screenCell(params, cell);
  HexTripod t = hexTripodState(screen, corner);
  if (!emit) return ivec2(t.triangles, t.pieces);
  return emitHexTripod(params, screen, faces, t, maxTriangles);
}

// Hexahedra by class, the second class: one face alone on its side (an
// axis-aligned view of a structured grid: one front face, its four
// neighbours back or edge-on). The lone face L (corners c0 ... c3) is the
// outline; the opposite face O (d0 ... d3, d_i across the edge from c_i)
// projects inside it, and each side face S_k between them is the
// quadrilateral (c_k, c_k+1, d_k+1, d_k). The pieces are O and the four
// sides: 8 vertices (the c_i profile vertices, the d_i thick ones, their
// other surface on L) and 10 triangles, always. O and each side are cut
// along their own diagonal (the carrier's, or the split's: a side seen
// edge-on projects to a line and is split), so every triangle lies on one
// plane of each surface, as the general overlay's pieces do.

// A hexahedron record's faces: x, bit f: local face f is front; y, bit f:
// it is split and its halves face apart (a fold).
CELLPROJ_FN uvec2 hexFaceSides(uvec4 info) {
  uint front = 0u;
  uint fold = 0u;
  uint bit = 0u;
  for (int f = 0; f < 6; ++f) {
    uint first = (info.w >> bit) & 1u;
    bit += 1u;
    if (((info.y >> uint(f)) & 1u) != 0u) {
      if (((info.w >> bit) & 1u) != first) fold |= 1u << uint(f);
      bit += 1u;
    }
    front |= first << uint(f);
  }
  return uvec2(front, fold);
}

// The lone face of a record in this class, or -1: a hexahedron with one
// front face, or one back face, no fold, and that face and its opposite
// whole. x of the result: the face; y: 1 when it is the front one.
CELLPROJ_FN ivec2 hexLoneFace(uvec4 info) {
  if (info.x != 8u) return ivec2(-1, 0);
  uvec2 sides = hexFaceSides(info);
  if (sides.y != 0u) return ivec2(-1, 0);
  ivec2 lone = ivec2(-1, 0);
  if (bitCount(sides.x) == 1) lone = ivec2(findLSB(sides.x), 1);
  if (bitCount(sides.x) == 5) lone = ivec2(findLSB(~sides.x & 63u), 0);
  if (lone.x < 0) return lone;
  // Faces 2m and 2m + 1 are opposite (zoo.h).
  uint pair = 3u << uint(lone.x & ~1);
  if ((info.y & pair) != 0u) return ivec2(-1, 0);
  return lone;
}

// The corners d0 ... d3 across the edges from face f's corners (zooFace
// order).
CELLPROJ_FN ivec4 hexAcross(int f) {
  if (f == 0) return ivec4(1, 5, 6, 2);
  if (f == 1) return ivec4(0, 3, 7, 4);
  if (f == 2) return ivec4(3, 2, 6, 7);
  if (f == 3) return ivec4(0, 4, 5, 1);
  if (f == 4) return ivec4(4, 7, 6, 5);
  return ivec4(0, 1, 2, 3);
}

CELLPROJ_FN int ivec4At(ivec4 v, int k) { return k == 0 ? v.x : (k == 1 ? v.y : (k == 2 ? v.z : v.w)); }

// Whether the diagonal of local face f (the carrier's or the split's, as
// the record says) joins corners a and b.
CELLPROJ_FN bool hexDiagonalJoins(uvec4 info, int f, int a, int b) {
  ivec4 face = zooFace(8u, f);
  bool oneThree = ((info.z >> uint(f)) & 1u) != 0u;
  int x = oneThree ? face.y : face.x;
  int z = oneThree ? face.w : face.z;
  return (x == a && z == b) || (x == b && z == a);
}

// The local face holding corners a and b, other than `other`.
CELLPROJ_FN int hexFaceWith(int a, int b, int other) {
  int found = -1;
  for (int f = 0; f < 6; ++f) {
    if (f == other) continue;
    ivec4 face = zooFace(8u, f);
    bool hasA = face.x == a || face.y == a || face.z == a || face.w == a;
    bool hasB = face.x == b || face.y == b || face.z == b || face.w == b;
    if (hasA && hasB) found = f;
  }
  return found;
}

// x: triangles, y: pieces (emit false: the counts only).
CELLPROJ_FN ivec2 overlayHexLoneFace(ProjectionParams params, CellGeometry cell, uvec4 info, ivec2 lone, bool emit) {
  if (!emit) return ivec2(10, 5);
  ScreenCell screen = screenCell(params, cell);
  ivec4 c = zooFace(8u, lone.x);
  ivec4 d = hexAcross(lone.x);
  // L with its diagonal from x to z (faceAttributes' carrier), as
  // decodeCellFaces takes a whole face.
  ivec4 carrier = ((info.z >> uint(lone.x)) & 1u) != 0u ? ivec4(c.y, c.z, c.w, c.x) : c;
  bool front = lone.y != 0;
  for (int k = 0; k < 4; ++k) {
    int corner = ivec4At(c, k);
    emitProfileVertex(params, screen.ndc[corner], screen.attributes[corner], corner);
  }
  for (int k = 0; k < 4; ++k) {
    int corner = ivec4At(d, k);
    vec2 ndc = screen.ndc[corner];
    vec2 own = screen.attributes[corner];
    vec2 onLone = faceAttributes(screen, carrier, ndc);
    emitVertex(screenPieceVertex(params, ndc, front ? onLone : own, front ? own : onLone));
  }
  // O (vertices 4-7) along its diagonal, then each side (c_k, c_k+1,
  // d_k+1, d_k) along its own.
  if (hexDiagonalJoins(info, lone.x ^ 1, d.x, d.z)) {
    emitTriangle(4u, 5u, 6u);
    emitTriangle(4u, 6u, 7u);
  } else {
    emitTriangle(5u, 6u, 7u);
    emitTriangle(5u, 7u, 4u);
  }
  for (int k = 0; k < 4; ++k) {
    int next = (k + 1) % 4;
    int side = hexFaceWith(ivec4At(c, k), ivec4At(c, next), lone.x);
    if (hexDiagonalJoins(info, side, ivec4At(c, k), ivec4At(d, next))) {
      emitTriangle(uint(k), uint(next), 4u + uint(next));
      emitTriangle(uint(k), 4u + uint(next), 4u + uint(k));
    } else {
      emitTriangle(uint(k), uint(next), 4u + uint(k));
      emitTriangle(uint(next), 4u + uint(next), 4u + uint(k));
    }
  }
  return ivec2(10, 5);
}

// Whether a record is projected by class (project_hex.comp); the CPU asks
// for every drawn cell, so the tripod's test is one bit of the 64 front
// masks (the eight corner masks of hexTripodTable: 0x15, 0x16, 0x19, 0x1a,
// 0x25, 0x26, 0x29, 0x2a) rather than hexTripodCorner's loop.
CELLPROJ_FN bool hexByClass(uvec4 info) {
  if (info.x != 8u) return false;
  if ((info.y & 63u) == 0u) {
    uint mask = info.w & 63u;
    uint word = mask < 32u ? 0x06600000u : 0x00000660u;
    if (((word >> (mask & 31u)) & 1u) != 0u) return true;
  }
  return hexLoneFace(info).x >= 0;
}

// The per-pixel colour methods need of a cell only the pixels its ray
// enters it at (their fragments walk the cell, cell_walk.h): its front
// faces, each as a convex polygon over its projected corners (a
// quadrilateral taken whole is convex in projection: the CPU takes it whole
// only then), dilated by kFaceDilation pixels and fanned from its first
// corner. The dilation makes the coverage conservative: the rasterizer's
// snapping, and the float rounding between a face's projection and the
// walk's ray, can no longer leave a pixel whose ray enters the cell with no
// fragment (measured: isolated pixels up to 0.07 off on the default shell,
// faces seen nearly edge-on). A pixel near the edge between two front
// faces then has a fragment of each; the walk counts only the one whose
// face's undilated projection holds the pixel (cell_walk.h ownsPixel), so
// each pixel counts each cell once.
const float kFaceDilation = 1.0f / 32.0f;

CELLPROJ_FN int frontFaceTriangles(CellFaces faces) {
  int triangles = 0;
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    triangles += faces.corners[f].w >= 0 ? 2 : 1;
  }
  return triangles;
}

// frontFaceTriangles of a cell record (what emitFrontFaces emits for it),
// a tetrahedron's without decoding its faces (the CPU lays out every
// record of a frame with this).
CELLPROJ_FN int recordFrontTriangles(uvec4 info) {
  if (info.x == 4u) return bitCount(info.w & 15u);
  return frontFaceTriangles(decodeCellFaces(info));
}

CELLPROJ_FN uint emitNdcVertex(vec2 ndc) {
  ProjectedVertex v;
  v.position = vec4(ndc.x, ndc.y, 0.0f, 1.0f);
  v.surfaces = vec4(0.0f);
  v.color = vec4(0.0f);
  return emitVertex(v);
}

// Corner `here` of a convex polygon (previous and next its neighbours, in
// pixels) moved out so that both its edges move out by `by` pixels
// (orientation: the polygon's, +1 counter-clockwise): the miter, by /
// sin(half the angle) long, capped at kMaxDilationMove pixels. A sliver
// (a face seen nearly edge-on, whose long edges the ray may enter through
// a thousandth of a pixel from where the rasterizer puts them) still has
// its long edges moved out by that cap times the sine: 2e-3 pixels at an
// angle of 1e-3.
const float kMaxDilationMove = 2.0f;

CELLPROJ_FN vec2 dilatedCorner(vec2 previous, vec2 here, vec2 next, float orientation, float by) {
  vec2 e1 = here - previous;
  vec2 e2 = next - here;
  float l1 = length(e1);
  float l2 = length(e2);
  if (!(l1 > 0.0f) || !(l2 > 0.0f)) return here;
  // Outward normals: the right of each edge for a counter-clockwise polygon.
  vec2 n1 = orientation * vec2(e1.y, -e1.x) / l1;
  vec2 n2 = orientation * vec2(e2.y, -e2.x) / l2;
  // The miter n1 + n2 over 1 + n1 . n2 moves both edges by `by`; a corner
  // turning by almost pi (1 + n1 . n2 -> 0) takes the capped length along
  // the bisector.
  vec2 miter = n1 + n2;
  float scale = 1.0f + dot(n1, n2);
  float miterLength = length(miter);
  vec2 bisector = miterLength > 0.0f ? miter / miterLength : n1;
  float reach = scale > 0.0f ? by * miterLength / scale : kMaxDilationMove;
  return here + bisector * min(reach, kMaxDilationMove);
}

CELLPROJ_FN void emitFrontFaces(ProjectionParams params, CellGeometry cell, CellFaces faces) {
  vec2 toPixels = vec2(1.0f) / params.pixelNdc;
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    ivec4 c = faces.corners[f];
    bool quad = c.w >= 0;
    vec2 p0 = projectToNdc(params, cell.points[c.x]) * toPixels;
    vec2 p1 = projectToNdc(params, cell.points[c.y]) * toPixels;
    vec2 p2 = projectToNdc(params, cell.points[c.z]) * toPixels;
    vec2 p3 = quad ? projectToNdc(params, cell.points[c.w]) * toPixels : p2;
    float orientation = faceOrientation(p0, p1, p2, p3, quad);
    setTriangleFace(faceCornerWord(c));
    vec2 d0 = dilatedCorner(quad ? p3 : p2, p0, p1, orientation, kFaceDilation);
    vec2 d1 = dilatedCorner(p0, p1, p2, orientation, kFaceDilation);
    vec2 d2 = dilatedCorner(p1, p2, quad ? p3 : p0, orientation, kFaceDilation);
    uint x = emitNdcVertex(d0 * params.pixelNdc);
    uint y = emitNdcVertex(d1 * params.pixelNdc);
    uint z = emitNdcVertex(d2 * params.pixelNdc);
    emitTriangle(x, y, z);
    if (quad) emitTriangle(x, z, emitNdcVertex(dilatedCorner(p2, p3, p0, orientation, kFaceDilation) * params.pixelNdc));
  }
}

CELLPROJ_SHARED_END

#ifdef __cplusplus
namespace cellproj::glsl {
// The twin's convenience: a cell's triangles (3 vertices each) and counts.
struct CellProjection {
  std::vector<ProjectedVertex> vertices;
  std::vector<uvec2> records;  // per triangle: the record index given, and the face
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
// The triangles `emit` sends to the sink, their records carrying `record`;
// counts: the emitter's (x triangles, y pieces), or (-1, -1) for one per
// triangle.
template <typename Emit>
CellProjection projectOnCpu(uint record, Emit emit) {
  OverlaySink sink;
  sink.record = record;
  overlaySink = &sink;
  const ivec2 counts = emit();
  overlaySink = nullptr;
  CellProjection result;
  result.vertices = triangleSoup(sink);
  result.records = sink.records;
  result.triangleCount = counts.x >= 0 ? counts.x : int(result.vertices.size() / 3);
  result.pieceCount = counts.y >= 0 ? counts.y : result.triangleCount;
  return result;
}
// record: the index the triangles carry.
inline CellProjection projectCellOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces, uint record = 0u) {
  return projectOnCpu(record, [&] { return overlayCell(params, cell, faces, true, 1 << 30); });
}
// A cell hexTripodCorner gives `corner` (the class path, project_hex.comp).
inline CellProjection projectHexTripodOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces, int corner,
                                            uint record = 0u) {
  return projectOnCpu(record, [&] { return overlayHexTripod(params, cell, faces, corner, true, 1 << 30); });
}
inline CellProjection projectHexLoneFaceOnCpu(ProjectionParams params, CellGeometry cell, uvec4 info, ivec2 lone,
                                              uint record = 0u) {
  return projectOnCpu(record, [&] { return overlayHexLoneFace(params, cell, info, lone, true); });
}
inline CellProjection projectFrontFacesOnCpu(ProjectionParams params, CellGeometry cell, CellFaces faces,
                                            uint record = 0u) {
  return projectOnCpu(record, [&] {
    emitFrontFaces(params, cell, faces);
    return ivec2(-1);
  });
}
inline CellProjection projectTetraOnCpu(ProjectionParams params, CellGeometry cell, uint frontMask, uint record = 0u) {
  return projectOnCpu(record, [&] {
    overlayTetra(params, cell, frontMask);
    return ivec2(-1);
  });
}
}  // namespace cellproj::glsl
#endif

#endif  // CELLPROJ_CELL_OVERLAY_H
