// `sort = sxmpvo` (Cook, Max, Silva, Williams, "Image-space visibility
// ordering for cell projection volume rendering of unstructured data",
// 2004; the paper's §3): MPVO's face graph plus the edges no face carries.
// The exterior faces are scan-converted into per-pixel lists of the faces
// each pixel ray pierces, ordered by depth. Where a ray leaves the mesh
// through the exterior face of cell A and next enters it through the
// exterior face of cell B, B lies behind A across a gap: the edge B -> A
// (drawn first -> drawn later, as MpvoSorter's edges). With these edges
// the topological sort of a mesh of convex cells is exact for every pixel
// ray of the image and no finer: it samples the raster's pixel centres,
// from the same float camera-space points, projected by the same float
// formula as the shaders (cell_projection.h projectToNdc and the
// viewport's y flip), snapped to the device's sub-pixel grid, with a
// top-left edge rule (a pixel centre on an edge two triangles share
// belongs to one of them). Rays between pixel centres are not ordered.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec4.hpp>
#include <span>
#include <vector>

namespace cellproj {

// One exterior triangle of a renderable cell.
struct ExteriorFace {
  std::array<uint32_t, 3> points;  // point ids, either winding
  uint32_t node;                   // the renderable it bounds
  uint32_t entering;               // 1: the eye is outside the mesh across it (a ray enters), 0: a ray leaves
};

// The raster's sampling: the image, the projection (cell_projection.h's
// ProjectionParams), and the near plane below which faces are not drawn.
struct GapSampling {
  int width = 0, height = 0;
  bool ortho = false;
  float tanHalfX = 1, tanHalfY = 1;  // perspective
  float halfX = 1, halfY = 1;        // orthographic: half the view's extent (world units)
  float nearZ = 0;  // perspective: the near plane; orthographic: 0, the plane rays start from
  // Vulkan's VkPhysicalDeviceLimits::subPixelPrecisionBits: 8 on lavapipe
  // and on NVIDIA's and AMD's drivers.
  int subPixelBits = 8;
};

struct GapStats {
  uint64_t fragments = 0;  // (pixel, exterior face) samples
  uint64_t gapEdges = 0;   // distinct edges across gaps
};

// Reusable buffers: allocates nothing once they have grown to the image
// and the exterior.
class GapEdgeBuilder {
 public:
  // points: camera space xyz (world units; w unused), the frame's float
  // points. gaps receives the distinct edges (behind << 32 | front),
  // ascending. Faces with a point on or behind the near plane, and faces
  // whose snapped projection has no area, are left out.
  GapStats build(std::span<const glm::vec4> points, std::span<const ExteriorFace> faces, const GapSampling& sampling,
                 std::vector<uint64_t>* gaps);

 private:
  struct Fragment {
    uint32_t pixel;
    float depth;    // camera-space z where the pixel ray meets the face
    uint32_t face;  // index into faces
  };
  std::vector<Fragment> fragments_, sorted_;
  std::vector<uint32_t> pixelStart_;
};

}  // namespace cellproj
