// The view state of DESIGN.md §2 step 1, per frame: the arrow of every
// planar (sub)face (which side of its plane the eye is on), the problem
// faces and the problem cells.
//
// Faces are the mesh's distinct faces (engine/mesh/topology.h). A
// triangle is one plane; a quadrilateral is two, the halves of its
// lowest-index diagonal (zoo.h diagonalMask, the split table's choice), so
// the arrows of a whole cell and of its tetrahedra agree where they share a
// triangle. Arrows are exact for the double coordinates: a static filter
// (Shewchuk's orient3d error bound, with the face's edge vectors and cross
// product made once) decides almost all of them, engine/geom's exact
// predicates the rest. "On the plane" is an answer of its own.
//
// A quadrilateral whose halves' arrows differ is a problem face; its fold
// is reflex for exactly one of its cells (decided once, exactly), for which
// a ray can cross the cell in two pieces: through both halves, so only
// where their projections overlap (a sliver along the fold). That cell is a
// problem cell when the sliver holds a pixel centre of the camera's image
// (cameraRay's samples): the picture can only show the double crossing
// there. Cells reflex at one of their own edges (engine/geom) are marked
// always-subdivide.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/thread_pool.h"
#include "engine/geom/geom.h"
#include "engine/mesh/mesh.h"
#include "engine/mesh/topology.h"

namespace cellproj {

// The arrow of one oriented plane, exact (filtered). The plane is the one
// through a, b, c with right-hand normal (b - a) x (c - a), made once.
class FilteredPlane {
 public:
  FilteredPlane() = default;
  FilteredPlane(const Vec3& a, const Vec3& b, const Vec3& c);
  // Positive: the eye is on the side the normal points to.
  // slack, when given: how far the eye may move (any direction, world
  // units) before the answer can change; 0 when the filter did not decide.
  Side sideOfEye(const Vec3& eye, const Vec3& b, const Vec3& c, bool* exact, double* slack = nullptr) const;
  // Orthographic: the eye at infinity along -viewDirection.
  Side sideOfViewDirection(const Vec3& viewDirection, const Vec3& b, const Vec3& c, bool* exact) const;
  const Vec3& anchor() const { return a_; }

 private:
  Vec3 a_{0.0}, normal_{0.0}, permanent_{0.0};
};

struct ViewStats {
  uint64_t planes = 0;          // planes whose arrows this frame has (decided or kept)
  uint64_t planesKept = 0;      // of them, kept from an earlier frame (the eye cannot have crossed them)
  uint64_t exactFallbacks = 0;  // of them, by exact arithmetic (the filter could not)
  uint64_t onPlane = 0;         // the eye on the plane
  uint64_t problemFaces = 0;    // quadrilaterals whose halves' arrows differ
  uint64_t foldsSeenFromBothSides = 0;  // reflex folds whose halves' arrows differ (tested for pixels)
  uint64_t problemCells = 0;    // cells with such a fold whose sliver holds a pixel centre
  uint64_t foldConflictCells = 0;  // cells with such a fold (foldConflicts)
  uint64_t alwaysSubdivided = 0;  // cells reflex at one of their own edges

  void add(const ViewStats& o) {
    planes += o.planes;
    planesKept += o.planesKept;
    exactFallbacks += o.exactFallbacks;
    onPlane += o.onPlane;
    problemFaces += o.problemFaces;
    foldsSeenFromBothSides += o.foldsSeenFromBothSides;
    problemCells += o.problemCells;
    foldConflictCells += o.foldConflictCells;
    alwaysSubdivided += o.alwaysSubdivided;
  }
};

struct PixelProjector;

class ViewState {
 public:
  // The mesh and topology must outlive the state (it keeps references).
  ViewState(const Mesh& mesh, const FaceTopology& topology);

  // camera.width x camera.height is the image whose pixel centres the
  // problem test samples. pool: the threads the faces' arrows and the
  // cells' problem tests are split over (null: the caller's alone); the
  // result is the same either way. screen: each mesh point's projection
  // (x/z, y/z in camera space; orthographic x, y); when given, whether each
  // quadrilateral's projection is convex is decided too (projectedConvex).
  void update(const Camera& camera, ThreadPool* pool = nullptr, std::span<const glm::vec2> screen = {});

  // The arrow of local face `localFace` of `cell` (for a quadrilateral, its
  // half `half` in decodeCellFaces' order: diagonal 0-2: (0,1,2), (0,2,3);
  // 1-3: (1,2,3), (1,3,0); 0 for a triangle), oriented outward of `cell`:
  // Positive means the eye is outside the cell across that plane.
  Side arrow(uint32_t cell, int localFace, int half) const {
    const uint32_t ref = cellFaceRefs_[topology_.cellFaceOffsets[cell] + localFace];
    const int8_t side = arrows_[2 * (ref >> 2) + (uint32_t(half) ^ ((ref >> 1) & 1u))];
    return Side((ref & 1u) ? -side : side);
  }
  // Which half of the distinct face the half `half` of `cell`'s local face
  // is (the two cells of a quadrilateral may number its halves the other
  // way round).
  int faceHalf(uint32_t cell, int localFace, int half) const {
    const uint32_t ref = cellFaceRefs_[topology_.cellFaceOffsets[cell] + localFace];
    return half ^ int((ref >> 1) & 1u);
  }
  // Whether the projection of quadrilateral `localFace` of `cell` is convex
  // (from the last update given screen points): decided once per distinct
  // face, on its corners in canonicalQuad's order.
  bool projectedConvex(uint32_t cell, int localFace) const {
    return quadConvex_[cellFaceRefs_[topology_.cellFaceOffsets[cell] + localFace] >> 2];
  }
  // Per cell: 1 if it is a problem cell this frame.
  const std::vector<uint8_t>& problemCells() const { return problemCells_; }
  // Per cell: 1 if one of its reflex folds is seen from both sides this
  // frame, whether or not a pixel centre lies in the sliver. Its
  // neighbour across then lies partly in front of it and partly behind, so
  // the two have no order while both are whole (the visibility graph gives
  // the face no edge): `subdivide = problem` subdivides these too, for the
  // sort (a superset of problemCells).
  const std::vector<uint8_t>& foldConflicts() const { return foldConflicts_; }
  // Per cell: 1 if it is reflex at one of its own edges (every frame).
  const std::vector<uint8_t>& alwaysSubdivide() const { return alwaysSubdivide_; }
  // Bit f: the lowest-index diagonal of local quadrilateral face f is a
  // reflex fold of this cell.
  uint8_t reflexFolds(uint32_t cell) const { return reflexFolds_[cell]; }
  const FaceTopology& topology() const { return topology_; }
  // Whether the mesh's exterior surface (its exterior faces, quadrilaterals
  // as the halves of their lowest-index diagonal) is convex: closed, one
  // piece, and no exterior edge reflex (exact). A closed connected surface
  // convex at every edge bounds a convex body; MPVO is exact only then.
  bool exteriorConvex() const { return exteriorConvex_; }
  const ViewStats& stats() const { return stats_; }

 private:
  bool foldSliverHoldsPixel(uint32_t cell, int localFace, const PixelProjector& projector) const;
  bool checkExteriorConvex() const;

  const Mesh& mesh_;
  const FaceTopology& topology_;
  // Per distinct face: its planes' global vertex ids (2 per face: the
  // halves, or the triangle and an unused slot), oriented as the face's
  // first cell sees it; the arrows of the last update. A plane is made
  // from its points when its arrow is decided (update), not kept: with
  // most arrows kept from frame to frame, the kept planes (72 bytes each,
  // 410 MB at 931,000 cells) cost a cache miss per plane decided, 60 % of
  // the test's time.
  std::vector<std::array<uint32_t, 3>> planeIds_;
  std::vector<uint8_t> quadConvex_;  // per distinct face (projectedConvex)
  std::vector<uint8_t> quads_;       // per distinct face: 1 for a quadrilateral
  // Per distinct face: the odometer reading up to which its arrows hold
  // (update). odometer_: the eye's path length since the last frame that
  // decided every face.
  std::vector<float> until_;
  double odometer_ = 0;
  Vec3 lastEye_{0.0};
  bool lastPerspective_ = false;
  uint32_t coherentFrames_ = 0;
  std::vector<int8_t> arrows_;
  // Per (cell, local face), at topology.cellFaceOffsets: face index << 2,
  // bit 1: the cell's half order is the other of the face's, bit 0: the
  // cell sees the face reversed (its arrow is the negation).
  std::vector<uint32_t> cellFaceRefs_;
  std::vector<uint8_t> reflexFolds_, alwaysSubdivide_, problemCells_, foldConflicts_;
  bool exteriorConvex_ = false;
  ViewStats stats_;
  std::vector<ViewStats> chunkStats_;  // update's partial sums, one per thread
};

// The local vertices of half `half` of a quadrilateral face given as its
// four local face corners, for the diagonal choice `oneThree`
// (decodeCellFaces' order).
std::array<uint8_t, 3> quadHalf(const std::array<uint8_t, 4>& corners, bool oneThree, int half);

}  // namespace cellproj
