// Test meshes the generators do not make.
#pragma once

#include "engine/io/generators.h"

namespace cellproj::testing {

// The unit box of cells^3 hexahedra with the linear field
// s = 0.3 x - 0.4 y + 0.8 z (point field "s"), its columns twisted by
// twistDeg about the vertical axis (0: planar faces).
inline LoadedMesh linearBox(std::array<int64_t, 3> cells, double twistDeg = 0.0) {
  BoxParams params;
  params.cells = cells;
  params.gradient = {0.3, -0.4, 0.8};
  params.twistDeg = twistDeg;
  return makeBox(params);
}

// Both meshes in one, b's points moved by `shift`: pieces no face connects
// (a non-convex exterior: MPVO has no edge between them). The meshes must
// carry the same point fields.
inline Mesh joinMeshes(const Mesh& a, const Mesh& b, const Vec3& shift) {
  Mesh joined = a;
  const uint32_t first = uint32_t(joined.points.size());
  for (const Vec3& p : b.points) joined.points.push_back(p + shift);
  for (size_t k = 0; k < joined.pointFields.size(); ++k) {
    const std::vector<double>& values = b.pointFields[k].values;
    joined.pointFields[k].values.insert(joined.pointFields[k].values.end(), values.begin(), values.end());
  }
  for (size_t cell = 0; cell < b.cellCount(); ++cell) {
    joined.cellTypes.push_back(b.cellTypes[cell]);
    for (uint32_t id : b.cellVertices(cell)) joined.connectivity.push_back(id + first);
    joined.cellOffsets.push_back(uint32_t(joined.connectivity.size()));
  }
  return joined;
}

// The box twice, the copy moved by `shift`.
inline Mesh twoDisjointBoxes(const BoxParams& params, const Vec3& shift) {
  const Mesh box = makeBox(params).mesh;
  return joinMeshes(box, box, shift);
}

// A small twisted shell (12 x 8 x 3 hexahedra, warped faces, problem
// cells from the view below) for tests that build many frames.
inline Mesh smallTwistedShell() {
  TwistedShellParams shell;
  shell.cells = {12, 8, 3};
  return makeTwistedShell(shell).mesh;
}

}  // namespace cellproj::testing
