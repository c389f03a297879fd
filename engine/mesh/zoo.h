// The zoo element tables (DESIGN.md §1): local faces with outward
// orientation, local edges, and the consistent split into tetrahedra.
//
// Vertex order is VTK's for every type: tetra (10), hexahedron (12),
// wedge (13), pyramid (14). "Outward" means: seen from outside the cell
// the face's vertices run counter-clockwise (right-hand normal points out).
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace cellproj {

enum class CellType : uint8_t { Tetra = 10, Hexahedron = 12, Wedge = 13, Pyramid = 14 };

const char* cellTypeName(CellType type);
// VTK code to zoo type; false for codes that are not zoo volume cells.
bool zooTypeFromVtk(int vtkType, CellType* type);

struct ZooFace {
  uint8_t vertexCount;  // 3 or 4
  std::array<uint8_t, 4> vertices;
};

struct ZooType {
  CellType type;
  uint8_t vertexCount;
  uint8_t faceCount;
  uint8_t edgeCount;
  uint8_t quadCount;  // quadrilateral faces, numbered in face order
  std::array<ZooFace, 6> faces;
  std::array<std::array<uint8_t, 2>, 12> edges;
  std::array<uint8_t, 6> quadFaces;  // face index of the q-th quadrilateral
};

const ZooType& zoo(CellType type);

constexpr int kMaxCellVertices = 8;
constexpr int kMaxSplitTets = 6;

// A split of a cell into tetrahedra, as local vertex indices. Each
// tetrahedron is positively oriented (tetVolume6 > 0) on the reference
// shape of the type (unit cube, unit prism, unit tetrahedron, square
// pyramid with apex above the base centre).
struct TetSplit {
  uint8_t tetCount = 0;  // 0: no split exists for this diagonal choice
  std::array<std::array<uint8_t, 4>, kMaxSplitTets> tets{};
};

// Bit q of the diagonal mask describes quadrilateral face q of the type
// (ZooType::quadFaces order): 0 = diagonal from face vertex 0 to 2, 1 =
// diagonal from face vertex 1 to 3. The lowest-index rule (DESIGN.md §1,
// paper §2) picks the diagonal that starts at the face vertex with the
// lowest global index; ties (repeated ids) go to the lower face position.
uint32_t diagonalMask(CellType type, std::span<const uint32_t> globalIds);

// The split table: for every diagonal mask a split into the fewest
// tetrahedra (2 pyramid, 3 prism, 5 or 6 hexahedron) whose edges include the
// chosen diagonals, or tetCount 0 where none exists (masks the lowest-index
// rule never produces). Built once, on first use, by an exact-cover search
// over the reference shape; tests/mesh check it exhaustively.
const TetSplit& splitTable(CellType type, uint32_t mask);

// Reference coordinates of the type's local vertices (see TetSplit).
std::span<const std::array<double, 3>> referenceVertices(CellType type);

// Local vertex permutation that mirrors the cell (turns a left-handed
// cell into a right-handed one): newIds[k] = oldIds[mirror[k]].
std::span<const uint8_t> mirrorPermutation(CellType type);

}  // namespace cellproj
