// Face topology of a Mesh: every distinct face (by its vertex set) with the
// one or two cells it bounds; exterior faces (one cell) and non-manifold
// faces (three or more) are listed, never dropped. Built in expected O(n)
// with a hash table keyed on the sorted vertex ids.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/mesh/mesh.h"

namespace cellproj {

constexpr uint32_t kNoCell = UINT32_MAX;

struct FaceRecord {
  uint32_t cells[2] = {kNoCell, kNoCell};  // cells[0] < cells[1] (cell index); kNoCell for none
  uint8_t localFaces[2] = {0, 0};          // the face's index in each cell's zoo table
  uint8_t vertexCount = 0;                 // 3 or 4
  uint32_t cellCount = 0;                  // how many cell faces match; > 2 is non-manifold
};

struct FaceTopology {
  std::vector<FaceRecord> faces;
  std::vector<uint32_t> cellFaceOffsets;  // per cell, into cellFaces; cellCount() + 1 entries
  std::vector<uint32_t> cellFaces;        // face index of each (cell, local face)
  std::vector<uint32_t> exteriorFaces;    // faces bounding exactly one cell
  std::vector<uint32_t> nonManifoldFaces;  // faces matched by three or more cells
  // Quadrilaterals matched by the two triangles of their lowest-index
  // diagonal (quad face, triangle face, triangle face): a neighbour that was
  // reduced to tetrahedra. All three count as interior, each pointing at the
  // cell of the other side (for the quad, the first triangle's cell).
  std::vector<std::array<uint32_t, 3>> splitQuads;
  // Quadrilaterals met instead by two triangles along their other diagonal
  // (the same three ids): incompatible splits, left exterior on both sides.
  std::vector<std::array<uint32_t, 3>> otherDiagonalQuads;
  // Per (cell, local face), as cellFaces: the cell across, or kNoCell. Kept
  // flat rather than read through the face records (16 bytes a face, read
  // at random by the frame's records: 45 MB at 931,000 cells, and the
  // records went 32 -> 25 ms a frame on 2 threads without them).
  std::vector<uint32_t> cellNeighbours;

  uint32_t faceOf(uint32_t cellIndex, int localFace) const { return cellFaces[cellFaceOffsets[cellIndex] + localFace]; }
  // The cell across `localFace` of `cellIndex`, or kNoCell.
  uint32_t neighbour(uint32_t cellIndex, int localFace) const {
    return cellNeighbours[cellFaceOffsets[cellIndex] + uint32_t(localFace)];
  }
};

FaceTopology buildFaceTopology(const Mesh& mesh);

// A quad's corners in a canonical order (from its lowest id, towards the
// lower of that vertex's neighbours): both cells of the face list them
// alike, so whatever they compute from them agrees bit for bit.
inline std::array<uint32_t, 4> canonicalQuad(std::array<uint32_t, 4> ids) {
  int start = 0;
  for (int k = 1; k < 4; ++k)
    if (ids[k] < ids[start]) start = k;
  const bool forward = ids[(start + 1) % 4] < ids[(start + 3) % 4];
  std::array<uint32_t, 4> ordered;
  for (int k = 0; k < 4; ++k) ordered[k] = ids[forward ? (start + k) % 4 : (start + 4 - k) % 4];
  return ordered;
}

}  // namespace cellproj
