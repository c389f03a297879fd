// The CPU half of a frame (DESIGN.md §2 steps 1-3): camera-space points
// (relative to the eye in double, then float), the view state (arrows,
// problem cells: engine/view), the cell pool's update for the mode, the
// back-to-front order of the pool's cells and the records the compute stage
// reads. O(points + cells) per frame; no allocation once the buffers have
// grown.
//
// Faces of a whole cell: triangles as they are. A quadrilateral takes part
// whole when its halves' arrows agree, its projection is convex, the
// neighbour across it is not subdivided and the mode is not `faces`
// (depth and scalar then come from the half under each piece vertex: the
// paper's §4); otherwise as those two triangles. Both cells of a face
// decide alike, per frame. Tetrahedra of subdivided cells take their
// arrows from the same exact predicates, so they agree with their whole
// neighbours.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/methods.h"
#include "engine/core/thread_pool.h"
#include "engine/mesh/mesh.h"
#include "engine/mesh/topology.h"
#include "engine/sort/centroid_sort.h"
#include "engine/sort/mpvo.h"
#include "engine/sort/sxmpvo.h"
#include "engine/sort/strong_components.h"
#include "engine/view/cell_pool.h"
#include "engine/view/view_state.h"
#include "frame_constants.h"
#include "zoo_faces.h"

namespace cellproj {

// What the view and the pool did this frame (bench --json).
struct FrameViewStats {
  uint64_t problemFaces = 0, problemCells = 0, alwaysSubdivided = 0;
  // `problem`'s subdivisions for the sort: cells with a fold seen from both
  // sides (ViewState::foldConflicts), and whole cells that lay on a
  // visibility cycle (CellFrameBuilder::markCycleCells).
  uint64_t foldConflictCells = 0, cycleCells = 0;
  uint64_t subdividedCells = 0;  // cells in the pool as tetrahedra
  uint64_t poolCells = 0;        // renderable cells: whole cells plus tetrahedra
  uint64_t subdivided = 0, restored = 0;  // this frame
  uint64_t exactArrows = 0, onPlaneArrows = 0;
  // The faces' planes, and of them those whose arrows were kept from an
  // earlier frame (ViewState::update: the eye cannot have crossed them).
  uint64_t planes = 0, planesKept = 0;
  uint64_t poolAllocations = 0;  // since the start
  // subdivide = auto: the cells `problem` would split that stay whole, and
  // the estimate of the image's mean error they add.
  uint64_t autoKeptWhole = 0;
  double autoKeptEstimate = 0;
};

// The projection shaders, one per class of drawn record, in the order of the
// GPU's class lists (FrameConstants.listFirst): tetrahedra
// (project_tetra.comp), hexahedra by class (project_hex.comp, cell_overlay.h
// hexByClass), and the general overlay (project_cells.comp).
enum class ProjectClass : uint8_t { Tetra = 0, HexByClass = 1, General = 2 };

struct CellFrame {
  std::vector<glsl::vec4> points;        // camera space xyz (world units), w = scalar
  // The pool's records in the builder's order (not sorted), and the
  // drawn ones back to front as indices into them: the GPU reads
  // records[drawn[k]], so that no pass copies the records into order.
  std::vector<glsl::CellRecord> records;
  std::vector<uint32_t> drawn;
  std::vector<uint8_t> tetTriangles;    // per record: a tetrahedron's triangle count (3 or 4), else 0
  std::vector<ProjectClass> classes;    // per record: the shader that projects it
  const glsl::CellRecord& cell(size_t k) const { return records[drawn[k]]; }
  glsl::FrameConstants constants{};
  // The near plane (camera.near, DESIGN.md §5): its depth, the tetrahedra
  // clipped there (drawn as their part in front, with new points appended
  // to `points`), and the renderables wholly behind it (not drawn).
  float nearZ = 0;
  uint64_t clippedNearPlane = 0, culledNearPlane = 0;
  uint64_t otherCells = 0;               // drawn records that are not tetrahedra
  // Whole cells no overlay class takes (cell_overlay.h hexByClass), drawn
  // as their split's tetrahedra (CellFrameBuilder::setWholeCellsByClass);
  // sortedCells: the renderables the sort placed and drawn, counting each
  // of those cells once (drawn.size() counts its tetrahedra).
  uint64_t tetrahedralizedCells = 0, sortedCells = 0;
  // Graph sorts: the visibility graph's edges; cycles broken (mpvo, sxmpvo:
  // cells emitted on a cycle; mpvonc: back edges not followed).
  uint64_t sortEdges = 0, cycleBreaks = 0;
  uint32_t sortPasses = 0;  // 1, or more where `problem` subdivided cells on cycles and sorted again
  uint64_t gapEdges = 0, exteriorFragments = 0;  // sxmpvo: edges across gaps, exterior (pixel, face) samples
  FrameViewStats view;
  double viewMs = 0, sortMs = 0;
  // sortMs in parts (ms): the face graph (and sxmpvo's exterior faces), the
  // centroid radix sort (mpvo and sxmpvo: only when a cycle needs it;
  // mpvonc: the exterior cells only), sxmpvo's scan of the exterior faces
  // and merge, the graph sort, and `gather`: the drawn list.
  struct SortParts {
    double graph = 0, centroid = 0, gaps = 0, order = 0, gather = 0;
  } sortParts;
  // viewMs in parts (ms, summed over the sort passes): camera-space points,
  // the view state's arrows and problem cells (with the cells wanted
  // subdivided), the pool update, the renderables' records, their depths
  // (the sort's keys).
  struct ViewParts {
    double points = 0, view = 0, pool = 0, records = 0, depths = 0;
  } viewParts;
};

// The zoo's split table (engine/mesh/zoo.h splitTable) as the raster
// vertex stage reads it (walk_inputs.h: kSplitEntries entries of kSplitEntryWords
// words, splitEntry's order).
std::vector<uint32_t> splitTableWords();

class CellFrameBuilder {
 public:
  // scalar: per point of mesh (both copied).
  // warpTolerance: quadrilaterals whose warp (engine/geom quadWarp) is
  // larger are always taken as their two triangles (`render.warp_tolerance`;
  // infinity: never).
  CellFrameBuilder(const Mesh& mesh, std::vector<double> scalar, SubdivideMode mode = SubdivideMode::None,
                   SortMode sort = SortMode::Centroid,
                   double warpTolerance = std::numeric_limits<double>::infinity());

  void build(const Camera& camera, ColorMethod color, CellFrame* frame);

  // `problem` and `faces`: a visibility cycle has no back-to-front order, and breaking
  // it draws some pixel's cells out of order. So with `cycles = split` (the
  // default) a frame whose sort broke a
  // cycle subdivides the whole cells on every cycle (the graph's strong
  // components) and sorts again, at most kCyclePasses more times; with
  // `break` the sort's own break stands (one sort: on the 299,250-cell
  // shell 395,000 pool cells instead of 883,000). A frame
  // depends on its view alone (no cells kept from earlier frames): on the
  // default shell's orbit, cells kept for 16 frames made half the frames
  // sort twice all the same, and their expiry churned 5,000 cells at once.
  static constexpr int kCyclePasses = 3;

  // With the per-vertex colour methods, a whole cell that no overlay class
  // takes (cell_overlay.h hexByClass: a hexahedron whose front faces meet
  // at a corner, or with one face alone on its side; the classes besides
  // the tetrahedron's today) is drawn as its split's tetrahedra, in their order for the view, in the
  // cell's place: the general overlay (project_cells.comp, clipping every
  // front face against every back face) costs 10-20 times a class's cell
  // on lavapipe (40 against 3 us a hexahedron on the default shell), its
  // tetrahedra about 1.5 times. The cell stays whole for the view, the pool
  // and the sort; its neighbours' faces are unchanged (the carrier halves
  // of a whole face are the split's). On by default; off, such cells go to
  // the general overlay (the paper's method throughout; tests compare).
  // `subdivide = faces` (the paper's face-subdivision alternative) always
  // keeps the overlay.
  void setWholeCellsByClass(bool on) { byClass_ = on; }
  // Off, every pass makes every cell's face slots again instead of the
  // changed cells' and their neighbours' (tests compare; default on).
  void setFaceSlotsKept(bool kept) { faceSlotsKept_ = kept; }
  // `render.cycles` (above; default split).
  void setCycles(CycleMode cycles) { cycles_ = cycles; }
  // subdivide = auto (keepCellsWhole): per mesh point the transfer
  // function's extinction at its scalar (per world unit), and
  // `render.max_error` (default 1e-3). GpuRenderer sets both.
  void setPointExtinction(std::vector<float> pointTau) { autoTau_ = std::move(pointTau); }
  void setMaxError(double maxError) { autoMaxError_ = maxError; }
  // The estimate's constant: summed over every cell `problem` splits on
  // the default shell, the bound came to about 1,000 times what keeping
  // them all whole (`none`) costs against the linear truth (7.3e-5 with
  // pixel-exact); it is the bound times this.
  static constexpr double kSubdivideTightness = 1.0 / 4096.0;

  // The threads the CPU half is split over (default: the hardware's).
  // A frame is the same for every count.
  void setThreads(int threads);
  int threads() const { return threads_->threads(); }

  uint64_t cellCount() const { return mesh_.cellCount(); }
  // Cell faces (a quad counted once per cell) split for their warp.
  uint64_t warpedQuadSlots() const { return warpedQuadSlots_; }
  const CellPool& pool() const { return pool_; }
  const ViewState& viewState() const { return view_; }
  // Tests: after a build with mpvo or sxmpvo, the in-degrees counted from
  // the cells' own arrows equal those of the graph's edges.
  bool inDegreesMatchEdges() const;

 private:
  // Whole cell `cell`'s record, at renderable r (the arrays are sized);
  // whether it is drawn by project_cells.comp (not a tetrahedron, not behind
  // the near plane). Cells write disjoint slots: the threads split them.
  bool setWholeCell(uint32_t cell, uint32_t r, const CellFrame& frame, bool ortho);
  // Renderables first .. first + count - 1: the tetrahedra `tets` (mesh
  // point ids) of cell `cell`'s split, splitTable(type, masks_[cell]) in its
  // order (a tetrahedron: the cell itself, as CellPool makes it). Returns
  // how many arrows the exact predicate's filter could not decide.
  uint64_t setSplitTetra(uint32_t cell, const std::array<uint32_t, 4>* tets, uint32_t count, const Camera& camera,
                         uint32_t first);
  // The arrow of face f (zoo order, outward) of the tetrahedron on mesh
  // points `ids`, by the view state's exact predicate; *exact counts the
  // ones the filter could not decide.
  Side tetFaceArrow(const std::array<uint32_t, 4>& ids, int f, const Camera& camera, uint64_t* exact) const;
  // Renderable r as that tetrahedron with its faces' arrows (record, back
  // faces, triangle count).
  void setTetraRecord(const std::array<uint32_t, 4>& ids, const std::array<Side, 4>& sides, uint32_t r);
  // Renderable r, a tetrahedron across the near plane: its record becomes
  // its part in front of the plane (a tetrahedron or a wedge).
  void clipTetra(size_t r, CellFrame* frame);
  // The visibility graph over this frame's renderables (edgeOffsets_,
  // edges_): from each renderable to its neighbours across the faces whose
  // arrow is `toward`: Positive, the neighbours in front of it (MPVO's
  // edges); Negative, those behind it (MPVONC's relation, the same edges
  // reversed, made without reversing).
  void buildVisibilityGraph(Side toward);
  // setWholeCellsByClass: replaces each drawn whole cell no overlay class
  // takes by its split's tetrahedra (records appended), in the order their
  // shared faces' arrows give.
  void tetrahedralizeUnclassed(const Camera& camera, CellFrame* frame);
  // The face slots (faceSlots_), from the pool alone: every cell's on
  // first use, then those of the cells the pool changed and of their
  // neighbours (issue 12: an orbiting pool changes ~3 % of its cells a
  // frame). refreshFaceSlots makes one cell's: its own as a whole cell,
  // or its block's tetrahedra's.
  void updateFaceSlots();
  void refreshFaceSlots(uint32_t cell);
  // What lies across half `half` of a cell's local face, as a stable id
  // (stableTet), UINT32_MAX on the exterior.
  uint32_t across(uint32_t cell, int localFace, int half) const;
  // Stable ids, whatever the frame's renderable order: a whole cell is its
  // cell index; tetrahedron t of pool block b is cellCount + b *
  // kMaxSplitTets + t.
  uint32_t stableTet(uint32_t block, int t) const {
    return uint32_t(mesh_.cellCount() + size_t(block) * kMaxSplitTets + size_t(t));
  }
  // Where the blocks' slots start in faceSlots_ (after every cell's).
  size_t blockSlotBase() const { return cellSlots_; }
  // sxmpvo: the exterior triangles of whole cell `cell` (renderable node)
  // on its local face f, each half of a quadrilateral with its own arrow.
  void addExteriorFaces(uint32_t cell, int f, uint32_t node);
  // sxmpvo: the face graph with the gap edges merged in (mergedOffsets_,
  // mergedEdges_).
  void mergeGapEdges();
  // The whole cells among the first wholeCells renderables that lie on a
  // cycle of the graph just sorted: marked wanted; returns how many were
  // not wanted already.
  size_t markCycleCells(size_t wholeCells);
  // subdivide = auto: clears wanted_ for the cells that stay whole
  // (setPointExtinction, setMaxError); share: of max_error, for the
  // subdivision.
  void keepCellsWhole(const Camera& camera, double share, CellFrame* frame);

  Mesh mesh_;
  FaceTopology topology_;
  std::vector<double> scalar_;
  SubdivideMode mode_;
  SortMode sort_;
  std::unique_ptr<ThreadPool> threads_;
  std::vector<float> chunkNearest_;   // build's nearest point depth, per thread
  // build's counts per thread, one at a time: whole cells project_cells.comp
  // draws, then pool tetrahedra's exact arrows.
  std::vector<uint64_t> workerCounts_;
  ViewState view_;
  CellPool pool_;
  std::vector<uint8_t> wanted_;
  StrongComponents components_;
  std::vector<uint64_t> chunkSums_;  // exclusiveScan's scratch
  std::vector<uint8_t> masks_;  // per cell: its diagonal mask (zoo.h), made once
  bool byClass_ = true;
  CycleMode cycles_ = CycleMode::Split;
  uint32_t wholeRenderables_ = 0;  // this frame's whole cells come first among the renderables
  // tetrahedralizeUnclassed's: per renderable the split's tetrahedron count
  // if it is a whole cell no class takes (0: kept; set by setWholeCell); per
  // whole renderable its first new record and count (packed), per drawn
  // cell the same word and its first drawn slot; the new drawn list; per
  // whole renderable its cell.
  std::vector<uint8_t> unclassedTets_;
  std::vector<uint32_t> unclassedAt_, unclassedDrawn_, unclassedRecords_, expandedDrawn_, wholeCell_;
  std::vector<glm::vec2> screen_;     // per mesh point this frame: x/z, y/z (orthographic: x, y)
  std::vector<uint8_t> warpedQuads_;  // per cell: bit f, quad face f warped past the tolerance
  uint64_t warpedQuadSlots_ = 0;
  // Per renderable of this frame, before sorting: the record and the depth.
  // The records are swapped into the frame at the end (the frame's old
  // vector comes back, with its capacity).
  std::vector<glsl::CellRecord> unsorted_;
  std::vector<float> depths_;
  std::vector<uint8_t> tetBackBits_;  // per renderable: a tetrahedron's faces with Negative arrows
  std::vector<uint8_t> tetTriangles_;  // per renderable: CellFrame::tetTriangles, swapped in at the end
  std::vector<ProjectClass> classes_;  // per renderable: CellFrame::classes, the same
  uint64_t otherDrawn_ = 0;            // whole cells not tetrahedra, not behind the near plane
  std::vector<uint32_t> order_;
  std::vector<uint32_t> clipped_;  // renderables across the near plane (clipTetra after the sort)
  CentroidSorter sorter_;
  // mpvo: renderable of each whole cell (UINT32_MAX when subdivided), of
  // each block's first tetrahedron; the graph.
  std::vector<uint32_t> wholeIndex_, blockFirst_;
  std::vector<uint32_t> edgeOffsets_, edges_, fallback_, inDegree_;
  // buildVisibilityGraph's scratch: each renderable's edges at its face
  // slots, and their count.
  std::vector<uint32_t> slotEdges_, edgeCounts_;
  std::vector<uint8_t> exterior_;  // per renderable: it has an exterior face (made with the slots)
  std::vector<uint32_t> exteriorNodes_;  // mpvonc: the exterior renderables, their depths
  std::vector<float> exteriorDepths_;
  MpvoSorter mpvo_;
  // The face slots, at places that do not move with the frame's numbering:
  // cell c's from cellSlotFirst_[c] (cellSlotCount_[c] of them while it is
  // whole: a slot per face, a quadrilateral next to a subdivided cell or
  // the exterior one per half), then pool block b's tetrahedron t's four
  // from blockSlotBase() + 4 (b kMaxSplitTets + t). code = local face << 2
  // | kind. Per frame, slotFirst_ and slotOffsets_ give each renderable's
  // slots and its place in slotEdges_.
  static constexpr uint8_t kHalf0 = 0, kHalf1 = 1, kWholeQuad = 2, kTetFace = 3;
  struct AdjacencySlot {
    uint32_t target;  // the stable id across (stableTet), UINT32_MAX on the exterior
    uint8_t code;
  };
  std::vector<AdjacencySlot> faceSlots_;
  std::vector<uint32_t> cellSlotFirst_, slotFirst_, slotOffsets_;
  std::vector<uint8_t> cellSlotCount_, refreshMark_;
  size_t cellSlots_ = 0;
  bool faceSlotsValid_ = false, faceSlotsKept_ = true;
  // sxmpvo
  std::vector<ExteriorFace> exteriorFaces_;
  GapEdgeBuilder gapBuilder_;
  std::vector<uint64_t> gaps_;
  std::vector<uint32_t> mergedOffsets_, mergedEdges_;
  // subdivide = auto's inputs (setPointExtinction, setMaxError) and per frame its
  // candidates and their estimates.
  std::vector<float> autoTau_;
  double autoMaxError_ = 1e-3;
  std::vector<uint32_t> autoCells_;
  std::vector<float> autoKeys_;
};

}  // namespace cellproj
