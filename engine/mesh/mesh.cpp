#include "engine/mesh/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "engine/core/error.h"

namespace cellproj {

void Mesh::addCell(CellType type, std::span<const uint32_t> vertexIds, uint32_t sourceCell) {
  cellTypes.push_back(type);
  connectivity.insert(connectivity.end(), vertexIds.begin(), vertexIds.end());
  cellOffsets.push_back(uint32_t(connectivity.size()));
  sourceCells.push_back(sourceCell);
}

const FieldArray* Mesh::findPointField(std::string_view name) const {
  for (const FieldArray& field : pointFields)
    if (field.name == name) return &field;
  return nullptr;
}

std::string Mesh::pointFieldNames() const {
  std::string names;
  for (const FieldArray& field : pointFields) names += (names.empty() ? "" : ", ") + field.name;
  return names.empty() ? "none" : names;
}

double Mesh::longestCellDiagonal() const {
  double longest = 0;
  for (size_t cellIndex = 0; cellIndex < cellCount(); ++cellIndex) {
    Vec3 low(std::numeric_limits<double>::infinity()), high(-std::numeric_limits<double>::infinity());
    for (uint32_t pointIndex : cellVertices(cellIndex)) {
      low = glm::min(low, points[pointIndex]);
      high = glm::max(high, points[pointIndex]);
    }
    longest = std::max(longest, glm::length(high - low));
  }
  return longest;
}

size_t Mesh::countCells(CellType type) const { return size_t(std::count(cellTypes.begin(), cellTypes.end(), type)); }

std::vector<double> scalarFromField(const FieldArray& field, int component) {
  const size_t count = field.values.size() / size_t(field.components);
  std::vector<double> out(count);
  if (field.components == 1) return field.values;
  for (size_t pointIndex = 0; pointIndex < count; ++pointIndex) {
    const double* v = &field.values[pointIndex * field.components];
    if (component < 0) {
      double sum = 0.0;
      for (int c = 0; c < field.components; ++c) sum += v[c] * v[c];
      out[pointIndex] = std::sqrt(sum);
    } else {
      out[pointIndex] = v[std::min(component, field.components - 1)];
    }
  }
  return out;
}

uint64_t AssemblyStats::skippedTotal() const {
  uint64_t total = 0;
  for (auto& [reason, count] : skipped) total += count;
  return total;
}

std::string Place::str() const { return std::string(unit) + " " + std::to_string(value); }

namespace {

const char* vtkTypeName(int vtkType) {
  switch (vtkType) {
    case 0: return "VTK_EMPTY_CELL";
    case 1: return "VTK_VERTEX";
    case 2: return "VTK_POLY_VERTEX";
    case 3: return "VTK_LINE";
    case 4: return "VTK_POLY_LINE";
    case 5: return "VTK_TRIANGLE";
    case 6: return "VTK_TRIANGLE_STRIP";
    case 7: return "VTK_POLYGON";
    case 8: return "VTK_PIXEL";
    case 9: return "VTK_QUAD";
    case 15: return "VTK_PENTAGONAL_PRISM";
    case 16: return "VTK_HEXAGONAL_PRISM";
    case 41: return "VTK_CONVEX_POINT_SET";
    case 42: return "VTK_POLYHEDRON";
    default: break;
  }
  if (vtkType >= 21 && vtkType <= 37) return "VTK_QUADRATIC";
  if ((vtkType >= 51 && vtkType <= 56) || (vtkType >= 60 && vtkType <= 81)) return "VTK_HIGHER_ORDER";
  return nullptr;
}

// The VTK volume cells of higher order whose first ids are the corners of
// a zoo cell in its own order (VTK's quadratic, bi- and triquadratic,
// Lagrange and Bezier cells all list their corners first): that type and
// the VTK name; false for every other code.
bool higherOrderCorners(int vtkType, CellType* type, const char** name) {
  struct Entry {
    int code;
    CellType type;
    const char* name;
  };
  static constexpr Entry kEntries[] = {
      {24, CellType::Tetra, "VTK_QUADRATIC_TETRA"},
      {25, CellType::Hexahedron, "VTK_QUADRATIC_HEXAHEDRON"},
      {26, CellType::Wedge, "VTK_QUADRATIC_WEDGE"},
      {27, CellType::Pyramid, "VTK_QUADRATIC_PYRAMID"},
      {29, CellType::Hexahedron, "VTK_TRIQUADRATIC_HEXAHEDRON"},
      {31, CellType::Wedge, "VTK_QUADRATIC_LINEAR_WEDGE"},
      {32, CellType::Wedge, "VTK_BIQUADRATIC_QUADRATIC_WEDGE"},
      {33, CellType::Hexahedron, "VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON"},
      {37, CellType::Pyramid, "VTK_TRIQUADRATIC_PYRAMID"},
      {71, CellType::Tetra, "VTK_LAGRANGE_TETRAHEDRON"},
      {72, CellType::Hexahedron, "VTK_LAGRANGE_HEXAHEDRON"},
      {73, CellType::Wedge, "VTK_LAGRANGE_WEDGE"},
      {74, CellType::Pyramid, "VTK_LAGRANGE_PYRAMID"},
      {78, CellType::Tetra, "VTK_BEZIER_TETRAHEDRON"},
      {79, CellType::Hexahedron, "VTK_BEZIER_HEXAHEDRON"},
      {80, CellType::Wedge, "VTK_BEZIER_WEDGE"},
      {81, CellType::Pyramid, "VTK_BEZIER_PYRAMID"},
  };
  for (const Entry& e : kEntries)
    if (e.code == vtkType) {
      *type = e.type;
      *name = e.name;
      return true;
    }
  return false;
}

// Signed volume (times 6) of a zoo cell: the sum over its consistent split.
double cellVolume6(CellType type, const uint32_t* ids, const std::vector<Vec3>& points) {
  const ZooType& zt = zoo(type);
  const TetSplit& split = splitTable(type, diagonalMask(type, {ids, zt.vertexCount}));
  double volume = 0.0;
  for (int t = 0; t < split.tetCount; ++t) {
    auto& tet = split.tets[t];
    volume += tetVolume6(points[ids[tet[0]]], points[ids[tet[1]]], points[ids[tet[2]]], points[ids[tet[3]]]);
  }
  return volume;
}

// The faces of a degenerate cell after repeated ids are merged: faces with
// fewer than three distinct vertices vanish.
struct CollapsedFace {
  int count = 0;
  std::array<uint32_t, 4> ids{};
};

int collapsedFaces(CellType type, const uint32_t* ids, std::array<CollapsedFace, 6>& out) {
  const ZooType& zt = zoo(type);
  int faceCount = 0;
  for (int f = 0; f < zt.faceCount; ++f) {
    CollapsedFace face;
    const ZooFace& zf = zt.faces[f];
    for (int k = 0; k < zf.vertexCount; ++k) {
      uint32_t id = ids[zf.vertices[k]];
      if (face.count > 0 && face.ids[face.count - 1] == id) continue;
      face.ids[face.count++] = id;
    }
    if (face.count > 1 && face.ids[face.count - 1] == face.ids[0]) --face.count;
    // A face like (a, b, a, c) is not a polygon: treat it as vanished.
    bool repeated = false;
    for (int a = 0; a < face.count; ++a)
      for (int b = a + 1; b < face.count; ++b) repeated |= face.ids[a] == face.ids[b];
    if (face.count >= 3 && !repeated) out[faceCount++] = face;
  }
  return faceCount;
}

}  // namespace

bool isKnownVtkCellType(int vtkType) {
  CellType type;
  return vtkType == 11 || zooTypeFromVtk(vtkType, &type) || vtkTypeName(vtkType) != nullptr;
}

void MeshAssembler::setPoints(std::vector<Vec3> points, Place where) {
  for (size_t pointIndex = 0; pointIndex < points.size(); ++pointIndex) {
    const Vec3& p = points[pointIndex];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(file_, where.str(), concat("point ", pointIndex, " has a non-finite coordinate (", p.x, ", ",
                                                  p.y, ", ", p.z, ")"));
  }
  points_ = std::move(points);
  havePoints_ = true;
  // Points at bit-identical positions (a curvilinear grid's zero-length
  // edges, block seams, pieces of a multi-piece file) are welded: every cell
  // refers to the lowest id of the group, so the cells around a collapsed
  // edge agree and become the zoo type they really are.
  struct PositionHash {
    size_t operator()(const Vec3& p) const {
      uint64_t h = 0x9E3779B97F4A7C15ull;
      for (int axis = 0; axis < 3; ++axis) {
        uint64_t bits;
        const double value = p[axis] + 0.0;  // -0.0 and 0.0 are one position
        std::memcpy(&bits, &value, sizeof bits);
        h = (h ^ bits) * 0xBF58476D1CE4E5B9ull;
        h ^= h >> 29;
      }
      return size_t(h);
    }
  };
  std::unordered_map<Vec3, uint32_t, PositionHash> firstAt;
  firstAt.reserve(points_.size());
  representative_.resize(points_.size());
  for (size_t pointIndex = 0; pointIndex < points_.size(); ++pointIndex) {
    auto [it, inserted] = firstAt.try_emplace(points_[pointIndex], uint32_t(pointIndex));
    representative_[pointIndex] = it->second;
    stats_.weldedPoints += !inserted;
  }
  stats_.filePoints = points_.size();
}

void MeshAssembler::skipCell(const std::string& reason) {
  ++stats_.skipped[reason];
  ++stats_.fileCells;
}

void MeshAssembler::addVtkCell(int vtkType, std::span<const int64_t> ids, Place where) {
  if (!havePoints_) throw InputError(file_, where.str(), "cells come before the points they refer to");
  CellType type;
  // VTK_VOXEL (11): an axis-aligned hexahedron with its vertices in lexicographic order.
  const bool voxel = vtkType == 11;
  const char* higherOrder = nullptr;
  if (!voxel && !zooTypeFromVtk(vtkType, &type) && !higherOrderCorners(vtkType, &type, &higherOrder)) {
    const char* name = vtkTypeName(vtkType);
    if (!name) throw InputError(file_, where.str(), concat("unknown cell type ", vtkType));
    for (int64_t id : ids)
      if (id < 0 || uint64_t(id) >= points_.size())
        throw InputError(file_, where.str(), concat("vertex id ", id, " out of range [0, ", points_.size(), ")"));
    skipCell(name);
    return;
  }
  if (voxel) type = CellType::Hexahedron;
  const int expected = zoo(type).vertexCount;
  // A higher-order cell, or a linear one listing more ids than its corners
  // (the quadratic nodes after them, as some FEA exports write), is read as
  // its corners, as VTK and ParaView read them, and counted.
  if (int64_t(ids.size()) < expected || (int64_t(ids.size()) > expected && voxel))
    throw InputError(file_, where.str(),
                     concat(higherOrder ? higherOrder : cellTypeName(type), " cell with ", ids.size(),
                            " vertex ids (expected ", higherOrder ? "at least " : "", expected, ")"));
  // Every id is checked, the extra ones too (addCornerCell checks the corners).
  for (int64_t id : ids)
    if (id < 0 || uint64_t(id) >= points_.size())
      throw InputError(file_, where.str(), concat("vertex id ", id, " out of range [0, ", points_.size(), ")"));
  if (!higherOrder && int64_t(ids.size()) > expected) ++stats_.extraIds[cellTypeName(type)];
  if (voxel) {
    const int64_t hex[8] = {ids[0], ids[1], ids[3], ids[2], ids[4], ids[5], ids[7], ids[6]};
    addCornerCell(type, hex, "", where);
  } else {
    addCornerCell(type, ids.first(size_t(expected)), higherOrder ? higherOrder : "", where);
  }
}

void MeshAssembler::addCornerCell(CellType type, std::span<const int64_t> corners, const std::string& higherOrder,
                                  Place where) {
  if (!havePoints_) throw InputError(file_, where.str(), "cells come before the points they refer to");
  const int expected = zoo(type).vertexCount;
  CELLPROJ_CHECK(int64_t(corners.size()) == expected, "addCornerCell takes the corners only");
  std::array<uint32_t, kMaxCellVertices> local{};
  for (int k = 0; k < expected; ++k) {
    const int64_t id = corners[k];
    if (id < 0 || uint64_t(id) >= points_.size())
      throw InputError(file_, where.str(), concat("vertex id ", id, " out of range [0, ", points_.size(), ")"));
    local[k] = uint32_t(id);
  }
  if (!higherOrder.empty()) ++stats_.readAsCorners[higherOrder];
  const uint32_t sourceCell = uint32_t(stats_.fileCells++);
  addZooCell(type, local.data(), sourceCell);
}

void MeshAssembler::addStructuredBlock(const int64_t dims[3], uint64_t firstPoint, std::span<const uint8_t> keep,
                                       const std::string& reason) {
  const int64_t ni = dims[0], nj = dims[1], nk = dims[2];
  CELLPROJ_CHECK(firstPoint + uint64_t(ni * nj * nk) <= points_.size(), "structured block beyond the points");
  const int64_t ci = std::max<int64_t>(ni - 1, 0), cj = std::max<int64_t>(nj - 1, 0), ck = std::max<int64_t>(nk - 1, 0);
  auto point = [&](int64_t i, int64_t j, int64_t k) { return uint32_t(firstPoint + uint64_t(i + ni * (j + nj * k))); };
  int64_t cellInBlock = 0;
  for (int64_t k = 0; k < ck; ++k)
    for (int64_t j = 0; j < cj; ++j)
      for (int64_t i = 0; i < ci; ++i, ++cellInBlock) {
        if (!keep.empty() && !keep[size_t(cellInBlock)]) {
          skipCell(reason);
          continue;
        }
        uint32_t ids[8] = {point(i, j, k),         point(i + 1, j, k),     point(i + 1, j + 1, k),
                           point(i, j + 1, k),     point(i, j, k + 1),     point(i + 1, j, k + 1),
                           point(i + 1, j + 1, k + 1), point(i, j + 1, k + 1)};
        const uint32_t sourceCell = uint32_t(stats_.fileCells++);
        addZooCell(CellType::Hexahedron, ids, sourceCell);
      }
}

void MeshAssembler::addZooCell(CellType type, const uint32_t* fileIds, uint32_t sourceCell) {
  const ZooType& zt = zoo(type);
  const int n = zt.vertexCount;
  // Coincident points are one vertex (see setPoints).
  uint32_t merged[kMaxCellVertices];
  for (int k = 0; k < n; ++k) merged[k] = representative_[fileIds[k]];
  const uint32_t* ids = merged;
  std::array<uint32_t, kMaxCellVertices> sorted{};
  // Sorted distinct ids (insertion sort: at most 8).
  int distinct = 0;
  for (int k = 0; k < n; ++k) {
    int at = distinct;
    while (at > 0 && sorted[at - 1] > ids[k]) --at;
    if (at > 0 && sorted[at - 1] == ids[k]) continue;
    for (int m = distinct; m > at; --m) sorted[m] = sorted[m - 1];
    sorted[at] = ids[k];
    ++distinct;
  }

  auto emit = [&](CellType emitType, std::array<uint32_t, kMaxCellVertices> cell) {
    const int count = zoo(emitType).vertexCount;
    double volume = cellVolume6(emitType, cell.data(), points_);
    if (volume < 0) {
      auto mirror = mirrorPermutation(emitType);
      std::array<uint32_t, kMaxCellVertices> mirrored{};
      for (int k = 0; k < count; ++k) mirrored[k] = cell[mirror[k]];
      cell = mirrored;
      ++stats_.reoriented;
    }
    mesh_.addCell(emitType, {cell.data(), size_t(count)}, sourceCell);
  };

  if (distinct == n) {
    std::array<uint32_t, kMaxCellVertices> cell{};
    std::copy(ids, ids + n, cell.begin());
    emit(type, cell);
    return;
  }
  if (distinct < 4) {
    ++stats_.droppedFlat;
    return;
  }
  // Degenerate: classify the polyhedron left after merging repeated ids.
  std::array<CollapsedFace, 6> faces;
  const int faceCount = collapsedFaces(type, ids, faces);
  int triangles = 0, quads = 0;
  for (int f = 0; f < faceCount; ++f) {
    if (faces[f].count == 3)
      ++triangles;
    else
      ++quads;
  }
  const std::string from = cellTypeName(type);
  auto remaining = [&](auto isUsed) {
    for (int k = 0; k < distinct; ++k)
      if (!isUsed(sorted[k])) return sorted[k];
    return sorted[0];
  };
  std::array<uint32_t, kMaxCellVertices> cell{};
  if (distinct == 4 && faceCount == 4 && triangles == 4) {
    // Outward (a, b, c) is VTK's face {0, 2, 1}.
    const auto& f = faces[0];
    uint32_t apex = remaining([&](uint32_t id) { return id == f.ids[0] || id == f.ids[1] || id == f.ids[2]; });
    cell = {f.ids[0], f.ids[2], f.ids[1], apex};
    ++stats_.reduced[from + "->tetra"];
    emit(CellType::Tetra, cell);
    return;
  }
  if (distinct == 5 && faceCount == 5 && quads == 1 && triangles == 4) {
    const CollapsedFace* base = nullptr;
    for (int f = 0; f < faceCount; ++f)
      if (faces[f].count == 4) base = &faces[f];
    uint32_t apex = remaining([&](uint32_t id) { return std::find(base->ids.begin(), base->ids.end(), id) != base->ids.end(); });
    // Outward (a, b, c, d) is VTK's base {0, 3, 2, 1}.
    cell = {base->ids[0], base->ids[3], base->ids[2], base->ids[1], apex};
    ++stats_.reduced[from + "->pyramid"];
    emit(CellType::Pyramid, cell);
    return;
  }
  if (distinct == 6 && faceCount == 5 && quads == 3 && triangles == 2) {
    const CollapsedFace* tri[2] = {nullptr, nullptr};
    for (int f = 0; f < faceCount; ++f)
      if (faces[f].count == 3) tri[tri[0] ? 1 : 0] = &faces[f];
    // Outward (a, b, c) is VTK's {0, 1, 2}; partners across the quads.
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      uint32_t v = tri[0]->ids[k];
      cell[k] = v;
      uint32_t partner = UINT32_MAX;
      for (int f = 0; f < faceCount; ++f) {
        if (faces[f].count != 4) continue;
        for (int e = 0; e < 4; ++e) {
          uint32_t a = faces[f].ids[e], b = faces[f].ids[(e + 1) % 4];
          uint32_t other = a == v ? b : (b == v ? a : UINT32_MAX);
          if (other != UINT32_MAX && std::find(tri[1]->ids.begin(), tri[1]->ids.begin() + 3, other) != tri[1]->ids.begin() + 3)
            partner = other;
        }
      }
      ok = partner != UINT32_MAX;
      cell[3 + k] = partner;
    }
    if (ok) {
      ++stats_.reduced[from + "->wedge"];
      emit(CellType::Wedge, cell);
      return;
    }
  }
  // Not a zoo shape (e.g. a hexahedron with one collapsed edge): the
  // consistent split, minus the tetrahedra that collapsed to nothing. The
  // quads that survive keep the lowest-index diagonal, so neighbours agree.
  const TetSplit& split = splitTable(type, diagonalMask(type, {ids, size_t(n)}));
  int emitted = 0;
  for (int t = 0; t < split.tetCount; ++t) {
    std::array<uint32_t, kMaxCellVertices> tet{ids[split.tets[t][0]], ids[split.tets[t][1]], ids[split.tets[t][2]],
                                               ids[split.tets[t][3]]};
    bool flat = tet[0] == tet[1] || tet[0] == tet[2] || tet[0] == tet[3] || tet[1] == tet[2] || tet[1] == tet[3] ||
                tet[2] == tet[3];
    if (flat) continue;
    emit(CellType::Tetra, tet);
    ++emitted;
  }
  if (emitted == 0)
    ++stats_.droppedFlat;
  else
    ++stats_.reduced[from + "->tetras"];
}

void MeshAssembler::addPointField(FieldArray field, Place where) {
  if (field.components < 1 || field.values.size() != points_.size() * size_t(field.components))
    throw InputError(file_, where.str(), concat("point field '", field.name, "' has ", field.values.size(),
                                                " values for ", points_.size(), " points"));
  mesh_.pointFields.push_back(std::move(field));
}

void MeshAssembler::addCellField(FieldArray field, Place where) {
  if (field.components < 1 || field.values.size() != stats_.fileCells * size_t(field.components))
    throw InputError(file_, where.str(), concat("cell field '", field.name, "' has ", field.values.size(),
                                                " values for ", stats_.fileCells, " cells"));
  cellFields_.push_back(std::move(field));
}

Mesh MeshAssembler::finish(AssemblyStats* stats) {
  mesh_.points = std::move(points_);
  // Cell data to point data: each point takes the mean over the volume
  // cells that use it (as VTK's vtkCellDataToPointData); unused points 0.
  if (!cellFields_.empty()) {
    // A cell without a value (NaN: an Exodus block the variable is not
    // defined on, a SILO block without it) does not count; a point only
    // such cells use is NaN (so loadSceneMesh leaves them out when the
    // field is rendered).
    std::vector<uint8_t> used(mesh_.points.size(), 0);
    for (uint32_t id : mesh_.connectivity) used[id] = 1;
    std::vector<uint32_t> useCount(mesh_.points.size());
    for (FieldArray& cellField : cellFields_) {
      const int nc = cellField.components;
      FieldArray pointField{cellField.name, nc, std::vector<double>(mesh_.points.size() * nc, 0.0)};
      std::fill(useCount.begin(), useCount.end(), 0u);
      for (size_t cellIndex = 0; cellIndex < mesh_.cellCount(); ++cellIndex) {
        const double* value = &cellField.values[size_t(mesh_.sourceCells[cellIndex]) * nc];
        bool finite = true;
        for (int c = 0; c < nc; ++c) finite &= std::isfinite(value[c]);
        if (!finite) continue;
        for (uint32_t pointIndex : mesh_.cellVertices(cellIndex)) {
          ++useCount[pointIndex];
          for (int c = 0; c < nc; ++c) pointField.values[size_t(pointIndex) * nc + c] += value[c];
        }
      }
      for (size_t pointIndex = 0; pointIndex < mesh_.points.size(); ++pointIndex)
        for (int c = 0; c < nc; ++c)
          pointField.values[pointIndex * nc + c] =
              useCount[pointIndex] ? pointField.values[pointIndex * nc + c] / double(useCount[pointIndex])
                                   : used[pointIndex] ? std::numeric_limits<double>::quiet_NaN() : 0.0;
      // A point field of the same name wins; the cell field is kept under its own name otherwise.
      if (!mesh_.findPointField(pointField.name)) mesh_.pointFields.push_back(std::move(pointField));
    }
  }
  mesh_.cellFields = std::move(cellFields_);
  if (stats) *stats = stats_;
  return std::move(mesh_);
}

}  // namespace cellproj
