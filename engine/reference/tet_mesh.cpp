#include "engine/reference/tet_mesh.h"

#include "engine/mesh/topology.h"

namespace cellproj {

TetMesh buildTetMesh(const Mesh& mesh) {
  TetMesh result;
  result.points = mesh.points;
  // The tetrahedra as a Mesh of their own, so the face topology code
  // matches their triangles (expected O(n)).
  Mesh tetCells;
  tetCells.points = mesh.points;
  tetCells.pointIdentity = mesh.pointIdentity;
  for (size_t cellIndex = 0; cellIndex < mesh.cellCount(); ++cellIndex) {
    const CellType type = mesh.cellTypes[cellIndex];
    auto ids = mesh.cellVertices(cellIndex);
    const TetSplit& split = splitTable(type, diagonalMask(type, ids));
    for (int t = 0; t < split.tetCount; ++t) {
      std::array<uint32_t, 4> tet{ids[split.tets[t][0]], ids[split.tets[t][1]], ids[split.tets[t][2]],
                                  ids[split.tets[t][3]]};
      result.tets.push_back(tet);
      result.parentCells.push_back(uint32_t(cellIndex));
      tetCells.addCell(CellType::Tetra, tet, uint32_t(cellIndex));
    }
  }
  const FaceTopology topology = buildFaceTopology(tetCells);
  result.across.assign(result.tets.size(), {kNoTet, kNoTet, kNoTet, kNoTet});
  for (const FaceRecord& face : topology.faces) {
    if (face.cellCount == 2) {
      result.across[face.cells[0]][face.localFaces[0]] = face.cells[1];
      result.across[face.cells[1]][face.localFaces[1]] = face.cells[0];
    } else {
      // One tet: exterior. Three or more: non-manifold; the first two
      // found are left unpaired so the walk treats the face as a boundary.
      result.exterior.push_back({face.cells[0], face.localFaces[0]});
      if (face.cellCount > 2) {
        result.exterior.push_back({face.cells[1], face.localFaces[1]});
        ++result.nonManifoldTriangles;
      }
    }
  }
  return result;
}

}  // namespace cellproj
