#include "engine/render/cell_frame.h"

#include "engine/render/auto_color.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/geom/geom.h"
#include "engine/mesh/zoo.h"
#include "cell_overlay.h"
#include "walk_inputs.h"
#include "preintegration.h"
#include "transfer_table.h"

namespace cellproj {

static_assert(sizeof(glsl::FrameConstants) == 48, "FrameConstants is 48 bytes in std430");
static_assert(sizeof(glsl::CellRecord) == 48, "CellRecord is 48 bytes in std430");
static_assert(sizeof(glsl::PreintegrationAxes) == 16, "PreintegrationAxes is 16 bytes (a push constant, a vec4)");

namespace {

size_t initialBlocks(const Mesh& mesh, SubdivideMode mode) {
  // `tets` splits every cell; the others a few (the paper's shell: 2,589 of
  // 19,000), and the pool grows by half when a view needs more.
  return mode == SubdivideMode::Tets ? mesh.cellCount() : mode == SubdivideMode::None ? 0 : mesh.cellCount() / 4 + 16;
}

}  // namespace

namespace {

// The quad's warp (engine/geom quadWarp), the same for both of its cells.
double canonicalQuadWarp(const Mesh& mesh, std::array<uint32_t, 4> ids) {
  const std::array<uint32_t, 4> q = canonicalQuad(ids);
  return quadWarp(mesh.points[q[0]], mesh.points[q[1]], mesh.points[q[2]], mesh.points[q[3]]);
}

}  // namespace

CellFrameBuilder::CellFrameBuilder(const Mesh& mesh, std::vector<double> scalar, SubdivideMode mode, SortMode sort,
                                   double warpTolerance)
    : mesh_(mesh),
      topology_(buildFaceTopology(mesh_)),
      scalar_(std::move(scalar)),
      mode_(mode),
      sort_(sort),
      threads_(std::make_unique<ThreadPool>(ThreadPool::hardwareThreads())),
      view_(mesh_, topology_),
      pool_(mesh_, initialBlocks(mesh_, mode)),
      wanted_(mesh_.cellCount(), 0) {
  masks_.resize(mesh_.cellCount());
  for (size_t cell = 0; cell < masks_.size(); ++cell)
    masks_[cell] = uint8_t(diagonalMask(mesh_.cellTypes[cell], mesh_.cellVertices(cell)));
  // Quads warped past the tolerance are never taken whole (below): the
  // paper's §4 depth, from the half under each piece vertex, is wrong
  // across the diagonal by about the warp.
  warpedQuads_.assign(mesh_.cellCount(), 0);
  if (std::isfinite(warpTolerance)) {
    for (size_t cell = 0; cell < mesh_.cellCount(); ++cell) {
      const ZooType& zt = zoo(mesh_.cellTypes[cell]);
      const auto ids = mesh_.cellVertices(cell);
      for (int f = 0; f < zt.faceCount; ++f) {
        const ZooFace& face = zt.faces[f];
        if (face.vertexCount != 4) continue;
        const std::array<uint32_t, 4> quad{ids[face.vertices[0]], ids[face.vertices[1]], ids[face.vertices[2]],
                                           ids[face.vertices[3]]};
        if (canonicalQuadWarp(mesh_, quad) > warpTolerance) {
          warpedQuads_[cell] |= uint8_t(1u << f);
          ++warpedQuadSlots_;
        }
      }
    }
  }
}

bool CellFrameBuilder::setWholeCell(uint32_t cell, uint32_t r, const CellFrame& frame, bool ortho) {
  const CellType type = mesh_.cellTypes[cell];
  const ZooType& zt = zoo(type);
  auto ids = mesh_.cellVertices(cell);
  bool behind = false;
  glsl::vec3 centroid(0.0f);
  const float nearZ = frame.nearZ;
  for (int k = 0; k < zt.vertexCount; ++k) {
    const glsl::vec4& p = frame.points[ids[k]];
    behind |= !(p.z > nearZ);
    centroid += glsl::vec3(p);
  }
  centroid /= float(zt.vertexCount);
  glsl::CellRecord record;
  uint32_t local[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < zt.vertexCount; ++k) local[k] = ids[k];
  record.pointsLow = glsl::uvec4(local[0], local[1], local[2], local[3]);
  record.pointsHigh = glsl::uvec4(local[4], local[5], local[6], local[7]);
  const uint32_t mask = masks_[cell];
  uint32_t bits = 0, bit = 0, splitBits = 0, diagonalBits = 0;
  int quad = 0;
  for (int f = 0; f < zt.faceCount; ++f) {
    const ZooFace& face = zt.faces[f];
    if (face.vertexCount == 3) {
      bits |= uint32_t(view_.arrow(cell, f, 0) == Side::Positive) << bit++;
      continue;
    }
    if ((mask >> quad++) & 1u) diagonalBits |= 1u << f;
    const Side first = view_.arrow(cell, f, 0), second = view_.arrow(cell, f, 1);
    const uint32_t neighbour = topology_.neighbour(cell, f);
    const bool whole = mode_ != SubdivideMode::Faces && first == second && !((warpedQuads_[cell] >> f) & 1u) &&
                       (neighbour == kNoCell || !pool_.subdivided()[neighbour]) &&
                       view_.projectedConvex(cell, f);
    if (whole) {
      bits |= uint32_t(first == Side::Positive) << bit++;
    } else {
      splitBits |= 1u << f;
      bits |= uint32_t(first == Side::Positive) << bit++;
      bits |= uint32_t(second == Side::Positive) << bit++;
    }
  }
  record.info = glsl::uvec4(uint32_t(zt.vertexCount), splitBits, diagonalBits, bits);
  unsorted_[r] = record;
  tetBackBits_[r] = 0;
  tetTriangles_[r] = record.info.x == 4u ? uint8_t(glsl::tetraTriangleCount(bits)) : 0;
  const bool byClass = record.info.x != 4u && glsl::hexByClass(record.info);
  classes_[r] = record.info.x == 4u ? ProjectClass::Tetra : byClass ? ProjectClass::HexByClass : ProjectClass::General;
  // Here, in renderable order, rather than in the sorted order that
  // tetrahedralizeUnclassed walks (a cache miss a cell at 1 M cells).
  unclassedTets_[r] = classes_[r] == ProjectClass::General ? uint8_t(splitTable(type, mask).tetCount) : 0;
  depths_[r] = behind ? std::nanf("") : ortho ? centroid.z : glm::dot(centroid, centroid);
  return record.info.x != 4u && !behind;
}

Side CellFrameBuilder::tetFaceArrow(const std::array<uint32_t, 4>& ids, int f, const Camera& camera,
                                    uint64_t* exact) const {
  const auto& v = zoo(CellType::Tetra).faces[f].vertices;
  const Vec3 &a = mesh_.points[ids[v[0]]], &b = mesh_.points[ids[v[1]]], &c = mesh_.points[ids[v[2]]];
  const FilteredPlane plane(a, b, c);
  bool fallback = false;
  const Side side = camera.ortho ? plane.sideOfViewDirection(camera.lookAt - camera.eye, b, c, &fallback)
                                 : plane.sideOfEye(camera.eye, b, c, &fallback);
  *exact += fallback;
  return side;
}

void CellFrameBuilder::setTetraRecord(const std::array<uint32_t, 4>& ids, const std::array<Side, 4>& sides,
                                      uint32_t r) {
  uint32_t bits = 0, back = 0;
  for (int f = 0; f < 4; ++f) {
    bits |= uint32_t(sides[f] == Side::Positive) << f;
    back |= uint32_t(sides[f] == Side::Negative) << f;
  }
  glsl::CellRecord record;
  record.pointsLow = glsl::uvec4(ids[0], ids[1], ids[2], ids[3]);
  record.pointsHigh = glsl::uvec4(0u);
  record.info = glsl::uvec4(4u, 0u, 0u, bits);
  unsorted_[r] = record;
  tetBackBits_[r] = uint8_t(back);
  tetTriangles_[r] = uint8_t(glsl::tetraTriangleCount(bits));
  classes_[r] = ProjectClass::Tetra;
  depths_[r] = 0.0f;  // set by build(), which has the camera-space points
}

namespace {

std::array<uint32_t, 3> sortedTriangle(uint32_t a, uint32_t b, uint32_t c) {
  std::array<uint32_t, 3> t{a, b, c};
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  if (t[1] > t[2]) std::swap(t[1], t[2]);
  if (t[0] > t[1]) std::swap(t[0], t[1]);
  return t;
}

}  // namespace

namespace {

// For one split of the split table: each tetrahedron face's neighbour
// inside the split (its tetrahedron), or the parent face and half it lies
// on (-1 - (2 face + half)); and per parent face half, the tetrahedron on
// it. Derived from the table once per (type, mask).
struct SplitLinks {
  std::array<std::array<int8_t, 4>, kMaxSplitTets> tetFace{};
  std::array<std::array<int8_t, 2>, 6> faceHalfTet{};
};

SplitLinks makeSplitLinks(CellType type, uint32_t mask) {
  SplitLinks links;
  for (auto& row : links.faceHalfTet) row = {-1, -1};
  if (type == CellType::Tetra) {
    // The pool's block of a tetrahedron is the cell itself (CellPool).
    for (int f = 0; f < 4; ++f) {
      links.tetFace[0][f] = int8_t(-1 - 2 * f);
      links.faceHalfTet[f][0] = 0;
    }
    return links;
  }
  const TetSplit& split = splitTable(type, mask);
  const ZooType& zt = zoo(type);
  const ZooType& tet = zoo(CellType::Tetra);
  auto tetTriangle = [&](int t, int f) {
    const auto& v = tet.faces[f].vertices;
    return sortedTriangle(split.tets[t][v[0]], split.tets[t][v[1]], split.tets[t][v[2]]);
  };
  for (int t = 0; t < split.tetCount; ++t)
    for (int f = 0; f < 4; ++f) {
      const std::array<uint32_t, 3> key = tetTriangle(t, f);
      int8_t link = INT8_MIN;
      for (int u = 0; u < split.tetCount && link == INT8_MIN; ++u)
        for (int g = 0; g < 4 && u != t; ++g)
          if (tetTriangle(u, g) == key) {
            link = int8_t(u);
            break;
          }
      if (link == INT8_MIN) {
        int quad = 0;
        for (int g = 0; g < zt.faceCount; ++g) {
          const ZooFace& face = zt.faces[g];
          if (face.vertexCount == 3) {
            if (sortedTriangle(face.vertices[0], face.vertices[1], face.vertices[2]) == key) link = int8_t(-1 - 2 * g);
            continue;
          }
          const bool oneThree = (mask >> quad++) & 1u;
          const std::array<uint8_t, 4> corners{face.vertices[0], face.vertices[1], face.vertices[2], face.vertices[3]};
          for (int h = 0; h < 2; ++h) {
            const std::array<uint8_t, 3> half = quadHalf(corners, oneThree, h);
            if (sortedTriangle(half[0], half[1], half[2]) == key) link = int8_t(-1 - (2 * g + h));
          }
        }
        CELLPROJ_CHECK(link != INT8_MIN, "split face of ", cellTypeName(type), " mask ", mask, " not found");
        const int code = -1 - link;
        links.faceHalfTet[code >> 1][code & 1] = int8_t(t);
      }
      links.tetFace[t][f] = link;
    }
  return links;
}

const SplitLinks& splitLinks(CellType type, uint32_t mask) {
  // Built for every type and mask on first use (at most 64 masks per type).
  static const std::array<std::vector<SplitLinks>, 4> table = [] {
    std::array<std::vector<SplitLinks>, 4> t;
    const CellType types[4] = {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron};
    for (int k = 0; k < 4; ++k) {
      const uint32_t masks = 1u << zoo(types[k]).quadCount;
      for (uint32_t m = 0; m < masks; ++m)
        t[k].push_back(types[k] == CellType::Tetra || splitTable(types[k], m).tetCount > 0 ? makeSplitLinks(types[k], m)
                                                                                         : SplitLinks{});
    }
    return t;
  }();
  const int slot = type == CellType::Tetra ? 0 : type == CellType::Pyramid ? 1 : type == CellType::Wedge ? 2 : 3;
  return table[slot][mask];
}

}  // namespace

uint64_t CellFrameBuilder::setSplitTetra(uint32_t cell, const std::array<uint32_t, 4>* tets, uint32_t count,
                                         const Camera& camera, uint32_t first) {
  // A face on the cell's boundary is a half of a cell face, whose arrow the
  // view state has decided with the exact predicate (the neighbour's, whole
  // or split, is its opposite); an inner face is decided once, by the same
  // predicate, and its other tetrahedron takes the opposite. So the split's
  // faces agree with every neighbour's whatever the filter does, and a
  // hexahedron's 24 faces cost 5 or 6 plane tests instead of 24.
  const SplitLinks& links = splitLinks(mesh_.cellTypes[cell], masks_[cell]);
  Side inner[kMaxSplitTets][4];
  uint64_t exact = 0;
  for (uint32_t t = 0; t < count; ++t) {
    std::array<Side, 4> sides;
    for (int f = 0; f < 4; ++f) {
      const int link = links.tetFace[t][f];
      sides[f] = Side::OnPlane;
      if (link < 0) {
        const int code = -1 - link;
        sides[f] = view_.arrow(cell, code >> 1, code & 1);
      } else if (uint32_t(link) > t) {
        sides[f] = inner[t][f] = tetFaceArrow(tets[t], f, camera, &exact);
      } else {
        for (int g = 0; g < 4; ++g)
          if (links.tetFace[link][g] == int(t)) sides[f] = Side(-int(inner[link][g]));
      }
    }
    setTetraRecord(tets[t], sides, first + t);
  }
  return exact;
}

uint32_t CellFrameBuilder::across(uint32_t cell, int localFace, int half) const {
  const uint32_t neighbour = topology_.neighbour(cell, localFace);
  if (neighbour == kNoCell) return UINT32_MAX;
  const uint32_t block = pool_.blockOf(neighbour);
  if (block == UINT32_MAX) return neighbour;
  // The neighbour's tetrahedron on the same half of the same face.
  const FaceRecord& face = topology_.faces[topology_.faceOf(cell, localFace)];
  const int otherFace = face.localFaces[face.cells[0] == neighbour ? 0 : 1];
  const int otherHalf = view_.faceHalf(neighbour, otherFace, view_.faceHalf(cell, localFace, half));
  const int8_t u = splitLinks(mesh_.cellTypes[neighbour], masks_[neighbour]).faceHalfTet[otherFace][otherHalf];
  return u < 0 ? UINT32_MAX : stableTet(block, u);
}

void CellFrameBuilder::addExteriorFaces(uint32_t cell, int f, uint32_t node) {
  const ZooType& zt = zoo(mesh_.cellTypes[cell]);
  const ZooFace& face = zt.faces[f];
  auto ids = mesh_.cellVertices(cell);
  // On the plane: the face projects to a segment and holds no pixel.
  auto add = [&](uint8_t a, uint8_t b, uint8_t c, Side side) {
    if (side != Side::OnPlane)
      exteriorFaces_.push_back({{ids[a], ids[b], ids[c]}, node, uint32_t(side == Side::Positive)});
  };
  if (face.vertexCount == 3) {
    add(face.vertices[0], face.vertices[1], face.vertices[2], view_.arrow(cell, f, 0));
    return;
  }
  int quad = 0;
  for (int g = 0; g < f; ++g) quad += zt.faces[g].vertexCount == 4;
  const bool oneThree = (masks_[cell] >> quad) & 1u;
  const std::array<uint8_t, 4> corners{face.vertices[0], face.vertices[1], face.vertices[2], face.vertices[3]};
  for (int h = 0; h < 2; ++h) {
    const std::array<uint8_t, 3> half = quadHalf(corners, oneThree, h);
    add(half[0], half[1], half[2], view_.arrow(cell, f, h));
  }
}

void CellFrameBuilder::refreshFaceSlots(uint32_t cell) {
  const uint32_t block = pool_.blockOf(cell);
  if (block == UINT32_MAX) {
    // Whole: a slot per triangle, per quadrilateral whose neighbour is
    // whole, else per half.
    const ZooType& zt = zoo(mesh_.cellTypes[cell]);
    AdjacencySlot* slot = faceSlots_.data() + cellSlotFirst_[cell];
    uint8_t count = 0;
    for (int f = 0; f < zt.faceCount; ++f) {
      const uint8_t face = uint8_t(f << 2);
      const uint32_t neighbour = topology_.neighbour(cell, f);
      if (zt.faces[f].vertexCount == 3) {
        slot[count++] = {across(cell, f, 0), uint8_t(face | kHalf0)};
      } else if (neighbour != kNoCell && pool_.blockOf(neighbour) == UINT32_MAX) {
        slot[count++] = {neighbour, uint8_t(face | kWholeQuad)};
      } else {
        slot[count++] = {across(cell, f, 0), uint8_t(face | kHalf0)};
        slot[count++] = {across(cell, f, 1), uint8_t(face | kHalf1)};
      }
    }
    cellSlotCount_[cell] = count;
    return;
  }
  const CellPool::Block& b = pool_.blocks()[block];
  const SplitLinks& links = splitLinks(mesh_.cellTypes[cell], masks_[cell]);
  for (int t = 0; t < b.tetCount; ++t) {
    AdjacencySlot* slot = faceSlots_.data() + blockSlotBase() + (size_t(block) * kMaxSplitTets + size_t(t)) * 4;
    for (int f = 0; f < 4; ++f) {
      const int8_t link = links.tetFace[t][f];
      // Inside the block, or on the parent's local face g, half h.
      const int g = (-1 - link) >> 1, h = (-1 - link) & 1;
      slot[f] = {link >= 0 ? stableTet(block, link) : across(cell, g, h), uint8_t(f << 2 | kTetFace)};
    }
  }
}

void CellFrameBuilder::updateFaceSlots() {
  const size_t cellCount = mesh_.cellCount();
  const size_t blockSlots = pool_.blocks().size() * kMaxSplitTets * 4;
  bool all = !faceSlotsValid_ || !faceSlotsKept_;
  if (!faceSlotsValid_) {
    // Each cell's slots at a fixed place, room for every face's halves.
    cellSlotFirst_.resize(cellCount);
    cellSlotCount_.assign(cellCount, 0);
    refreshMark_.assign(cellCount, 0);
    uint32_t at = 0;
    for (size_t cell = 0; cell < cellCount; ++cell) {
      cellSlotFirst_[cell] = at;
      const ZooType& zt = zoo(mesh_.cellTypes[cell]);
      for (int f = 0; f < zt.faceCount; ++f) at += zt.faces[f].vertexCount == 3 ? 1 : 2;
    }
    cellSlots_ = at;
    faceSlotsValid_ = true;
  }
  // The pool's blocks grew: their slots follow the cells' (the kept
  // blocks' slots stay where they are).
  if (faceSlots_.size() != cellSlots_ + blockSlots) faceSlots_.resize(cellSlots_ + blockSlots);
  if (all) {
    threads_->parallelFor(cellCount, [&](size_t begin, size_t end, int) {
      for (size_t cell = begin; cell < end; ++cell) refreshFaceSlots(uint32_t(cell));
    });
    return;
  }
  // A cell whose state changed, and each neighbour across its faces: their
  // slots name it (a whole neighbour, or its block's tetrahedra). Made in
  // cell order, where neighbours' data lie close (3 -> 13 ms for 85,000
  // cells in the order marked, at 931,000 cells).
  for (uint32_t cell : pool_.changed()) {
    refreshMark_[cell] = 1;
    const int faces = zoo(mesh_.cellTypes[cell]).faceCount;
    for (int f = 0; f < faces; ++f)
      if (const uint32_t neighbour = topology_.neighbour(cell, f); neighbour != kNoCell) refreshMark_[neighbour] = 1;
  }
  threads_->parallelFor(cellCount, [&](size_t begin, size_t end, int) {
    for (size_t cell = begin; cell < end; ++cell)
      if (refreshMark_[cell]) {
        refreshFaceSlots(uint32_t(cell));
        refreshMark_[cell] = 0;
      }
  });
}

void CellFrameBuilder::buildVisibilityGraph(Side toward) {
  // Positive: edges from the cell behind, across a face it sees as
  // front-facing; Negative: from the cell in front, across its back faces.
  // On the plane gives no edge from either side. On the pool's threads:
  // each renderable's edges go first to its own face slots (at most one
  // per slot), then are packed in renderable order, so the graph is the
  // same on any number of threads.
  const uint32_t renderables = uint32_t(unsorted_.size());
  edgeOffsets_.resize(renderables + 1);
  exteriorFaces_.clear();
  const bool collect = sort_ == SortMode::Sxmpvo;
  // With toward = Positive, each renderable's count of edges into it: its
  // slots with the opposite arrow and a renderable across (the same edges
  // seen from the other end, counted where the cell's arrows are at hand).
  const bool count = toward == Side::Positive;
  const Side away = toward == Side::Positive ? Side::Negative : Side::Positive;
  inDegree_.resize(count ? renderables : 0);
  edgeCounts_.resize(renderables);
  exterior_.resize(renderables);
  // Each renderable's slots (faceSlots_ from slotFirst_[r]) and the first
  // of its places in slotEdges_ (slotOffsets_, as many as it has slots).
  const size_t cellCount = mesh_.cellCount();
  slotFirst_.resize(renderables);
  slotOffsets_.resize(renderables + 1);
  const uint64_t slotTotal = exclusiveScan(
      *threads_, renderables, &chunkSums_,
      [&](size_t r) { return r < wholeRenderables_ ? uint64_t(cellSlotCount_[wholeCell_[r]]) : uint64_t(4); },
      [&](size_t r, uint64_t at) {
        slotOffsets_[r] = uint32_t(at);
        if (r < wholeRenderables_) slotFirst_[r] = cellSlotFirst_[wholeCell_[r]];
      });
  slotOffsets_[renderables] = uint32_t(slotTotal);
  const std::vector<CellPool::Block>& blocks = pool_.blocks();
  threads_->parallelFor(blocks.size(), [&](size_t begin, size_t end, int) {
    for (size_t b = begin; b < end; ++b)
      if (blocks[b].cell != UINT32_MAX)
        for (int t = 0; t < blocks[b].tetCount; ++t)
          slotFirst_[blockFirst_[b] + uint32_t(t)] = uint32_t(blockSlotBase() + (b * kMaxSplitTets + size_t(t)) * 4);
  });
  slotEdges_.resize(slotTotal);
  // A slot's stable target (a cell, or a block's tetrahedron) as this
  // frame's renderable.
  const auto renderable = [&](uint32_t target) {
    if (target < cellCount) return wholeIndex_[target];
    const uint32_t tet = target - uint32_t(cellCount);
    return blockFirst_[tet / kMaxSplitTets] + tet % kMaxSplitTets;
  };
  // The slot's arrow, oriented outward of r.
  const auto slotSide = [this](uint32_t r, AdjacencySlot slot) {
    const int f = slot.code >> 2;
    const uint8_t kind = slot.code & 3u;
    if (kind == kTetFace) {
      const uint32_t front = unsorted_[r].info.w, back = tetBackBits_[r];
      return (front >> f) & 1u ? Side::Positive : (back >> f) & 1u ? Side::Negative : Side::OnPlane;
    }
    const uint32_t cell = wholeCell_[r];
    if (kind == kWholeQuad) {
      // Two whole cells: one edge, only when both halves agree (a fold
      // seen from both sides orders nothing).
      const Side first = view_.arrow(cell, f, 0), second = view_.arrow(cell, f, 1);
      return first == second ? first : Side::OnPlane;
    }
    return view_.arrow(cell, f, kind == kHalf1 ? 1 : 0);
  };
  threads_->parallelFor(renderables, [&](size_t begin, size_t end, int) {
    for (uint32_t r = uint32_t(begin); r < uint32_t(end); ++r) {
      uint32_t out = 0, in = 0;
      bool exterior = false;
      uint32_t* edges = slotEdges_.data() + slotOffsets_[r];
      const AdjacencySlot* slots = faceSlots_.data() + slotFirst_[r];
      for (uint32_t k = 0; k < slotOffsets_[r + 1] - slotOffsets_[r]; ++k) {
        const AdjacencySlot slot = slots[k];
        if (slot.target == UINT32_MAX) {
          exterior = true;
          continue;
        }
        const Side side = slotSide(r, slot);
        if (side == toward) edges[out++] = renderable(slot.target);
        in += side == away;
      }
      edgeCounts_[r] = out;
      exterior_[r] = exterior;
      if (count) inDegree_[r] = in;
    }
  });
  const uint64_t total = exclusiveScan(
      *threads_, renderables, &chunkSums_, [&](size_t r) { return uint64_t(edgeCounts_[r]); },
      [&](size_t r, uint64_t at) { edgeOffsets_[r] = uint32_t(at); });
  edgeOffsets_[renderables] = uint32_t(total);
  edges_.resize(total);
  threads_->parallelFor(renderables, [&](size_t begin, size_t end, int) {
    for (size_t r = begin; r < end; ++r)
      std::copy_n(slotEdges_.data() + slotOffsets_[r], edgeCounts_[r], edges_.data() + edgeOffsets_[r]);
  });
  if (!collect) return;
  // sxmpvo: the exterior faces, in renderable and slot order.
  for (uint32_t r = 0; r < renderables; ++r) {
    if (!exterior_[r]) continue;
    const AdjacencySlot* slots = faceSlots_.data() + slotFirst_[r];
    for (uint32_t k = 0; k < slotOffsets_[r + 1] - slotOffsets_[r]; ++k) {
      const AdjacencySlot slot = slots[k];
      if (slot.target != UINT32_MAX) continue;
      const int f = slot.code >> 2;
      const uint8_t kind = slot.code & 3u;
      if (kind == kTetFace) {
        const Side side = slotSide(r, slot);
        // Flat on the screen (on the plane): no face.
        if (side == Side::OnPlane) continue;
        const auto& v = zoo(CellType::Tetra).faces[f].vertices;
        const glsl::uvec4& ids = unsorted_[r].pointsLow;
        exteriorFaces_.push_back({{ids[v[0]], ids[v[1]], ids[v[2]]}, r, uint32_t(side == Side::Positive)});
      } else if (kind == kHalf0) {
        addExteriorFaces(wholeCell_[r], f, r);  // both halves of a quadrilateral, each with its arrow
      }
    }
  }
}

bool CellFrameBuilder::inDegreesMatchEdges() const {
  std::vector<uint32_t> counted(inDegree_.size(), 0);
  const std::vector<uint32_t>& edges = sort_ == SortMode::Sxmpvo ? mergedEdges_ : edges_;
  for (uint32_t target : edges) {
    if (target >= counted.size()) return false;
    ++counted[target];
  }
  return counted == inDegree_;
}

void CellFrameBuilder::mergeGapEdges() {
  // gaps_ is ascending, so each node's gap edges are contiguous.
  const uint32_t nodes = uint32_t(unsorted_.size());
  mergedOffsets_.resize(nodes + 1);
  mergedEdges_.resize(edges_.size() + gaps_.size());
  size_t g = 0, out = 0;
  for (uint32_t node = 0; node < nodes; ++node) {
    mergedOffsets_[node] = uint32_t(out);
    for (uint32_t e = edgeOffsets_[node]; e < edgeOffsets_[node + 1]; ++e) mergedEdges_[out++] = edges_[e];
    for (; g < gaps_.size() && uint32_t(gaps_[g] >> 32) == node; ++g) {
      mergedEdges_[out++] = uint32_t(gaps_[g]);
      ++inDegree_[uint32_t(gaps_[g])];
    }
  }
  mergedOffsets_[nodes] = uint32_t(out);
}

namespace {

// Where the edge from camera-space point a (behind the near plane) to b (in
// front) crosses z = nearZ; the scalar (w) linear along it, as the linear
// truth has it inside a tetrahedron.
glsl::vec4 nearPlanePoint(const glsl::vec4& a, const glsl::vec4& b, float nearZ) {
  const float t = (nearZ - a.z) / (b.z - a.z);
  glsl::vec4 p = a + t * (b - a);
  p.z = nearZ;
  return p;
}

}  // namespace

// DESIGN.md §5: the part of a tetrahedron in front of the near plane, drawn
// with the near plane as a face. One vertex in front: the tetrahedron
// scaled about it (each vertex behind replaced by its edge's crossing, in
// place, so faces and arrows keep their slots; the face opposite it becomes
// the cap). Two or three in front: a wedge whose triangles and quadrilaterals
// lie in the tetrahedron's faces (planar, convex), and the cap. The cap's
// outward side faces the eye (the piece lies beyond the plane), so it is a
// front face; every other face keeps its tetrahedron face's arrow.
std::vector<uint32_t> splitTableWords() {
  std::vector<uint32_t> words(size_t(glsl::kSplitEntries) * glsl::kSplitEntryWords, 0u);
  for (CellType type : {CellType::Pyramid, CellType::Wedge, CellType::Hexahedron})
    for (uint32_t mask = 0; mask < 1u << zoo(type).quadCount; ++mask) {
      const TetSplit& split = splitTable(type, mask);
      const size_t index = glsl::splitEntry(uint32_t(zoo(type).vertexCount), mask);
      CELLPROJ_CHECK(index < size_t(glsl::kSplitEntries), "split table entry out of range");
      uint32_t* entry = &words[index * glsl::kSplitEntryWords];
      entry[0] = split.tetCount;
      for (int t = 0; t < split.tetCount; ++t)
        for (int k = 0; k < 4; ++k) entry[1 + t] |= uint32_t(split.tets[t][k]) << (8 * k);
    }
  return words;
}

// A clipped wedge's per-face diagonal bits (CellRecord info.z): f2 from
// its face vertex 1 to 3.
constexpr uint32_t kClippedWedgeDiagonals = 1u << 2;

void CellFrameBuilder::clipTetra(size_t r, CellFrame* frame) {
  glsl::CellRecord& record = unsorted_[r];
  const float nearZ = frame->nearZ;
  const uint32_t ids[4] = {record.pointsLow.x, record.pointsLow.y, record.pointsLow.z, record.pointsLow.w};
  const uint32_t frontBits = record.info.w;
  bool inFront[4];
  int frontCount = 0;
  for (int k = 0; k < 4; ++k) frontCount += inFront[k] = frame->points[ids[k]].z > nearZ;
  auto crossing = [&](int behind, int front) {
    frame->points.push_back(nearPlanePoint(frame->points[ids[behind]], frame->points[ids[front]], nearZ));
    return uint32_t(frame->points.size() - 1);
  };
  // The tetrahedron's faces (zoo.h, outward): the face without vertex v is
  // kFaceWithout[v] (the inverse of glsl::tetraFaceLacks).
  const ZooType& tetra = zoo(CellType::Tetra);
  static constexpr int kFaceWithout[4] = {1, 2, 0, 3};
  auto front = [&](int face) { return (frontBits >> face) & 1u; };
  if (frontCount == 1) {
    int apex = 0;
    while (!inFront[apex]) ++apex;
    uint32_t local[4];
    for (int k = 0; k < 4; ++k) local[k] = k == apex ? ids[k] : crossing(k, apex);
    const uint32_t bits = frontBits | 1u << kFaceWithout[apex];  // the cap faces the eye
    record.pointsLow = glsl::uvec4(local[0], local[1], local[2], local[3]);
    record.info.w = bits;
    tetTriangles_[r] = uint8_t(glsl::tetraTriangleCount(bits));
    return;
  }
  // The wedge (zoo wedge: f0 (0,1,2), f1 (3,5,4), f2 (0,3,4,1), f3 (1,4,5,2),
  // f4 (2,5,3,0), outward).
  uint32_t wedge[6];
  uint32_t bits = 0;
  if (frontCount == 2) {
    // a, b in front; (a, c, d) in the outward order of the face without b,
    // so that (a, ac, ad) is the wedge's outward f0 and (b, bd, bc) its f1.
    int a = 0;
    while (!inFront[a]) ++a;
    int b = a + 1;
    while (!inFront[b]) ++b;
    const auto& face = tetra.faces[kFaceWithout[b]].vertices;
    int at = 0;
    while (face[at] != a) ++at;
    const int c = face[(at + 1) % 3], d = face[(at + 2) % 3];
    wedge[0] = ids[a], wedge[1] = crossing(c, a), wedge[2] = crossing(d, a);
    wedge[3] = ids[b], wedge[4] = crossing(c, b), wedge[5] = crossing(d, b);
    // f0 in the face without b, f1 without a, f2 (a, b, bc, ac) without d,
    // f3 the cap, f4 (ad, bd, b, a) without c.
    bits = front(kFaceWithout[b]) | front(kFaceWithout[a]) << 1 | front(kFaceWithout[d]) << 2 | 1u << 3 |
           front(kFaceWithout[c]) << 4;
  } else {
    // d behind; (a, b, c) the face without d in its outward order: the
    // wedge's f0, the cap (ad, cd, bd) its f1.
    int d = 0;
    while (inFront[d]) ++d;
    const auto& face = tetra.faces[kFaceWithout[d]].vertices;
    const int a = face[0], b = face[1], c = face[2];
    wedge[0] = ids[a], wedge[1] = ids[b], wedge[2] = ids[c];
    wedge[3] = crossing(d, a), wedge[4] = crossing(d, b), wedge[5] = crossing(d, c);
    // f2 (a, ad, bd, b) without c, f3 (b, bd, cd, c) without a, f4
    // (c, cd, ad, a) without b.
    bits = front(kFaceWithout[d]) | 1u << 1 | front(kFaceWithout[c]) << 2 | front(kFaceWithout[a]) << 3 |
           front(kFaceWithout[b]) << 4;
  }
  record.pointsLow = glsl::uvec4(wedge[0], wedge[1], wedge[2], wedge[3]);
  record.pointsHigh = glsl::uvec4(wedge[4], wedge[5], 0u, 0u);
  // Its quadrilaterals are planar (parts of the tetrahedron's faces and of
  // the cap), taken whole. Diagonals: f2's from its face vertex 1 to 3, the
  // others' from 0 to 2, a mask the prism's split table holds (all from 0
  // to 2 would be its cyclic one): the per-pixel methods walk the wedge's
  // tetrahedra (cell_walk.h), exact for the tetrahedron's linear field.
  record.info = glsl::uvec4(6u, 0u, kClippedWedgeDiagonals, bits);
  tetTriangles_[r] = 0;
  classes_[r] = ProjectClass::General;
  ++otherDrawn_;
}

void CellFrameBuilder::setThreads(int threads) {
  if (threads != threads_->threads()) threads_ = std::make_unique<ThreadPool>(threads);
}

void CellFrameBuilder::build(const Camera& camera, ColorMethod color, CellFrame* frame) {
  Timer timer;
  Timer part;
  CellFrame::ViewParts& viewParts = frame->viewParts;
  viewParts = {};
  auto lap = [&part](double* ms) {
    *ms += part.elapsedMs();
    part.restart();
  };
  const CameraFrame axes = cameraFrame(camera);
  const Vec3 eye = camera.eye;
  frame->points.resize(mesh_.pointCount());
  // DESIGN.md §5: rays start at the near plane, depth camera.near; cells
  // that cross it are clipped there (as tetrahedra), those wholly behind it
  // are culled.
  frame->nearZ = float(camera.nearDepth);
  chunkNearest_.assign(size_t(threads_->threads()), std::numeric_limits<float>::infinity());
  screen_.resize(mesh_.pointCount());
  threads_->parallelFor(mesh_.pointCount(), [&](size_t begin, size_t end, int worker) {
    float nearest = std::numeric_limits<float>::infinity();
    for (size_t pointIndex = begin; pointIndex < end; ++pointIndex) {
      const Vec3 d = mesh_.points[pointIndex] - eye;
      frame->points[pointIndex] = glsl::vec4(float(glm::dot(d, axes.right)), float(glm::dot(d, axes.trueUp)),
                                             float(glm::dot(d, axes.forward)), float(scalar_[pointIndex]));
      nearest = std::min(nearest, frame->points[pointIndex].z);
      const glsl::vec4& p = frame->points[pointIndex];
      screen_[pointIndex] = camera.ortho ? glm::vec2(p.x, p.y) : glm::vec2(p.x / p.z, p.y / p.z);
    }
    chunkNearest_[size_t(worker)] = std::min(chunkNearest_[size_t(worker)], nearest);
  });
  const float nearestZ = *std::min_element(chunkNearest_.begin(), chunkNearest_.end());
  // A mesh point on the plane (to float rounding) would make clipped parts
  // with coincident corners, which the overlay draws wrongly (measured: 0.12
  // off at the box's centre vertex); the plane is then moved a few parts in
  // a million further, an error of that order in each ray's start.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const float band = 4e-6f * frame->nearZ;
    bool onPlane = false;
    if (!(nearestZ > frame->nearZ + band))
      for (const glsl::vec4& p : frame->points) onPlane |= std::abs(p.z - frame->nearZ) <= band;
    if (!onPlane) break;
    frame->nearZ += 2.0f * band;
  }
  const bool anyBehind = !(nearestZ > frame->nearZ);
  lap(&viewParts.points);
  // DESIGN.md §2 steps 1-2: arrows and problem cells, then the pool.
  // Screen points only where faces may be drawn whole (setWholeCell).
  const bool wholeFaces =
      mode_ == SubdivideMode::None || mode_ == SubdivideMode::Problem || mode_ == SubdivideMode::Auto;
  view_.update(camera, threads_.get(), wholeFaces ? std::span<const glm::vec2>(screen_) : std::span<const glm::vec2>());
  const size_t cellCount = mesh_.cellCount();
  const std::vector<uint8_t>& problems = view_.problemCells();
  const std::vector<uint8_t>& always = view_.alwaysSubdivide();
  const std::vector<uint8_t>& conflicts = view_.foldConflicts();
  // `faces` is `problem` with every other quadrilateral split.
  const bool problemMode =
      mode_ == SubdivideMode::Problem || mode_ == SubdivideMode::Faces || mode_ == SubdivideMode::Auto;
  threads_->parallelFor(cellCount, [&](size_t begin, size_t end, int) {
    for (size_t cell = begin; cell < end; ++cell) {
      wanted_[cell] = mode_ == SubdivideMode::Tets   ? 1
                      : mode_ == SubdivideMode::None ? 0
                                                     : uint8_t(problems[cell] | always[cell]);
      // `problem` also subdivides, for the sort, the cells with a fold seen
      // from both sides (and, below, those on visibility cycles).
      if (problemMode) wanted_[cell] |= conflicts[cell];
    }
  });
  // The projection, for the GPU and for keepCellsWhole's boxes.
  const double aspect = double(camera.width) / double(camera.height);
  const double tanHalf = std::tan(camera.fovYDeg * 3.14159265358979323846 / 360.0);
  glsl::FrameConstants& c = frame->constants;
  c.tanHalfX = float(tanHalf * aspect);
  c.tanHalfY = float(tanHalf);
  c.halfX = float(camera.orthoHeight / 2 * aspect);
  c.halfY = float(camera.orthoHeight / 2);
  c.ortho = camera.ortho ? 1 : 0;
  static_assert(int(ColorMethod::Average) == glsl::kColorAverage && int(ColorMethod::PixelExp) == glsl::kColorPixelExp &&
                int(ColorMethod::ThickExact) == glsl::kColorThickExact &&
                int(ColorMethod::Preintegrated) == glsl::kColorPreintegrated &&
                int(ColorMethod::PixelExact) == glsl::kColorPixelExact);
  c.colorMethod = int(color);
  c.ndcPerPixelX = float(2.0 / camera.width);
  c.ndcPerPixelY = float(2.0 / camera.height);
  frame->view.autoKeptWhole = 0;
  frame->view.autoKeptEstimate = 0;
  if (mode_ == SubdivideMode::Auto) keepCellsWhole(camera, color == ColorMethod::Auto ? 0.5 : 1.0, frame);
  if (anyBehind) {
    // A cell across the near plane is drawn as the clipped parts of its
    // tetrahedra (clipTetra), whatever the mode.
    for (size_t cell = 0; cell < cellCount; ++cell) {
      if (wanted_[cell]) continue;
      bool front = false, behind = false;
      for (uint32_t pointIndex : mesh_.cellVertices(uint32_t(cell))) {
        const bool isFront = frame->points[pointIndex].z > frame->nearZ;
        front |= isFront;
        behind |= !isFront;
      }
      wanted_[cell] = front && behind;
    }
  }
  lap(&viewParts.view);
  frame->viewMs = frame->sortMs = 0;
  frame->sortParts = {};
  frame->sortPasses = 0;
  frame->view.cycleCells = 0;
  uint64_t subdividedThisFrame = 0, restoredThisFrame = 0;
  CellFrame::SortParts& parts = frame->sortParts;
  // Passes: the second and later only where `problem`'s sort met a cycle
  // whose whole cells it then subdivides (markCycleCells).
  for (int pass = 0;; ++pass) {
    frame->sortPasses = uint32_t(pass + 1);
    if (pass > 0) timer.restart();
    if (pass > 0) part.restart();
    const PoolUpdate update = pool_.update(wanted_, threads_.get());
    lap(&viewParts.pool);
    subdividedThisFrame += update.subdivided;
    restoredThisFrame += update.restored;

    // Renderables: the whole cells in cell order, then each live pool
    // block's tetrahedra; every slot is written below (setWholeCell,
    // setSplitTetra), so the arrays are only sized, once.
    const std::vector<uint8_t>& subdivided = pool_.subdivided();
    wholeIndex_.resize(cellCount);
    wholeCell_.resize(cellCount);
    uint32_t renderables = uint32_t(exclusiveScan(
        *threads_, cellCount, &chunkSums_, [&](size_t cell) { return uint64_t(!subdivided[cell]); },
        [&](size_t cell, uint64_t at) {
          wholeIndex_[cell] = subdivided[cell] ? UINT32_MAX : uint32_t(at);
          if (!subdivided[cell]) wholeCell_[at] = uint32_t(cell);
        }));
    const size_t wholeCells = renderables;
    wholeRenderables_ = renderables;
    const std::vector<CellPool::Block>& blocks = pool_.blocks();
    blockFirst_.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) {
      blockFirst_[b] = renderables;
      if (blocks[b].cell != UINT32_MAX) renderables += uint32_t(blocks[b].tetCount);
    }
    unsorted_.resize(renderables);
    tetBackBits_.resize(renderables);
    tetTriangles_.resize(renderables);
    classes_.resize(renderables);
    depths_.resize(renderables);
    unclassedTets_.resize(renderables);
    workerCounts_.assign(size_t(threads_->threads()), 0);
    threads_->parallelFor(cellCount, [&](size_t begin, size_t end, int worker) {
      uint64_t drawn = 0;
      for (uint32_t cell = uint32_t(begin); cell < uint32_t(end); ++cell)
        if (wholeIndex_[cell] != UINT32_MAX) drawn += setWholeCell(cell, wholeIndex_[cell], *frame, camera.ortho);
      workerCounts_[size_t(worker)] += drawn;
    });
    otherDrawn_ = std::accumulate(workerCounts_.begin(), workerCounts_.end(), uint64_t(0));
    workerCounts_.assign(size_t(threads_->threads()), 0);
    threads_->parallelFor(blocks.size(), [&](size_t begin, size_t end, int worker) {
      uint64_t exactHere = 0;
      for (size_t b = begin; b < end; ++b) {
        if (blocks[b].cell == UINT32_MAX) continue;
        exactHere += setSplitTetra(blocks[b].cell, blocks[b].tets.data(), blocks[b].tetCount, camera, blockFirst_[b]);
      }
      workerCounts_[size_t(worker)] += exactHere;
    });
    const uint64_t exact = std::accumulate(workerCounts_.begin(), workerCounts_.end(), uint64_t(0));
    lap(&viewParts.records);
    const float nearZ = frame->nearZ;
    // The tetrahedra's depths; those across the near plane (only where a
    // point lies behind it), in renderable order.
    threads_->parallelFor(unsorted_.size() - wholeCells, [&](size_t begin, size_t end, int) {
      for (size_t r = wholeCells + begin; r < wholeCells + end; ++r) {
        const glsl::uvec4& ids = unsorted_[r].pointsLow;
        glsl::vec3 centroid(0.0f);
        int inFront = 0;
        for (int k = 0; k < 4; ++k) {
          const glsl::vec4& p = frame->points[ids[k]];
          inFront += p.z > nearZ;
          centroid += glsl::vec3(p);
        }
        centroid *= 0.25f;
        depths_[r] = inFront == 0 ? std::nanf("") : camera.ortho ? centroid.z : glm::dot(centroid, centroid);
      }
    });
    clipped_.clear();
    if (anyBehind)
      for (size_t r = wholeCells; r < unsorted_.size(); ++r) {
        const glsl::uvec4& ids = unsorted_[r].pointsLow;
        int inFront = 0;
        for (int k = 0; k < 4; ++k) inFront += frame->points[ids[k]].z > nearZ;
        if (inFront > 0 && inFront < 4) clipped_.push_back(uint32_t(r));
      }
    frame->clippedNearPlane = clipped_.size();
    lap(&viewParts.depths);
    const ViewStats& viewStats = view_.stats();
    FrameViewStats& stats = frame->view;
    stats.problemFaces = viewStats.problemFaces;
    stats.problemCells = viewStats.problemCells;
    stats.alwaysSubdivided = viewStats.alwaysSubdivided;
    stats.subdividedCells = pool_.subdividedCount();
    stats.poolCells = unsorted_.size();
    stats.foldConflictCells = viewStats.foldConflictCells;
    stats.subdivided = subdividedThisFrame;
    stats.restored = restoredThisFrame;
    stats.exactArrows = viewStats.exactFallbacks + exact;
    stats.onPlaneArrows = viewStats.onPlane;
    stats.planes = viewStats.planes;
    stats.planesKept = viewStats.planesKept;
    stats.poolAllocations = pool_.allocations();
    frame->viewMs += timer.elapsedMs();

    timer.restart();
    // Perspective: distance to the eye (squared: the same order);
    // orthographic: depth along the view axis. Cells behind the near plane
    // (NaN) sort last and are not drawn.
    frame->sortEdges = frame->cycleBreaks = frame->gapEdges = frame->exteriorFragments = 0;
    part.restart();
    if (sort_ != SortMode::Centroid) {
      // The slots depend on the pool only: those of the cells it changed
      // and of their neighbours are made again.
      updateFaceSlots();
      buildVisibilityGraph(sort_ == SortMode::Mpvonc ? Side::Negative : Side::Positive);
      lap(&parts.graph);
      const uint32_t nodes = uint32_t(unsorted_.size());
      // MPVO's fallback that breaks cycles: the centroid order, made only
      // when a cycle needs it (timed apart from the emission it is made in).
      double centroidMs = 0;
      auto centroidOrder = [&]() {
        Timer centroid;
        sorter_.sortBackToFront(depths_, &fallback_, threads_.get());
        centroidMs = centroid.elapsedMs();
        return std::span<const uint32_t>(fallback_);
      };
      const FallbackOrder fallback = fallbackOrder(centroidOrder);
      MpvoStats stats;
      if (sort_ == SortMode::Sxmpvo) {
        GapSampling sampling;
        sampling.width = camera.width;
        sampling.height = camera.height;
        sampling.ortho = camera.ortho;
        sampling.nearZ = nearZ;
        sampling.tanHalfX = c.tanHalfX;
        sampling.tanHalfY = c.tanHalfY;
        sampling.halfX = c.halfX;
        sampling.halfY = c.halfY;
        const GapStats gapStats = gapBuilder_.build(frame->points, exteriorFaces_, sampling, &gaps_);
        frame->gapEdges = gapStats.gapEdges;
        frame->exteriorFragments = gapStats.fragments;
        mergeGapEdges();
        lap(&parts.gaps);
        stats = mpvo_.sortBackToFront(nodes, mergedOffsets_, mergedEdges_, inDegree_, fallback, &order_);
      } else if (sort_ == SortMode::Mpvo) {
        stats = mpvo_.sortBackToFront(nodes, edgeOffsets_, edges_, inDegree_, fallback, &order_);
      } else {
        // MPVONC's visits: the exterior cells in centroid order (the only
        // cells sorted), then the rest as they come.
        exteriorNodes_.clear();
        exteriorDepths_.clear();
        for (uint32_t r = 0; r < nodes; ++r)
          if (exterior_[r]) {
            exteriorNodes_.push_back(r);
            exteriorDepths_.push_back(depths_[r]);
          }
        sorter_.sortBackToFront(exteriorDepths_, &fallback_);
        for (uint32_t& k : fallback_) k = exteriorNodes_[k];
        lap(&parts.centroid);
        stats = mpvo_.sortNonConvex(nodes, edgeOffsets_, edges_, fallback_, &order_);
      }
      frame->sortEdges = stats.edges;
      frame->cycleBreaks = stats.cycleBreaks;
      lap(&parts.order);
      parts.order -= centroidMs;
      parts.centroid += centroidMs;
    } else {
      sorter_.sortBackToFront(depths_, &order_, threads_.get());
      lap(&parts.centroid);
    }
    frame->sortMs += timer.elapsedMs();
    const size_t marked = problemMode && cycles_ == CycleMode::Split && sort_ != SortMode::Centroid && frame->cycleBreaks > 0 && pass < kCyclePasses
                              ? markCycleCells(wholeCells)
                              : 0;
    if (marked == 0) break;
    frame->view.cycleCells += marked;
  }
  timer.restart();
  // The sort has read the tetrahedra's own faces and arrows (the graph,
  // sxmpvo's exterior faces); only now do the clipped ones become their
  // parts beyond the near plane. A part of a convex cell keeps the cell's
  // place in a visibility order.
  for (uint32_t r : clipped_) clipTetra(r, frame);
  // The drawn cells back to front, as indices into the records; cells
  // behind the near plane (NaN) are left out.
  if (sort_ == SortMode::Centroid) {
    // The centroid order puts them last.
    size_t end = order_.size();
    while (end > 0 && std::isnan(depths_[order_[end - 1]])) --end;
    std::swap(frame->drawn, order_);
    frame->drawn.resize(end);
  } else {
    frame->drawn.clear();
    frame->drawn.reserve(order_.size());
    for (uint32_t r : order_)
      if (!std::isnan(depths_[r])) frame->drawn.push_back(r);
  }
  frame->culledNearPlane = depths_.size() - frame->drawn.size();
  frame->tetrahedralizedCells = 0;
  frame->sortedCells = frame->drawn.size();
  // `faces` asks for the paper's other method (every quadrilateral split,
  // cells whole): its cells keep the general overlay.
  if (byClass_ && mode_ != SubdivideMode::Faces && !glsl::colorPerPixel(int(color))) tetrahedralizeUnclassed(camera, frame);
  frame->otherCells = otherDrawn_;
  frame->constants.cellCount = uint32_t(frame->drawn.size());
  std::swap(frame->records, unsorted_);
  std::swap(frame->tetTriangles, tetTriangles_);
  std::swap(frame->classes, classes_);
  lap(&parts.gather);
  frame->sortMs += timer.elapsedMs();
}

void CellFrameBuilder::tetrahedralizeUnclassed(const Camera& camera, CellFrame* frame) {
  // The tetrahedra are made in renderable order, which reads the cells'
  // data in mesh order (in the sorted order each read was a cache miss at
  // 1 M cells); per whole renderable, its first new record and count are
  // packed (first << 3 | count, count <= 6). The sorted order is then
  // expanded with one read per drawn cell. Cells behind the near plane (NaN
  // depth) are not drawn and get none.
  const uint32_t whole = wholeRenderables_;
  unclassedAt_.resize(whole);
  const uint64_t base = unsorted_.size();
  auto tetsOf = [&](size_t r) { return std::isnan(depths_[r]) ? uint64_t(0) : uint64_t(unclassedTets_[r]); };
  // Packed words only below 2^29 records (checked on the total below;
  // words past it are never read).
  const uint64_t newTets = exclusiveScan(*threads_, whole, &chunkSums_, tetsOf, [&](size_t r, uint64_t at) {
    unclassedAt_[r] = uint32_t((base + at) << 3 | tetsOf(r));
  });
  if (newTets == 0) return;
  CELLPROJ_CHECK(base + newTets < (1u << 29), "too many tetrahedra for one frame: ", base + newTets);
  const uint32_t records = uint32_t(base + newTets);
  unsorted_.resize(records);
  tetBackBits_.resize(records);
  tetTriangles_.resize(records);
  classes_.resize(records);
  depths_.resize(records);
  // Per worker, the cells it cuts (their sum: the frame's unclassed cells).
  workerCounts_.assign(size_t(threads_->threads()), 0);
  threads_->parallelFor(whole, [&](size_t begin, size_t end, int worker) {
    uint64_t cut = 0;
    for (size_t r = begin; r < end; ++r) {
      const uint32_t count = unclassedAt_[r] & 7u, first = unclassedAt_[r] >> 3;
      if (count == 0) continue;
      ++cut;
      const uint32_t cell = wholeCell_[r];
      const CellType type = mesh_.cellTypes[cell];
      const TetSplit& split = splitTable(type, masks_[cell]);
      const SplitLinks& links = splitLinks(type, masks_[cell]);
      const auto ids = mesh_.cellVertices(cell);
      std::array<std::array<uint32_t, 4>, kMaxSplitTets> tets;
      for (uint32_t t = 0; t < count; ++t)
        for (int v = 0; v < 4; ++v) tets[t][v] = ids[split.tets[t][v]];
      setSplitTetra(cell, tets.data(), count, camera, first);
      // Back to front inside the cell: across a shared face, the
      // tetrahedron the eye sees it from outside of comes first (the other
      // lies between it and the eye). A convex cell's split has no cycle;
      // a warped one's is broken at its lowest tetrahedron. The records
      // are then put in that order.
      uint32_t before[kMaxSplitTets] = {};
      for (uint32_t t = 0; t < count; ++t)
        for (int f = 0; f < 4; ++f) {
          const int u = links.tetFace[t][f];
          if (u >= 0 && ((unsorted_[first + t].info.w >> f) & 1u)) before[u] |= 1u << t;
        }
      glsl::CellRecord made[kMaxSplitTets];
      uint8_t back[kMaxSplitTets], triangles[kMaxSplitTets];
      for (uint32_t t = 0; t < count; ++t) {
        made[t] = unsorted_[first + t];
        back[t] = tetBackBits_[first + t];
        triangles[t] = tetTriangles_[first + t];
      }
      uint32_t done = 0;
      for (uint32_t i = 0; i < count; ++i) {
        uint32_t pick = count;
        for (uint32_t t = 0; t < count && pick == count; ++t)
          if (!((done >> t) & 1u) && (before[t] & ~done) == 0) pick = t;
        for (uint32_t t = 0; t < count && pick == count; ++t)
          if (!((done >> t) & 1u)) pick = t;
        done |= 1u << pick;
        unsorted_[first + i] = made[pick];
        tetBackBits_[first + i] = back[pick];
        tetTriangles_[first + i] = triangles[pick];
      }
    }
    workerCounts_[size_t(worker)] += cut;
  });
  const uint64_t unclassed = std::accumulate(workerCounts_.begin(), workerCounts_.end(), uint64_t(0));
  // Each drawn cell's packed word (read once, in the sorted order), then
  // its first slot in the new order.
  const size_t drawnCount = frame->drawn.size();
  unclassedRecords_.resize(drawnCount);
  threads_->parallelFor(drawnCount, [&](size_t begin, size_t end, int) {
    for (size_t k = begin; k < end; ++k) {
      const uint32_t r = frame->drawn[k];
      unclassedRecords_[k] = r < whole ? unclassedAt_[r] : 0u;
    }
  });
  unclassedDrawn_.resize(drawnCount);
  const uint64_t slots = exclusiveScan(
      *threads_, drawnCount, &chunkSums_, [&](size_t k) { return uint64_t(std::max(unclassedRecords_[k] & 7u, 1u)); },
      [&](size_t k, uint64_t at) { unclassedDrawn_[k] = uint32_t(at); });
  expandedDrawn_.resize(slots);
  threads_->parallelFor(drawnCount, [&](size_t begin, size_t end, int) {
    for (size_t k = begin; k < end; ++k) {
      const uint32_t count = unclassedRecords_[k] & 7u, first = unclassedRecords_[k] >> 3;
      uint32_t* out = &expandedDrawn_[unclassedDrawn_[k]];
      if (count == 0) out[0] = frame->drawn[k];
      for (uint32_t i = 0; i < count; ++i) out[i] = first + i;
    }
  });
  std::swap(frame->drawn, expandedDrawn_);
  frame->tetrahedralizedCells = unclassed;
  otherDrawn_ -= unclassed;
}

// subdivide = auto (issue 13 item 4): of the cells `problem` would split
// (wanted_), those whose estimated error whole is smallest stay whole, as
// many as fit share * max_error over the image. A cell kept whole is drawn
// as if convex where a ray crosses it twice (its fold's sliver), and has no
// order with its neighbour across a fold seen from both sides; either way
// what it can change in a pixel is at most its opacity, a = 1 - exp(-tau
// l) (tau: its corners' largest extinction, l: its depth extent), over at
// most its projected box. The estimate is that over the box, times
// kSubdivideTightness, measured like auto_color.h's k.
void CellFrameBuilder::keepCellsWhole(const Camera& camera, double share, CellFrame* frame) {
  autoCells_.clear();
  autoKeys_.clear();
  // screen_ (x / z, y / z; orthographic x, y) to pixels, by the frame's
  // projection (build() has set it).
  const glsl::FrameConstants& c = frame->constants;
  const double toPixelsX = 0.5 * camera.width / double(c.ortho ? c.halfX : c.tanHalfX);
  const double toPixelsY = 0.5 * camera.height / double(c.ortho ? c.halfY : c.tanHalfY);
  for (uint32_t cell = 0; cell < mesh_.cellCount(); ++cell) {
    if (!wanted_[cell]) continue;
    glm::vec2 low(INFINITY), high(-INFINITY);
    float z0 = INFINITY, z1 = -INFINITY, tau = 0;
    for (uint32_t p : mesh_.cellVertices(cell)) {
      low = glm::min(low, screen_[p]);
      high = glm::max(high, screen_[p]);
      z0 = std::min(z0, frame->points[p].z);
      z1 = std::max(z1, frame->points[p].z);
      tau = std::max(tau, p < autoTau_.size() ? autoTau_[p] : INFINITY);
    }
    const double area = double(high.x - low.x) * toPixelsX * double(high.y - low.y) * toPixelsY;
    const double opacity = std::isfinite(tau) ? 1.0 - std::exp(-double(tau) * double(z1 - z0)) : 1.0;
    autoCells_.push_back(cell);
    autoKeys_.push_back(float(kSubdivideTightness * opacity * std::min(area, double(camera.width) * camera.height)));
  }
  const double budget = share * autoMaxError_ * double(camera.width) * double(camera.height);
  const int keep = autoMaxError_ <= 0 ? -1 : budgetKeepBin(autoKeys_, autoKeys_, budget);
  for (size_t k = 0; k < autoCells_.size(); ++k) {
    if (budgetBin(autoKeys_[k]) > keep) continue;
    wanted_[autoCells_[k]] = 0;
    ++frame->view.autoKeptWhole;
    frame->view.autoKeptEstimate += autoKeys_[k];
  }
  frame->view.autoKeptEstimate /= double(camera.width) * double(camera.height);
}

size_t CellFrameBuilder::markCycleCells(size_t wholeCells) {
  // The graph the sort read (mpvonc's is the behind relation: the same
  // components). Whole renderables come first in unsorted_.
  const bool merged = sort_ == SortMode::Sxmpvo;
  components_.find(uint32_t(unsorted_.size()), merged ? mergedOffsets_ : edgeOffsets_, merged ? mergedEdges_ : edges_);
  size_t marked = 0;
  for (uint32_t r = 0; r < wholeCells; ++r) {
    if (components_.size(components_.component(r)) < 2) continue;
    const uint32_t cell = wholeCell_[r];
    marked += !wanted_[cell];
    wanted_[cell] = 1;
  }
  return marked;
}

}  // namespace cellproj
