// The CPU half of a frame (DESIGN.md §2 steps 1-3): camera-space points
// (relative to the eye in double, then float), the arrow of every face the
// projection uses, the back-to-front order, and the records the compute
// stage reads. O(points + cells) per frame; no allocation once the buffers
// have grown.
//
// Faces: triangles as they are. A quadrilateral takes part whole when the
// eye is on the same side of both halves of its lowest-index diagonal and
// its projection is convex (depth and scalar then come from the half under
// each piece vertex: the paper's §4), else as those two triangles; both of
// its cells decide alike, per frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/camera.h"
#include "engine/mesh/mesh.h"
#include "engine/sort/centroid_sort.h"
#include "frame_constants.h"
#include "zoo_faces.h"

namespace cellproj {

struct CellFrame {
  std::vector<glsl::vec4> points;        // camera space xyz (world units), w = scalar
  std::vector<glsl::CellRecord> cells;   // sorted back to front
  glsl::FrameConstants constants{};
  uint64_t skippedNearPlane = 0;         // cells reaching behind the near plane (not drawn)
  double viewMs = 0, sortMs = 0;
};

class CellFrameBuilder {
 public:
  // scalar: per point of mesh.
  CellFrameBuilder(const Mesh& mesh, std::vector<double> scalar);

  void build(const Camera& camera, int colorMethod, CellFrame* frame);

  uint64_t cellCount() const { return cellTypes_.size(); }

 private:
  std::vector<Vec3> points_;
  std::vector<double> scalar_;
  std::vector<CellType> cellTypes_;
  std::vector<std::array<uint32_t, 8>> cellPoints_;
  std::vector<glsl::uvec4> staticInfo_;   // x: vertex count, y: quad faces, z: diagonal bits
  std::vector<uint32_t> planeOffsets_;     // per cell, into planes_; cellCount + 1 entries
  std::vector<glm::dvec4> planes_;         // per face used: outward normal n and n . a
  std::vector<float> depths_;
  std::vector<uint32_t> order_, frontBits_, splitBits_;
  CentroidSorter sorter_;
};

}  // namespace cellproj
