// Cell projection (DESIGN.md §2 step 4; the paper's §4 and Figure 1), in
// float, shared by the compute shader and its C++ twin (glsl_cpp.h).
//
// Construction: the faces of a convex cell split into front faces (the eye
// on their outer side; the CPU decides, robustly, and hands over the
// arrows) and back faces. The projection of every front face is clipped
// against the projection of every back face (convex polygons, 2-D
// Sutherland–Hodgman); each non-empty piece is a polygon on which the ray
// enters through one plane and leaves through one plane, so depth, scalar
// and thickness are exact at its vertices. They are found in screen space:
// across a planar face 1/z and s/z (perspective; z and s orthographic) are
// affine in ndc, so a piece vertex takes the affine combination of the face
// corners' values that gives its ndc (surfaceAttributes, faceAttributes).
// For a tetrahedron the pieces are exactly the Shirley–Tuchman triangles
// (class 1: three, class 2: four).
//
// Spaces: camera space has the eye at the origin, x right, y up, z along
// the view direction (depth, world units; camera-relative coordinates are
// made in double on the CPU before they become float). Screen space is
// normalised device coordinates: x right, y up, in [-1, 1] over the image.
// Perspective: ndc = (x / (z tanX), y / (z tanY)); orthographic:
// ndc = (x / halfX, y / halfY).
//
// Per piece vertex: ndc position, and the two surfaces the piece lies
// between, stored so that screen-linear (noperspective) interpolation is
// exact on planar surfaces: perspective (1/zf, sf/zf, 1/zb, sb/zb),
// orthographic (zf, sf, zb, sb). The compute stage colours the vertex from
// them; the raster pass keeps the depths (RasterVertex) and recovers the
// thickness l = (zb - zf) * |ray| per pixel, with |ray| = the length of the
// camera-space ray per unit depth (1 in orthographic).
#ifndef CELLPROJ_CELL_PROJECTION_H
#define CELLPROJ_CELL_PROJECTION_H

#include "frame_constants.h"
#include "glsl_cpp.h"
#include "transfer_table.h"

CELLPROJ_SHARED_BEGIN

// A piece vertex as the compute stage makes it (and the twin tests read).
struct ProjectedVertex {
  vec4 position;  // xy: ndc; z: 0; w: 1
  vec4 surfaces;  // see above
  vec4 color;     // rgb: colour (not premultiplied); a: opacity (average) or mean tau (pixel-exp, thick-exact)
};

// What the raster pass reads per vertex (std430, 32 bytes): the ndc
// position, the two depths the fragment stage needs for the thickness
// (perspective (1/zf, 1/zb), orthographic (zf, zb): screen-linear, so
// noperspective interpolation is exact on planar surfaces) and the colour.
// The per-pixel colour methods (colorPerPixel) read neither depths nor
// colour: their fragments walk the triangle's cell (cell_walk.h), and the
// colour's bits name the cell and face instead (perPixelVertexColor).
struct RasterVertex {
  vec4 geometry;  // xy: ndc; zw: depths as above
  vec4 color;     // as ProjectedVertex.color; the per-pixel methods' as below
};

// The colour of a per-pixel method's vertex: x holds the bits of its cell
// record's index, y those of its face (faceCornerWord, zoo_faces.h), z
// those of the cell's place in the drawn order (its walk_cells.comp
// entry's), which walk.vert reads back with floatBitsToUint. The bits are
// only moved, never computed on (a record index is a denormal float).
CELLPROJ_FN vec4 perPixelVertexColor(uint record, uint face, uint drawnIndex) {
  return vec4(uintBitsToFloat(record), uintBitsToFloat(face), uintBitsToFloat(drawnIndex), 0.0f);
}

CELLPROJ_FN RasterVertex rasterVertex(ProjectedVertex v) {
  RasterVertex r;
  r.geometry = vec4(v.position.x, v.position.y, v.surfaces.x, v.surfaces.z);
  r.color = v.color;
  return r;
}

struct ProjectionParams {
  float tanHalfX;  // perspective: tan of half the horizontal and vertical field of view
  float tanHalfY;
  float halfX;     // orthographic: half the view's width and height (world units)
  float halfY;
  int ortho;       // 1: orthographic
  vec2 pixelNdc;   // one pixel in ndc (2 / width, 2 / height)
};

// The projection of a frame, as the projection shaders, the fragment stage
// and the CPU twin all take it.
CELLPROJ_FN ProjectionParams frameProjection(FrameConstants constants) {
  ProjectionParams params;
  params.tanHalfX = constants.tanHalfX;
  params.tanHalfY = constants.tanHalfY;
  params.halfX = constants.halfX;
  params.halfY = constants.halfY;
  params.ortho = constants.ortho;
  params.pixelNdc = vec2(constants.ndcPerPixelX, constants.ndcPerPixelY);
  return params;
}

// Convex clipping of a quadrilateral by a quadrilateral gives at most 8
// vertices.
const int kMaxPolygon = 8;

struct Polygon2 {
  vec2 points[kMaxPolygon];
  int count;
};

CELLPROJ_FN vec2 projectToNdc(ProjectionParams params, vec3 camera) {
  if (params.ortho != 0) return vec2(camera.x / params.halfX, camera.y / params.halfY);
  return vec2(camera.x / (camera.z * params.tanHalfX), camera.y / (camera.z * params.tanHalfY));
}

// The camera-space ray of an ndc point: origin + z * direction reaches depth
// z (the tests' reference intersections).
CELLPROJ_FN vec3 rayOrigin(ProjectionParams params, vec2 ndc) {
  if (params.ortho != 0) return vec3(ndc.x * params.halfX, ndc.y * params.halfY, 0.0f);
  return vec3(0.0f);
}
CELLPROJ_FN vec3 rayDirection(ProjectionParams params, vec2 ndc) {
  if (params.ortho != 0) return vec3(0.0f, 0.0f, 1.0f);
  return vec3(ndc.x * params.tanHalfX, ndc.y * params.tanHalfY, 1.0f);
}

// (min x, min y, max x, max y) of the polygon's points.
CELLPROJ_FN vec4 polygonBox(Polygon2 polygon) {
  vec4 box = vec4(polygon.points[0], polygon.points[0]);
  for (int k = 1; k < kMaxPolygon; ++k) {
    if (k >= polygon.count) break;
    box = vec4(min(vec2(box.x, box.y), polygon.points[k]), max(vec2(box.z, box.w), polygon.points[k]));
  }
  return box;
}

CELLPROJ_FN float cross2(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }

// +1 where the face polygon (p0, p1, p2[, p3 if quad]) runs counter-
// clockwise, else -1 (zero area counts as +1).
CELLPROJ_FN float faceOrientation(vec2 p0, vec2 p1, vec2 p2, vec2 p3, bool quad) {
  float area = cross2(p1 - p0, p2 - p0) + (quad ? cross2(p2 - p0, p3 - p0) : 0.0f);
  return area >= 0.0f ? 1.0f : -1.0f;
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

// Per-pixel recovery of (zf, sf, zb, sb) and the thickness from the
// interpolated surfaces at `ndc`.
struct PixelSegment {
  float sFront;
  float sBack;
  float thickness;  // world units
};

// The thickness (world units) from the depth pair of RasterVertex.
CELLPROJ_FN float pixelThickness(ProjectionParams params, vec2 depths, vec2 ndc) {
  if (params.ortho != 0) return max(depths.y - depths.x, 0.0f);
  float rayLength = sqrt(1.0f + ndc.x * ndc.x * params.tanHalfX * params.tanHalfX +
                         ndc.y * ndc.y * params.tanHalfY * params.tanHalfY);
  return max(1.0f / depths.y - 1.0f / depths.x, 0.0f) * rayLength;
}

// A per-vertex method's pixel (average, pixel-exp, thick-exact; DESIGN.md
// §3), premultiplied for the blend "src + (1 - src.a) dst": depths and
// color are the interpolated RasterVertex attributes, ndc the pixel
// centre. Average interpolates the vertices' opacity; the others their
// mean tau, and take the exponential of tau times the pixel's thickness.
CELLPROJ_FN vec4 interpolatedColor(int method, ProjectionParams params, vec2 depths, vec4 color, vec2 ndc) {
  if (method == kColorAverage) return vec4(vec3(color) * color.w, color.w);
  float alpha = 1.0f - exp(-color.w * pixelThickness(params, depths, ndc));
  return vec4(vec3(color) * alpha, alpha);
}

CELLPROJ_FN PixelSegment pixelSegment(ProjectionParams params, vec4 surfaces, vec2 ndc) {
  PixelSegment segment;
  segment.thickness = pixelThickness(params, vec2(surfaces.x, surfaces.z), ndc);
  if (params.ortho != 0) {
    segment.sFront = surfaces.y;
    segment.sBack = surfaces.w;
  } else {
    segment.sFront = surfaces.y / surfaces.x;
    segment.sBack = surfaces.w / surfaces.z;
  }
  return segment;
}

// The screen-linear surface attributes of a camera-space point with scalar
// s: perspective (1/z, s/z), orthographic (z, s). Across a planar face, and
// along a segment, both are affine in ndc, so a point of a projected face
// or edge takes the same affine combination of its corners' attributes as
// of their ndc positions.
CELLPROJ_FN vec2 surfaceAttributes(ProjectionParams params, vec3 p, float s) {
  if (params.ortho != 0) return vec2(p.z, s);
  return vec2(1.0f / p.z, s / p.z);
}

// A piece vertex from its ndc and the front and back surface attributes
// there; the back surface is kept no nearer than the front (float rounding
// at profile vertices).
CELLPROJ_FN ProjectedVertex screenPieceVertex(ProjectionParams params, vec2 ndc, vec2 front, vec2 back) {
  ProjectedVertex v;
  v.position = vec4(ndc.x, ndc.y, 0.0f, 1.0f);
  float backDepth = params.ortho != 0 ? max(back.x, front.x) : min(back.x, front.x);
  v.surfaces = vec4(front.x, front.y, backDepth, back.y);
  v.color = vec4(0.0f);
  return v;
}

// Any convex zoo cell (DESIGN.md §2 step 4): up to 8 camera-space vertices
// and up to 12 face polygons. A face is a triangle, a quadrilateral taken
// whole (depth and scalar at a point from the half of its lowest-index
// diagonal under it, faceAttributes: the paper's §4), or one half of a
// quadrilateral the CPU split along that diagonal. corners[f] holds the
// local vertex indices (w = -1 for a triangle), front bit f of frontMask
// says the eye is on its outer side. The overlay itself is in
// cell_overlay.h.
const int kMaxCellFaces = 12;

struct CellFaces {
  ivec4 corners[kMaxCellFaces];
  int count;
  uint frontMask;
};

struct CellGeometry {
  vec3 points[8];
  float scalars[8];
};

// A cell's corners on the screen: ndc and surfaceAttributes, made once per
// cell (the overlay's every face polygon and piece vertex read them).
struct ScreenCell {
  vec2 ndc[8];
  vec2 attributes[8];
};

CELLPROJ_FN ScreenCell screenCell(ProjectionParams params, CellGeometry cell) {
  ScreenCell screen;
  for (int k = 0; k < 8; ++k) {
    // Unused corners are at the origin (CellGeometry); they stay at 0.
    bool used = params.ortho != 0 || cell.points[k].z != 0.0f;
    screen.ndc[k] = used ? projectToNdc(params, cell.points[k]) : vec2(0.0f);
    screen.attributes[k] = used ? surfaceAttributes(params, cell.points[k], cell.scalars[k]) : vec2(0.0f);
  }
  return screen;
}

CELLPROJ_FN Polygon2 facePolygon(ScreenCell screen, ivec4 corners) {
  Polygon2 polygon;
  for (int k = 0; k < kMaxPolygon; ++k) polygon.points[k] = vec2(0.0f);
  polygon.count = corners.w < 0 ? 3 : 4;
  polygon.points[0] = screen.ndc[corners.x];
  polygon.points[1] = screen.ndc[corners.y];
  polygon.points[2] = screen.ndc[corners.z];
  if (corners.w >= 0) polygon.points[3] = screen.ndc[corners.w];
  return polygon;
}

// The surface attributes of a face at `ndc`, from the triangle of the face
// that carries them there: the face itself for a triangle; for a
// quadrilateral taken whole (corners with its diagonal from x to z,
// decodeCellFaces), the half (x, y, z) or (x, z, w) on whose side of the
// projected diagonal the point lies. This is the paper's §4 approximation
// of a non-planar face (exact for a planar one), the same for both cells of
// the face. Within the carrier the attributes are affine in ndc.
CELLPROJ_FN vec2 faceAttributes(ScreenCell screen, ivec4 face, vec2 ndc) {
  vec2 a = screen.ndc[face.x];
  vec2 b = screen.ndc[face.y];
  vec2 c = screen.ndc[face.z];
  vec2 attributesB = screen.attributes[face.y];
  vec2 attributesC = screen.attributes[face.z];
  if (face.w >= 0) {
    vec2 ac = c - a;
    float sideOfB = ac.x * (b.y - a.y) - ac.y * (b.x - a.x);
    float sideOfPoint = ac.x * (ndc.y - a.y) - ac.y * (ndc.x - a.x);
    if (sideOfB * sideOfPoint < 0.0f) {
      // The half (x, z, w).
      b = c;
      attributesB = attributesC;
      c = screen.ndc[face.w];
      attributesC = screen.attributes[face.w];
    }
  }
  vec2 attributesA = screen.attributes[face.x];
  vec2 ab = b - a;
  vec2 ac = c - a;
  vec2 ap = ndc - a;
  float area = ab.x * ac.y - ab.y * ac.x;
  if (area == 0.0f) return (attributesA + attributesB + attributesC) / 3.0f;
  float wb = (ap.x * ac.y - ap.y * ac.x) / area;
  float wc = (ab.x * ap.y - ab.y * ap.x) / area;
  return attributesA + wb * (attributesB - attributesA) + wc * (attributesC - attributesA);
}

CELLPROJ_FN ProjectedVertex genericPieceVertex(ScreenCell screen, ProjectionParams params, vec2 ndc, ivec4 frontFace,
                                               ivec4 backFace) {
  return screenPieceVertex(params, ndc, faceAttributes(screen, frontFace, ndc), faceAttributes(screen, backFace, ndc));
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_CELL_PROJECTION_H
