#include "engine/mesh/topology.h"

#include <algorithm>
#include <array>
#include <unordered_map>

namespace cellproj {

namespace {

struct FaceKey {
  std::array<uint32_t, 4> ids;  // sorted; ids[3] == UINT32_MAX for triangles
  bool operator==(const FaceKey& other) const { return ids == other.ids; }
};

struct FaceKeyHash {
  size_t operator()(const FaceKey& key) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint32_t id : key.ids) {
      h ^= id + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
    }
    return size_t(h ^ (h >> 31));
  }
};

}  // namespace

FaceTopology buildFaceTopology(const Mesh& mesh) {
  FaceTopology topology;
  const size_t cellCount = mesh.cellCount();
  topology.cellFaceOffsets.resize(cellCount + 1);
  topology.cellFaceOffsets[0] = 0;
  for (size_t cellIndex = 0; cellIndex < cellCount; ++cellIndex)
    topology.cellFaceOffsets[cellIndex + 1] = topology.cellFaceOffsets[cellIndex] + zoo(mesh.cellTypes[cellIndex]).faceCount;
  const size_t cellFaceCount = topology.cellFaceOffsets[cellCount];
  topology.cellFaces.resize(cellFaceCount);
  topology.faces.reserve(cellFaceCount / 2 + 16);

  std::unordered_map<FaceKey, uint32_t, FaceKeyHash> lookup;
  lookup.reserve(cellFaceCount / 2 + 16);
  for (size_t cellIndex = 0; cellIndex < cellCount; ++cellIndex) {
    const ZooType& zt = zoo(mesh.cellTypes[cellIndex]);
    auto vertices = mesh.cellVertices(cellIndex);
    for (int localFace = 0; localFace < zt.faceCount; ++localFace) {
      const ZooFace& zf = zt.faces[localFace];
      FaceKey key{{UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX}};
      for (int k = 0; k < zf.vertexCount; ++k) key.ids[k] = mesh.identity(vertices[zf.vertices[k]]);
      // Insertion sort of at most 4 ids (std::sort here trips GCC 12's -Warray-bounds).
      for (int k = 1; k < zf.vertexCount; ++k)
        for (int m = k; m > 0 && key.ids[m - 1] > key.ids[m]; --m) std::swap(key.ids[m - 1], key.ids[m]);
      auto [it, inserted] = lookup.try_emplace(key, uint32_t(topology.faces.size()));
      if (inserted) {
        FaceRecord record;
        record.vertexCount = zf.vertexCount;
        topology.faces.push_back(record);
      }
      FaceRecord& record = topology.faces[it->second];
      if (record.cellCount < 2) {
        record.cells[record.cellCount] = uint32_t(cellIndex);
        record.localFaces[record.cellCount] = uint8_t(localFace);
      }
      ++record.cellCount;
      topology.cellFaces[topology.cellFaceOffsets[cellIndex] + localFace] = it->second;
    }
  }
  // A quadrilateral met by no other quad may be met by two triangles along
  // its lowest-index diagonal (a neighbour reduced to tetrahedra): the two
  // triangles' cells are then its neighbours, and it is not exterior.
  for (size_t cellIndex = 0; cellIndex < cellCount; ++cellIndex) {
    const ZooType& zt = zoo(mesh.cellTypes[cellIndex]);
    auto vertices = mesh.cellVertices(cellIndex);
    for (int localFace = 0; localFace < zt.faceCount; ++localFace) {
      const uint32_t faceIndex = topology.cellFaces[topology.cellFaceOffsets[cellIndex] + localFace];
      const FaceRecord& record = topology.faces[faceIndex];
      if (record.vertexCount != 4 || record.cellCount != 1) continue;
      const ZooFace& zf = zt.faces[localFace];
      int lowest = 0;
      for (int k = 1; k < 4; ++k)
        if (vertices[zf.vertices[k]] < vertices[zf.vertices[lowest]]) lowest = k;
      uint32_t v[4];
      for (int k = 0; k < 4; ++k) v[k] = mesh.identity(vertices[zf.vertices[(lowest + k) % 4]]);
      auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
        FaceKey key{{a, b, c, UINT32_MAX}};
        for (int k = 1; k < 3; ++k)
          for (int m = k; m > 0 && key.ids[m - 1] > key.ids[m]; --m) std::swap(key.ids[m - 1], key.ids[m]);
        auto it = lookup.find(key);
        return it == lookup.end() || topology.faces[it->second].cellCount != 1 ? UINT32_MAX : it->second;
      };
      const uint32_t first = triangle(v[0], v[1], v[2]), second = triangle(v[0], v[2], v[3]);
      if (first == UINT32_MAX || second == UINT32_MAX) {
        // Met along the other diagonal: the two sides do not conform (where
        // the quad is warped, a gap or an overlap between them), so nothing
        // is joined; it is listed for the geometry checks.
        const uint32_t other0 = triangle(v[1], v[2], v[3]), other1 = triangle(v[1], v[3], v[0]);
        if (other0 != UINT32_MAX && other1 != UINT32_MAX) topology.otherDiagonalQuads.push_back({faceIndex, other0, other1});
        continue;
      }
      FaceRecord& quad = topology.faces[faceIndex];
      quad.cells[1] = topology.faces[first].cells[0];
      quad.localFaces[1] = topology.faces[first].localFaces[0];
      quad.cellCount = 2;
      for (uint32_t tri : {first, second}) {
        topology.faces[tri].cells[1] = uint32_t(cellIndex);
        topology.faces[tri].localFaces[1] = uint8_t(localFace);
        topology.faces[tri].cellCount = 2;
      }
      topology.splitQuads.push_back({faceIndex, first, second});
    }
  }
  for (uint32_t faceIndex = 0; faceIndex < topology.faces.size(); ++faceIndex) {
    const FaceRecord& record = topology.faces[faceIndex];
    if (record.cellCount == 1) topology.exteriorFaces.push_back(faceIndex);
    if (record.cellCount > 2) topology.nonManifoldFaces.push_back(faceIndex);
  }
  topology.cellNeighbours.resize(topology.cellFaces.size());
  for (uint32_t cellIndex = 0; cellIndex < cellCount; ++cellIndex)
    for (uint32_t k = topology.cellFaceOffsets[cellIndex]; k < topology.cellFaceOffsets[cellIndex + 1]; ++k) {
      const FaceRecord& face = topology.faces[topology.cellFaces[k]];
      topology.cellNeighbours[k] = face.cellCount != 2      ? kNoCell
                                   : face.cells[0] == cellIndex ? face.cells[1]
                                                                : face.cells[0];
    }
  return topology;
}

}  // namespace cellproj
