// Cell projection (DESIGN.md §2 step 4; the paper's §4 and Figure 1), in
// float, shared by the compute shader and its C++ twin (glsl_cpp.h).
//
// Construction: the faces of a convex cell split into front faces (the eye
// on their outer side; the CPU decides, robustly, and hands over the
// arrows) and back faces. The projection of every front face is clipped
// against the projection of every back face (convex polygons, 2-D
// Sutherland–Hodgman); each non-empty piece is a polygon on which the ray
// enters through one plane and leaves through one plane, so depth, scalar
// and thickness are exact at its vertices. For a tetrahedron the pieces are
// exactly the Shirley–Tuchman triangles (class 1: three, class 2: four).
//
// Spaces: camera space has the eye at the origin, x right, y up, z along
// the view direction (depth, world units; camera-relative coordinates are
// made in double on the CPU before they become float). Screen space is
// normalised device coordinates: x right, y up, in [-1, 1] over the image.
// Perspective: ndc = (x / (z tanX), y / (z tanY)); orthographic:
// ndc = (x / halfX, y / halfY).
//
// Per output vertex: ndc position, and the two surfaces the piece lies
// between, stored so that screen-linear (noperspective) interpolation is
// exact on planar surfaces: perspective (1/zf, sf/zf, 1/zb, sb/zb),
// orthographic (zf, sf, zb, sb). The fragment stage recovers zf, zb, sf, sb
// per pixel and the thickness l = (zb - zf) * |ray| with |ray| = the length of
// the camera-space ray per unit depth (1 in orthographic).
#ifndef CELLPROJ_CELL_PROJECTION_H
#define CELLPROJ_CELL_PROJECTION_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// std430 layout (a buffer of them is the raster pass's input): 48 bytes.
struct ProjectedVertex {
  vec4 position;  // xy: ndc; z: 0; w: 1
  vec4 surfaces;  // see above
  vec4 color;     // rgb: colour (not premultiplied); a: opacity (average) or mean tau (pixel-exp, thick-exact)
};

struct ProjectionParams {
  float tanHalfX;  // perspective: tan of half the horizontal and vertical field of view
  float tanHalfY;
  float halfX;     // orthographic: half the view's width and height (world units)
  float halfY;
  int ortho;       // 1: orthographic
};

const int kMaxPolygon = 10;

struct Polygon2 {
  vec2 points[kMaxPolygon];
  int count;
};

CELLPROJ_FN vec2 projectToNdc(ProjectionParams params, vec3 camera) {
  if (params.ortho != 0) return vec2(camera.x / params.halfX, camera.y / params.halfY);
  return vec2(camera.x / (camera.z * params.tanHalfX), camera.y / (camera.z * params.tanHalfY));
}

// The camera-space ray of an ndc point: origin + z * direction reaches depth z.
CELLPROJ_FN vec3 rayOrigin(ProjectionParams params, vec2 ndc) {
  if (params.ortho != 0) return vec3(ndc.x * params.halfX, ndc.y * params.halfY, 0.0f);
  return vec3(0.0f);
}
CELLPROJ_FN vec3 rayDirection(ProjectionParams params, vec2 ndc) {
  if (params.ortho != 0) return vec3(0.0f, 0.0f, 1.0f);
  return vec3(ndc.x * params.tanHalfX, ndc.y * params.tanHalfY, 1.0f);
}

// Depth at which the ray of `ndc` meets the plane through a with normal n.
CELLPROJ_FN float planeDepth(ProjectionParams params, vec3 a, vec3 n, vec2 ndc) {
  vec3 origin = rayOrigin(params, ndc);
  vec3 dir = rayDirection(params, ndc);
  float denominator = dot(n, dir);
  if (abs(denominator) < 1e-30f) return 0.0f;
  return dot(n, a - origin) / denominator;
}

// The scalar at point p of the plane of triangle (a, b, c), linear in the
// plane (barycentric by areas against the normal n = (b - a) x (c - a)).
CELLPROJ_FN float triangleScalar(vec3 a, vec3 b, vec3 c, float sa, float sb, float sc, vec3 p) {
  vec3 n = cross(b - a, c - a);
  float area = dot(n, n);
  if (area <= 0.0f) return (sa + sb + sc) / 3.0f;
  float wb = dot(cross(p - a, c - a), n) / area;
  float wc = dot(cross(b - a, p - a), n) / area;
  return sa + wb * (sb - sa) + wc * (sc - sa);
}

CELLPROJ_FN float signedArea2(Polygon2 polygon) {
  float area = 0.0f;
  for (int k = 0; k < kMaxPolygon; ++k) {
    if (k >= polygon.count) break;
    vec2 p = polygon.points[k];
    vec2 q = polygon.points[(k + 1) % polygon.count];
    area += p.x * q.y - p.y * q.x;
  }
  return area;
}

// subject clipped by the half-plane left of the directed edge a->b (right
// of it when orientation < 0): one Sutherland–Hodgman step.
CELLPROJ_FN Polygon2 clipByEdge(Polygon2 subject, vec2 a, vec2 b, float orientation) {
  Polygon2 result;
  result.count = 0;
  for (int k = 0; k < kMaxPolygon; ++k) result.points[k] = vec2(0.0f);
  if (subject.count == 0) return result;
  vec2 edge = b - a;
  for (int k = 0; k < kMaxPolygon; ++k) {
    if (k >= subject.count) break;
    vec2 p = subject.points[k];
    vec2 q = subject.points[(k + 1) % subject.count];
    float dp = orientation * (edge.x * (p.y - a.y) - edge.y * (p.x - a.x));
    float dq = orientation * (edge.x * (q.y - a.y) - edge.y * (q.x - a.x));
    if (dp >= 0.0f && result.count < kMaxPolygon) {
      result.points[result.count] = p;
      result.count += 1;
    }
    if ((dp >= 0.0f) != (dq >= 0.0f) && result.count < kMaxPolygon) {
      float t = dp / (dp - dq);
      result.points[result.count] = p + t * (q - p);
      result.count += 1;
    }
  }
  return result;
}

// Clipping a vertex that lies on a clip edge (shared cell vertices always
// do) can add a copy of it a rounding error away: such copies would become
// slivers, so consecutive points closer than kMergeNdc are merged.
const float kMergeNdc = 1e-6f;

CELLPROJ_FN Polygon2 mergeClosePoints(Polygon2 polygon) {
  Polygon2 result;
  result.count = 0;
  for (int k = 0; k < kMaxPolygon; ++k) result.points[k] = vec2(0.0f);
  for (int k = 0; k < kMaxPolygon; ++k) {
    if (k >= polygon.count) break;
    vec2 p = polygon.points[k];
    if (result.count > 0) {
      vec2 d = p - result.points[result.count - 1];
      if (abs(d.x) <= kMergeNdc && abs(d.y) <= kMergeNdc) continue;
    }
    result.points[result.count] = p;
    result.count += 1;
  }
  while (result.count > 1) {
    vec2 d = result.points[result.count - 1] - result.points[0];
    if (abs(d.x) > kMergeNdc || abs(d.y) > kMergeNdc) break;
    result.count -= 1;
  }
  return result;
}

// subject ∩ clip, both convex; clip's orientation is taken from its area.
CELLPROJ_FN Polygon2 clipConvex(Polygon2 subject, Polygon2 clip) {
  float orientation = signedArea2(clip) >= 0.0f ? 1.0f : -1.0f;
  Polygon2 result = subject;
  for (int k = 0; k < kMaxPolygon; ++k) {
    if (k >= clip.count) break;
    result = clipByEdge(result, clip.points[k], clip.points[(k + 1) % clip.count], orientation);
  }
  return mergeClosePoints(result);
}

// One vertex of a piece between a front triangle (fa, fb, fc; scalars fs)
// and a back triangle (ba, bb, bc; scalars bs), camera space.
CELLPROJ_FN ProjectedVertex pieceVertex(ProjectionParams params, vec2 ndc, vec3 fa, vec3 fb, vec3 fc, vec3 fs,
                                        vec3 ba, vec3 bb, vec3 bc, vec3 bs) {
  vec3 frontNormal = cross(fb - fa, fc - fa);
  vec3 backNormal = cross(bb - ba, bc - ba);
  float zf = planeDepth(params, fa, frontNormal, ndc);
  float zb = planeDepth(params, ba, backNormal, ndc);
  zb = max(zb, zf);  // float rounding at profile vertices
  vec3 origin = rayOrigin(params, ndc);
  vec3 dir = rayDirection(params, ndc);
  float sf = triangleScalar(fa, fb, fc, fs.x, fs.y, fs.z, origin + zf * dir);
  float sb = triangleScalar(ba, bb, bc, bs.x, bs.y, bs.z, origin + zb * dir);
  ProjectedVertex v;
  v.position = vec4(ndc.x, ndc.y, 0.0f, 1.0f);
  if (params.ortho != 0) {
    v.surfaces = vec4(zf, sf, zb, sb);
  } else {
    v.surfaces = vec4(1.0f / zf, sf / zf, 1.0f / zb, sb / zb);
  }
  v.color = vec4(0.0f);
  return v;
}

// Per-pixel recovery of (zf, sf, zb, sb) and the thickness from the
// interpolated surfaces at `ndc`.
struct PixelSegment {
  float sFront;
  float sBack;
  float thickness;  // world units
};

CELLPROJ_FN PixelSegment pixelSegment(ProjectionParams params, vec4 surfaces, vec2 ndc) {
  PixelSegment segment;
  if (params.ortho != 0) {
    segment.sFront = surfaces.y;
    segment.sBack = surfaces.w;
    segment.thickness = max(surfaces.z - surfaces.x, 0.0f);
    return segment;
  }
  float zf = 1.0f / surfaces.x;
  float zb = 1.0f / surfaces.z;
  segment.sFront = surfaces.y * zf;
  segment.sBack = surfaces.w * zb;
  float rayLength = sqrt(1.0f + ndc.x * ndc.x * params.tanHalfX * params.tanHalfX +
                         ndc.y * ndc.y * params.tanHalfY * params.tanHalfY);
  segment.thickness = max(zb - zf, 0.0f) * rayLength;
  return segment;
}

// The pieces of one tetrahedron as triangles. p: camera-space vertices in
// VTK order; s: their scalars; frontMask bit f: the eye is on the outer side
// of local face f (faces as VTK orders them, outward: {0,1,3}, {1,2,3},
// {2,0,3}, {0,2,1}). Pieces are fanned from their first vertex.
const int kMaxTetraTriangles = 16;

struct CellTriangles {
  ProjectedVertex vertices[3 * kMaxTetraTriangles];
  int triangleCount;
};

CELLPROJ_FN ivec3 tetraFace(int face) {
  if (face == 0) return ivec3(0, 1, 3);
  if (face == 1) return ivec3(1, 2, 3);
  if (face == 2) return ivec3(2, 0, 3);
  return ivec3(0, 2, 1);
}

CELLPROJ_FN CellTriangles projectTetra(ProjectionParams params, vec3 p0, vec3 p1, vec3 p2, vec3 p3, vec4 s,
                                       uint frontMask) {
  vec3 p[4];
  p[0] = p0;
  p[1] = p1;
  p[2] = p2;
  p[3] = p3;
  vec2 ndc[4];
  for (int k = 0; k < 4; ++k) ndc[k] = projectToNdc(params, p[k]);
  CellTriangles result;
  result.triangleCount = 0;
  for (int f = 0; f < 4; ++f) {
    if (((frontMask >> uint(f)) & 1u) == 0u) continue;
    ivec3 fi = tetraFace(f);
    Polygon2 front;
    front.count = 3;
    for (int k = 0; k < kMaxPolygon; ++k) front.points[k] = vec2(0.0f);
    front.points[0] = ndc[fi.x];
    front.points[1] = ndc[fi.y];
    front.points[2] = ndc[fi.z];
    for (int b = 0; b < 4; ++b) {
      if (((frontMask >> uint(b)) & 1u) != 0u) continue;
      ivec3 bi = tetraFace(b);
      Polygon2 back;
      back.count = 3;
      for (int k = 0; k < kMaxPolygon; ++k) back.points[k] = vec2(0.0f);
      back.points[0] = ndc[bi.x];
      back.points[1] = ndc[bi.y];
      back.points[2] = ndc[bi.z];
      Polygon2 piece = clipConvex(front, back);
      if (piece.count < 3 || abs(signedArea2(piece)) <= 1e-12f) continue;
      vec3 fs = vec3(s[fi.x], s[fi.y], s[fi.z]);
      vec3 bs = vec3(s[bi.x], s[bi.y], s[bi.z]);
      ProjectedVertex first = pieceVertex(params, piece.points[0], p[fi.x], p[fi.y], p[fi.z], fs, p[bi.x], p[bi.y],
                                          p[bi.z], bs);
      ProjectedVertex previous = pieceVertex(params, piece.points[1], p[fi.x], p[fi.y], p[fi.z], fs, p[bi.x],
                                             p[bi.y], p[bi.z], bs);
      for (int k = 2; k < kMaxPolygon; ++k) {
        if (k >= piece.count || result.triangleCount >= kMaxTetraTriangles) break;
        ProjectedVertex current = pieceVertex(params, piece.points[k], p[fi.x], p[fi.y], p[fi.z], fs, p[bi.x],
                                              p[bi.y], p[bi.z], bs);
        int base = 3 * result.triangleCount;
        result.vertices[base] = first;
        result.vertices[base + 1] = previous;
        result.vertices[base + 2] = current;
        result.triangleCount += 1;
        previous = current;
      }
    }
  }
  return result;
}

// Any convex zoo cell (DESIGN.md §2 step 4): up to 8 camera-space vertices
// and up to 12 face polygons. A face is a triangle, a quadrilateral taken
// whole (planar within tolerance: its plane through its first three
// vertices gives depth and scalar), or one half of a quadrilateral the CPU
// split along its lowest-index diagonal. faceCorners[f] holds the local
// vertex indices (w = -1 for a triangle), front bit f of frontMask says
// the eye is on its outer side. Pieces are fanned from their first vertex
// into at most kMaxCellTriangles triangles.
const int kMaxCellFaces = 12;
const int kMaxCellTriangles = 24;

struct CellFaces {
  ivec4 corners[kMaxCellFaces];
  int count;
  uint frontMask;
};

struct CellGeometry {
  vec3 points[8];
  float scalars[8];
};

struct GenericCellTriangles {
  ProjectedVertex vertices[3 * kMaxCellTriangles];
  int triangleCount;
  int pieceCount;  // polygons of the overlay (the paper's Figure 1 has 7 for a hexahedron)
  int overflow;    // 1 when pieces needed more triangles than kMaxCellTriangles
};

CELLPROJ_FN Polygon2 facePolygon(CellGeometry cell, ProjectionParams params, ivec4 corners) {
  Polygon2 polygon;
  for (int k = 0; k < kMaxPolygon; ++k) polygon.points[k] = vec2(0.0f);
  polygon.count = corners.w < 0 ? 3 : 4;
  polygon.points[0] = projectToNdc(params, cell.points[corners.x]);
  polygon.points[1] = projectToNdc(params, cell.points[corners.y]);
  polygon.points[2] = projectToNdc(params, cell.points[corners.z]);
  if (corners.w >= 0) polygon.points[3] = projectToNdc(params, cell.points[corners.w]);
  return polygon;
}

CELLPROJ_FN ProjectedVertex genericPieceVertex(CellGeometry cell, ProjectionParams params, vec2 ndc, ivec4 front,
                                               ivec4 back) {
  return pieceVertex(params, ndc, cell.points[front.x], cell.points[front.y], cell.points[front.z],
                     vec3(cell.scalars[front.x], cell.scalars[front.y], cell.scalars[front.z]), cell.points[back.x],
                     cell.points[back.y], cell.points[back.z],
                     vec3(cell.scalars[back.x], cell.scalars[back.y], cell.scalars[back.z]));
}

CELLPROJ_FN GenericCellTriangles projectCell(ProjectionParams params, CellGeometry cell, CellFaces faces) {
  GenericCellTriangles result;
  result.triangleCount = 0;
  result.pieceCount = 0;
  result.overflow = 0;
  for (int f = 0; f < kMaxCellFaces; ++f) {
    if (f >= faces.count) break;
    if (((faces.frontMask >> uint(f)) & 1u) == 0u) continue;
    Polygon2 front = facePolygon(cell, params, faces.corners[f]);
    for (int b = 0; b < kMaxCellFaces; ++b) {
      if (b >= faces.count) break;
      if (((faces.frontMask >> uint(b)) & 1u) != 0u) continue;
      Polygon2 piece = clipConvex(front, facePolygon(cell, params, faces.corners[b]));
      if (piece.count < 3 || abs(signedArea2(piece)) <= 1e-12f) continue;
      result.pieceCount += 1;
      ProjectedVertex first = genericPieceVertex(cell, params, piece.points[0], faces.corners[f], faces.corners[b]);
      ProjectedVertex previous = genericPieceVertex(cell, params, piece.points[1], faces.corners[f], faces.corners[b]);
      for (int k = 2; k < kMaxPolygon; ++k) {
        if (k >= piece.count) break;
        if (result.triangleCount >= kMaxCellTriangles) {
          result.overflow = 1;
          break;
        }
        ProjectedVertex current = genericPieceVertex(cell, params, piece.points[k], faces.corners[f], faces.corners[b]);
        int base = 3 * result.triangleCount;
        result.vertices[base] = first;
        result.vertices[base + 1] = previous;
        result.vertices[base + 2] = current;
        result.triangleCount += 1;
        previous = current;
      }
    }
  }
  return result;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_CELL_PROJECTION_H
