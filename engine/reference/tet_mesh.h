// The `linear` truth's geometry (DESIGN.md §1): every cell split into
// tetrahedra by the one split table of engine/mesh, with face adjacency and
// the exterior triangles. Flat arrays; built once per mesh.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/math.h"
#include "engine/mesh/mesh.h"

namespace cellproj {

// Local faces of a tetrahedron (a, b, c, d) as VTK orders them, outward for
// a positive tetrahedron; face f is opposite vertex kTetOpposite[f].
constexpr std::array<std::array<uint8_t, 3>, 4> kTetFaces{{{0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 2, 1}}};
constexpr std::array<uint8_t, 4> kTetOpposite{2, 0, 1, 3};

constexpr uint32_t kNoTet = UINT32_MAX;

struct TetMesh {
  std::vector<Vec3> points;                     // the mesh's points, unchanged (world units)
  std::vector<std::array<uint32_t, 4>> tets;    // point ids
  std::vector<uint32_t> parentCells;            // per tet: the mesh cell it came from
  std::vector<std::array<uint32_t, 4>> across;  // per tet and local face: neighbour tet, or kNoTet
  // Exterior triangles: (tet, local face) pairs, outward oriented.
  std::vector<std::array<uint32_t, 2>> exterior;
  uint64_t nonManifoldTriangles = 0;  // triangles met by three or more tets (left as exterior)
};

TetMesh buildTetMesh(const Mesh& mesh);

}  // namespace cellproj
