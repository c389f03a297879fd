// Test meshes the generators do not make.
#pragma once

#include "engine/io/generators.h"

namespace cellproj::testing {

// The box twice, the copy moved by `shift`: two pieces no face connects
// (a non-convex exterior: MPVO has no edge between them).
inline Mesh twoDisjointBoxes(const BoxParams& params, const Vec3& shift) {
  const LoadedMesh box = makeBox(params);
  Mesh two = box.mesh;
  const uint32_t first = uint32_t(two.points.size());
  for (const Vec3& p : box.mesh.points) two.points.push_back(p + shift);
  for (auto& field : two.pointFields) {
    const std::vector<double> values = field.values;
    field.values.insert(field.values.end(), values.begin(), values.end());
  }
  for (size_t cell = 0; cell < box.mesh.cellCount(); ++cell) {
    two.cellTypes.push_back(box.mesh.cellTypes[cell]);
    for (uint32_t id : box.mesh.cellVertices(cell)) two.connectivity.push_back(id + first);
    two.cellOffsets.push_back(uint32_t(two.connectivity.size()));
  }
  return two;
}

}  // namespace cellproj::testing
