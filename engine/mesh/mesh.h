// Mesh: the unstructured mesh every part of cellproj works on.
//
// Flat arrays, no per-cell objects: points in world units (double), cells as
// a type array plus offsets into one connectivity array (VTK's layout), and
// named point fields. Every cell is a positively oriented zoo element
// (engine/mesh/zoo.h) with distinct vertex ids; MeshAssembler makes it so.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/math.h"
#include "engine/mesh/zoo.h"

namespace cellproj {

// A named array of `components` values per point (or per file cell, before
// it is averaged to points). values.size() == count * components.
struct FieldArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

class Mesh {
 public:
  std::vector<Vec3> points;
  std::vector<FieldArray> pointFields;
  std::vector<CellType> cellTypes;
  std::vector<uint32_t> cellOffsets{0};  // cellCount() + 1 entries into connectivity
  std::vector<uint32_t> connectivity;    // point indices, VTK local order
  std::vector<uint32_t> sourceCells;     // per cell: index of the file cell it came from
  // Cell fields as the file gives them, per file cell (index them by
  // sourceCells); the assembler also averages each to a point field.
  std::vector<FieldArray> cellFields;
  // Per point: the point that stands for it in the topology, when points
  // were copied so that each cell holds values of its own (scene key
  // mesh.cell_data = "constant": every cell corner a copy). Copies of one
  // point stand for the first of them, and copies are numbered in the
  // order of the points they copy, so that the ids of one cell's corners
  // compare as before (diagonalMask, canonicalQuad). Empty: each point
  // stands for itself. Faces match, and edges join, by these ids.
  std::vector<uint32_t> pointIdentity;

  size_t cellCount() const { return cellTypes.size(); }
  uint32_t identity(uint32_t point) const { return pointIdentity.empty() ? point : pointIdentity[point]; }
  size_t pointCount() const { return points.size(); }
  std::span<const uint32_t> cellVertices(size_t cellIndex) const {
    return {connectivity.data() + cellOffsets[cellIndex], cellOffsets[cellIndex + 1] - cellOffsets[cellIndex]};
  }
  void addCell(CellType type, std::span<const uint32_t> vertexIds, uint32_t sourceCell);
  const FieldArray* findPointField(std::string_view name) const;
  // The point field a scene's `mesh.field` names: `name`, or with an empty
  // name the first one; nullptr for none.
  const FieldArray* pointFieldOrFirst(std::string_view name) const {
    return name.empty() ? (pointFields.empty() ? nullptr : &pointFields.front()) : findPointField(name);
  }
  // "a, b, c", or "none": the point fields' names, for messages.
  std::string pointFieldNames() const;
  size_t countCells(CellType type) const;
  // The largest cell's bounding-box diagonal (world units): no straight
  // segment inside one cell is longer. 0 for a mesh without cells.
  double longestCellDiagonal() const;
};

// One scalar per point from a field: component -1 is the magnitude of a
// vector field (DESIGN.md §5 `component = "magnitude"`), otherwise that
// component. A one-component field ignores `component`.
std::vector<double> scalarFromField(const FieldArray& field, int component);

// True for VTK cell type codes VTK defines (volume or not); false for
// codes no VTK version uses, which are bad input.
bool isKnownVtkCellType(int vtkType);

// What assembling a mesh from a file did to its cells.
struct AssemblyStats {
  uint64_t fileCells = 0;                  // cells as the file lists them
  uint64_t filePoints = 0;
  std::map<std::string, uint64_t> skipped;  // reason -> count ("VTK_LINE", "blanked", "hidden", ...)
  std::map<std::string, uint64_t> reduced;  // "hexahedron->wedge" -> count of degenerate cells reduced
  uint64_t droppedFlat = 0;                 // degenerate cells with fewer than 4 distinct vertices or no volume
  uint64_t reoriented = 0;                  // left-handed cells reordered
  // Higher-order cells read as their corners (VTK name -> count), and
  // linear cells that listed more ids than their corners, read as the
  // first ones (zoo name -> count).
  std::map<std::string, uint64_t> readAsCorners, extraIds;
  // Cells with a NaN (or infinite) scalar of the scene's field at a corner,
  // left out (engine/io/scene.h loadSceneMesh: for the GPU path and both
  // truths alike).
  uint64_t droppedNonFinite = 0;
  uint64_t weldedPoints = 0;                // points at the position of a lower-numbered point, merged into it

  uint64_t skippedTotal() const;
};

// Where in a file a cell came from, for messages ("line 12", "byte 400",
// "cell 17"); unit must outlive the call.
struct Place {
  const char* unit;
  uint64_t value;
  std::string str() const;
};

// Turns the cells of a file into a Mesh: checks vertex ids, skips cells a
// volume renderer cannot use (counted), reduces degenerate cells (repeated
// vertex ids) to the zoo type they really are, and reorders left-handed
// cells. Cell fields given here are averaged to the points at finish().
class MeshAssembler {
 public:
  explicit MeshAssembler(std::string fileName) : file_(std::move(fileName)) {}

  // Points must come before cells; non-finite coordinates are an InputError.
  // Coincident points are welded for the cells (stats.weldedPoints); the
  // point array and its fields are kept as the file has them.
  void setPoints(std::vector<Vec3> points, Place where);
  // A cell as the file gives it. Ids are checked against the point count
  // (InputError naming `where`); unknown VTK codes are an InputError;
  // known non-volume codes (vertex, line, polygon, quadratic, ...) are
  // skipped and counted.
  void addVtkCell(int vtkType, std::span<const int64_t> ids, Place where);
  // A zoo cell given by its corners in VTK's order (readers of formats
  // that are not VTK's map their node orders first); `higherOrder`, when
  // not empty, names the file's element type the corners were taken from
  // (counted in stats.readAsCorners). Ids are checked as for addVtkCell.
  void addCornerCell(CellType type, std::span<const int64_t> corners, const std::string& higherOrder, Place where);
  // A cell the reader leaves out on purpose (blanked, hidden): still a file cell.
  void skipCell(const std::string& reason);
  // Hexahedra of a structured block of dims[0] x dims[1] x dims[2] points
  // starting at point `firstPoint`, i fastest. `keep` may be empty, or holds
  // one byte per cell of the block (0 = leave the cell out as `reason`).
  void addStructuredBlock(const int64_t dims[3], uint64_t firstPoint, std::span<const uint8_t> keep,
                          const std::string& reason);
  void addPointField(FieldArray field, Place where);
  // values per file cell, in the order the file lists its cells.
  void addCellField(FieldArray field, Place where);

  uint64_t fileCells() const { return stats_.fileCells; }
  uint64_t pointCount() const { return points_.size(); }
  const std::string& file() const { return file_; }

  Mesh finish(AssemblyStats* stats);

 private:
  void addZooCell(CellType type, const uint32_t* fileIds, uint32_t sourceCell);

  std::string file_;
  std::vector<Vec3> points_;
  std::vector<uint32_t> representative_;  // per point: lowest id at the same position
  bool havePoints_ = false;
  Mesh mesh_;
  std::vector<FieldArray> cellFields_;
  AssemblyStats stats_;
};

}  // namespace cellproj
