// What the per-pixel colour methods' walk (cell_walk.h) knows of a
// triangle's cell (WalkInputs), gathered once per vertex (walk_gather.h,
// blend.vert) and handed to the fragments as flat attributes; shared with
// the CPU twin, with the zoo's split table that walk_gather.h reads. C++:
// the accessors walk_gather.h reads through (walkRecord, walkPoint,
// splitWord) read the thread-local currentCellWalk, set by CellWalkScope.
#ifndef CELLPROJ_WALK_INPUTS_H
#define CELLPROJ_WALK_INPUTS_H

#include "cell_projection.h"
#include "glsl_cpp.h"
#include "zoo_faces.h"

#ifdef __cplusplus
#include <span>
#include <stdexcept>
namespace cellproj::glsl {
struct CellWalkSource {
  std::span<const vec4> points;
  std::span<const CellRecord> records;
  std::span<const uint> splitWords;
};
inline thread_local const CellWalkSource* currentCellWalk = nullptr;
inline const CellWalkSource& cellWalkSource() {
  if (!currentCellWalk) throw std::logic_error("walk_inputs.h: a per-pixel walk without its CellWalkScope");
  return *currentCellWalk;
}
inline CellRecord walkRecord(uint record) { return cellWalkSource().records[record]; }
inline vec4 walkPoint(uint index) { return cellWalkSource().points[index]; }
inline uint splitWord(uint index) { return cellWalkSource().splitWords[index]; }
struct CellWalkScope {
  explicit CellWalkScope(const CellWalkSource& source) : previous(currentCellWalk) { currentCellWalk = &source; }
  ~CellWalkScope() { currentCellWalk = previous; }
  CellWalkScope(const CellWalkScope&) = delete;
  CellWalkScope& operator=(const CellWalkScope&) = delete;
  const CellWalkSource* previous;
};
}  // namespace cellproj::glsl
#endif

CELLPROJ_SHARED_BEGIN

// The split table as words: entry e (splitEntry) is 8 words, the
// tetrahedron count, then per tetrahedron its 4 local vertices, one byte
// each (lowest byte first), then one unused word. Pyramids' entries come
// first (mask 0-1), then wedges' (0-7), then hexahedra's (0-63).
const int kSplitEntryWords = 8;
const int kSplitEntries = 2 + 8 + 64;

// A tetrahedron record's one tetrahedron: its local vertices 0-3.
const uint kWholeTetra = 0x03020100u;

CELLPROJ_FN uint splitEntry(uint vertexCount, uint mask) {
  if (vertexCount == 5u) return mask;
  if (vertexCount == 6u) return 2u + mask;
  return 10u + mask;
}

// The diagonal mask (engine/mesh/zoo.h, bit q for the q-th quadrilateral)
// from a record's per-face diagonal bits (CellRecord info.z).
CELLPROJ_FN uint recordDiagonalMask(uvec4 info) {
  uint mask = 0u;
  uint quad = 0u;
  int faceCount = zooFaceCount(info.x);
  for (int f = 0; f < 6; ++f) {
    if (f >= faceCount) break;
    if (zooFace(info.x, f).w < 0) continue;
    mask |= ((info.z >> uint(f)) & 1u) << quad;
    quad += 1u;
  }
  return mask;
}

// A cell's camera-space points (w: scalar), gathered once per vertex: in
// named fields picked by a select chain, not an indexed array (which
// lavapipe keeps in memory).
struct CellPoints {
  vec4 q0, q1, q2, q3, q4, q5, q6, q7;
};

CELLPROJ_FN vec4 cellPoint(CellPoints c, uint local) {
  vec4 low = local < 2u ? (local == 0u ? c.q0 : c.q1) : (local == 2u ? c.q2 : c.q3);
  vec4 high = local < 6u ? (local == 4u ? c.q4 : c.q5) : (local == 6u ? c.q6 : c.q7);
  return local < 4u ? low : high;
}

// The cell's local vertex's ndc (its camera-space point projected as the
// projection shaders project it, bit for bit).
CELLPROJ_FN vec2 cornerNdc(ProjectionParams params, CellPoints points, uint local) {
  return projectToNdc(params, vec3(cellPoint(points, local)));
}

// Vertex pl's barycentric gradient, (a, b, c) the face opposite it; 0
// where the tetrahedron is flat.
CELLPROJ_FN vec3 barycentricGradient(vec3 pl, vec3 a, vec3 b, vec3 c) {
  vec3 n = cross(b - a, c - a);
  float h = dot(n, pl - a);
  return h == 0.0f ? vec3(0.0f) : n / h;
}

// Where a cell's tetrahedra are seen from (RayReference): a point of the
// cell on the pixel ray of ndc (x, y), at ray parameter t (camera-space
// depth), and w = 1 / t for a perspective camera, 0 for an orthographic
// one. A fragment at ndc (x + x', y + y') takes the ray parameter as t + t'.
// Its coordinates then come from short vectors: relative to a far eye, a
// needle's coordinates are large numbers that cancel (measured on the
// default shell: a crossing 1e-2 off).
CELLPROJ_FN vec4 rayReference(ProjectionParams params, vec3 point) {
  vec2 ndc = projectToNdc(params, point);
  return vec4(ndc, point.z, params.ortho != 0 || !(point.z > 0.0f) ? 0.0f : 1.0f / point.z);
}

// The camera-space point of a RayReference.
CELLPROJ_FN vec3 referencePoint(ProjectionParams params, vec4 reference) {
  if (params.ortho != 0) return vec3(reference.x * params.halfX, reference.y * params.halfY, reference.z);
  return vec3(reference.z * reference.x * params.tanHalfX, reference.z * reference.y * params.tanHalfY, reference.z);
}

// A tetrahedron seen along the pixel rays of one camera, from a
// RayReference: at ndc offset (x', y') and ray parameter offset t', its
// barycentric coordinates l = 0..2 are lambda_l = at + t' * slope, with q
// = c.x * x' + c.y * y' for c = lambda_l's vec4, at = c.w + q and slope =
// c.z + q * reference.w (c.w: lambda_l at the reference point; c.z: its
// slope along the reference ray). lambda_3 = 1 - the other three. scalars:
// (s0 - s3, s1 - s3, s2 - s3, s3), so that the scalar is the barycentric
// combination of the corners'. A flat tetrahedron has lambda_0 = -1
// everywhere (no ray inside).
//
// Why: every pixel of a cell shares these; made once per vertex
// (rayTetra), a fragment evaluates a tetrahedron's span with a few
// multiply-adds and four divisions, where computing its planes took five
// times that (box_linear with whole cells, pixel-exact: the walk's
// geometry was 60 % of the fragment stage's time).
struct RayTetra {
  vec4 lambda0, lambda1, lambda2;
  vec4 scalars;
};

CELLPROJ_FN RayTetra emptyRayTetra() {
  RayTetra tet;
  tet.lambda0 = vec4(0.0f, 0.0f, 0.0f, -1.0f);
  tet.lambda1 = vec4(0.0f);
  tet.lambda2 = vec4(0.0f);
  tet.scalars = vec4(0.0f);
  return tet;
}

// The tetrahedron q0..q3 (camera space, w: scalar) for the frame's camera,
// from `reference` (rayReference). The coordinate left out (made from the
// others in the fragment) is that of the largest gradient, so that its sum
// loses no more than its own rounding.
CELLPROJ_FN RayTetra rayTetra(ProjectionParams params, vec4 reference, vec4 q0, vec4 q1, vec4 q2, vec4 q3) {
  vec3 p0 = vec3(q0), p1 = vec3(q1), p2 = vec3(q2), p3 = vec3(q3);
  vec3 g[4];
  g[0] = barycentricGradient(p0, p1, p2, p3);
  g[1] = barycentricGradient(p1, p0, p2, p3);
  g[2] = barycentricGradient(p2, p0, p1, p3);
  g[3] = barycentricGradient(p3, p0, p1, p2);
  // A gradient is 0 only where its vertex's height is (a flat tetrahedron).
  vec3 zero = vec3(0.0f);
  if (g[0] == zero || g[1] == zero || g[2] == zero || g[3] == zero) return emptyRayTetra();
  bool ortho = params.ortho != 0;
  // One ndc unit moves the ray's point at the reference depth by scale.
  vec2 scale = ortho ? vec2(params.halfX, params.halfY)
                     : vec2(params.tanHalfX, params.tanHalfY) * reference.z;
  vec3 at = referencePoint(params, reference);
  // The reference ray's direction per unit of t.
  vec3 direction = ortho ? vec3(0.0f, 0.0f, 1.0f)
                         : vec3(reference.x * params.tanHalfX, reference.y * params.tanHalfY, 1.0f);
  vec4 lambda[4];
  float scalar[4];
  int steepest = 0;
  for (int l = 0; l < 4; ++l) {
    lambda[l] = vec4(g[l].x * scale.x, g[l].y * scale.y, dot(g[l], direction),
                     dot(g[l], at - p0) + (l == 0 ? 1.0f : 0.0f));
    if (dot(g[l], g[l]) > dot(g[steepest], g[steepest])) steepest = l;
  }
  scalar[0] = q0.w;
  scalar[1] = q1.w;
  scalar[2] = q2.w;
  scalar[3] = q3.w;
  vec4 swapLambda = lambda[steepest];
  lambda[steepest] = lambda[3];
  lambda[3] = swapLambda;
  float swapScalar = scalar[steepest];
  scalar[steepest] = scalar[3];
  scalar[3] = swapScalar;
  RayTetra tet;
  tet.lambda0 = lambda[0];
  tet.lambda1 = lambda[1];
  tet.lambda2 = lambda[2];
  tet.scalars = vec4(scalar[0] - scalar[3], scalar[1] - scalar[3], scalar[2] - scalar[3], scalar[3]);
  return tet;
}

// The ray's interval inside the half-spaces seen so far: [tIn, tOut],
// empty where a coordinate is negative along the whole ray.
struct RayClip {
  float tIn;
  float tOut;
  bool empty;
};

// The clip by lambda = at + t * slope >= 0.
CELLPROJ_FN RayClip clipByLambda(RayClip clip, float at, float slope) {
  RayClip c = clip;
  if (slope > 0.0f) c.tIn = max(c.tIn, -at / slope);
  if (slope < 0.0f) c.tOut = min(c.tOut, -at / slope);
  if (slope == 0.0f && at < 0.0f) c.empty = true;
  return c;
}

// (at, slope) of a lambda's vec4 (RayTetra) at the fragment's ndc offset
// from the reference; perspective: the reference's 1 / t.
CELLPROJ_FN vec2 lambdaAlongRay(vec4 c, vec2 offset, float perspective) {
  float q = c.x * offset.x + c.y * offset.y;
  return vec2(c.w + q, c.z + q * perspective);
}

// The scalar where the coordinates are lambda0..2 (each clamped to [0, 1],
// the result to the corners' range, against a nearly flat tetrahedron's
// rounding).
CELLPROJ_FN float scalarAt(vec4 scalars, vec3 lambda) {
  vec3 l = clamp(lambda, vec3(0.0f), vec3(1.0f));
  float s = scalars.w + dot(vec3(scalars), l);
  float low = scalars.w + min(min(0.0f, scalars.x), min(scalars.y, scalars.z));
  float high = scalars.w + max(max(0.0f, scalars.x), max(scalars.y, scalars.z));
  return clamp(s, low, high);
}

// The tetrahedron's span of the pixel's ray: (tIn, sIn, tOut, sOut), t
// relative to the reference's (so that a thickness is a difference of
// short numbers), from the ray's start on (t >= 0), empty (0) where tIn
// >= tOut.
CELLPROJ_FN vec4 rayTetraSpan(RayTetra tet, vec4 reference, vec2 ndc) {
  vec2 offset = ndc - vec2(reference);
  vec2 l0 = lambdaAlongRay(tet.lambda0, offset, reference.w);
  vec2 l1 = lambdaAlongRay(tet.lambda1, offset, reference.w);
  vec2 l2 = lambdaAlongRay(tet.lambda2, offset, reference.w);
  vec2 l3 = vec2(1.0f, 0.0f) - l0 - l1 - l2;
  RayClip clip;
  clip.tIn = -reference.z;
  clip.tOut = 3.0e38f;
  clip.empty = false;
  clip = clipByLambda(clip, l0.x, l0.y);
  clip = clipByLambda(clip, l1.x, l1.y);
  clip = clipByLambda(clip, l2.x, l2.y);
  clip = clipByLambda(clip, l3.x, l3.y);
  if (clip.empty || !(clip.tIn < clip.tOut)) return vec4(0.0f);
  vec3 at = vec3(l0.x, l1.x, l2.x);
  vec3 slope = vec3(l0.y, l1.y, l2.y);
  float sIn = scalarAt(tet.scalars, at + clip.tIn * slope);
  float sOut = scalarAt(tet.scalars, at + clip.tOut * slope);
  return vec4(clip.tIn, sIn, clip.tOut, sOut);
}

// What a per-pixel fragment knows of its cell: its tetrahedra (the cell
// itself, or the zoo split's, in split-table order; tetraCount of them,
// the rest empty) as RayTetras, and the face its triangle lies in
// (faceCornerWord; kNoFace: the whole cell) with that face's projected
// corners (ndc: p0 p1 in corners01, p2 p3 in corners23, p3 = p0 for a
// triangle) and orientation, and the point they are seen from
// (rayReference: the cell's corner 0). The vertex stage gathers it (walkInputs) and
// hands it on as flat attributes, so that a fragment reads no buffer for
// it and projects nothing (lavapipe makes a buffer read one load per lane:
// measured on the default shell, tets, raster 380 -> 340 ms). Named
// fields, not an array (which lavapipe keeps in memory).
struct WalkInputs {
  uint face;
  uint tetraCount;
  float orientation;
  vec4 corners01;
  vec4 corners23;
  vec4 reference;
  RayTetra t0, t1, t2, t3, t4, t5;
};

// What the methods that do not walk pass: no cell, the whole of it.
CELLPROJ_FN WalkInputs noWalkInputs() {
  WalkInputs inputs;
  inputs.face = kNoFace;
  inputs.tetraCount = 0u;
  inputs.orientation = 0.0f;
  inputs.corners01 = vec4(0.0f);
  inputs.corners23 = vec4(0.0f);
  inputs.reference = vec4(0.0f);
  RayTetra empty = emptyRayTetra();
  inputs.t0 = empty;
  inputs.t1 = empty;
  inputs.t2 = empty;
  inputs.t3 = empty;
  inputs.t4 = empty;
  inputs.t5 = empty;
  return inputs;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_WALK_INPUTS_H
