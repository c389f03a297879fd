// The order checker (issue 6): for every pixel ray, the reference's walk
// meets tetrahedra front to back; a back-to-front order must put each one
// after the next one behind it. With subdivide = tets the pool's cells are
// the reference's tetrahedra (one split table), matched by their vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "engine/io/generators.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cell_frame.h"
#include "support/meshes.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

std::array<uint32_t, 4> key(std::array<uint32_t, 4> ids) {
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Pairs (front, back) of tetrahedra consecutive along some pixel ray that
// the frame's order draws the wrong way round.
size_t orderViolations(const Mesh& mesh, const Camera& camera, SortMode sort, uint64_t* cycles) {
  CellFrameBuilder builder(mesh, std::vector<double>(mesh.pointCount(), 0.0), SubdivideMode::Tets, sort);
  CellFrame frame;
  builder.build(camera, 0, &frame);
  *cycles = frame.cycleBreaks;
  std::map<std::array<uint32_t, 4>, size_t> position;
  for (size_t k = 0; k < frame.cells.size(); ++k) {
    const glsl::uvec4& p = frame.cells[k].pointsLow;
    position[key({p.x, p.y, p.z, p.w})] = k;
  }
  const TetMesh tets = buildTetMesh(mesh);
  const LinearReference reference(mesh, std::vector<double>(mesh.pointCount(), 0.0));
  const CameraFrame axes = cameraFrame(camera);
  std::set<std::pair<size_t, size_t>> violations;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const std::vector<RaySegment> segments = reference.traceRay(cameraRay(camera, axes, x + 0.5, y + 0.5));
      for (size_t s = 0; s + 1 < segments.size(); ++s) {
        const auto& front = tets.tets[segments[s].tet];
        const auto& back = tets.tets[segments[s + 1].tet];
        const size_t pf = position.at(key(front)), pb = position.at(key(back));
        if (pb > pf) violations.insert({pf, pb});
      }
    }
  return violations.size();
}

Camera view(bool ortho) {
  Camera camera = testing::obliqueBoxCamera(80, 60);
  camera.ortho = ortho;
  camera.orthoHeight = 2.2;
  return camera;
}

TEST(OrderChecker, MpvoAndMpvoncAreExactOnAConvexMesh) {
  BoxParams params;
  params.cells = {3, 3, 3};
  const LoadedMesh box = makeBox(params);
  for (bool ortho : {false, true}) {
    uint64_t cycles = 0;
    const size_t mpvo = orderViolations(box.mesh, view(ortho), SortMode::Mpvo, &cycles);
    EXPECT_EQ(cycles, 0u);
    const size_t mpvonc = orderViolations(box.mesh, view(ortho), SortMode::Mpvonc, &cycles);
    EXPECT_EQ(mpvonc, 0u) << "ortho " << ortho;
    const size_t centroid = orderViolations(box.mesh, view(ortho), SortMode::Centroid, &cycles);
    std::printf("%s: mpvo %zu violations, mpvonc %zu, centroid %zu\n", ortho ? "ortho" : "persp", mpvo, mpvonc,
                centroid);
    EXPECT_EQ(mpvo, 0u) << "ortho " << ortho;
    // The checker sees what the centroid order gets wrong among split
    // cells (measured: 2 pairs in perspective, none orthographic).
    if (!ortho) EXPECT_GT(centroid, 0u);
    EXPECT_EQ(cycles, 0u);
  }
}

TEST(OrderChecker, FaceGraphSortsFailAcrossAGap) {
  // Two blocks one behind the other on the screen, no face between them:
  // MPVO's graph has no edge across the gap, and the order between the
  // blocks is left to chance (MPVO) or to the centroid order of the visits
  // (MPVONC). The checker counts what each gets wrong; an exact sort for
  // non-convex meshes (SXMPVO) is what would make it zero.
  BoxParams params;
  params.cells = {2, 2, 2};
  const Mesh two = testing::twoDisjointBoxes(params, Vec3(0.3, 1.6, 0.0));
  Camera camera = view(false);
  camera.eye = {0.9, -3.5, 1.4};
  camera.lookAt = {0.6, 1.4, 0.5};
  uint64_t cycles = 0;
  const size_t mpvo = orderViolations(two, camera, SortMode::Mpvo, &cycles);
  const size_t mpvonc = orderViolations(two, camera, SortMode::Mpvonc, &cycles);
  const size_t centroid = orderViolations(two, camera, SortMode::Centroid, &cycles);
  std::printf("two blocks: mpvo %zu violations, mpvonc %zu, centroid %zu\n", mpvo, mpvonc, centroid);
  RecordProperty("mpvo", std::to_string(mpvo));
  RecordProperty("mpvonc", std::to_string(mpvonc));
  // MPVO orders pairs across the gap wrongly (measured 23; centroid 30),
  // MPVONC's centroid-ordered visits do no worse here (measured 0): the
  // case SXMPVO exists for is a gap the visits get wrong too.
  EXPECT_GT(mpvo, 0u);
  EXPECT_LE(mpvonc, mpvo);
}

}  // namespace
}  // namespace cellproj
