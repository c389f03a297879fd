// The order checker (issue 6): for every pixel ray, the reference's walk
// meets cells front to back; a back-to-front order must put each one after
// the next one behind it. With subdivide = tets the pool's cells are the
// reference's tetrahedra (one split table), matched by their vertices; with
// subdivide = faces on meshes of planar cells the pool holds the whole
// cells, matched through the reference's parent cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "engine/io/generators.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cell_frame.h"
#include "support/meshes.h"
#include "support/non_convex.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

std::vector<uint32_t> key(std::vector<uint32_t> ids) {
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<uint32_t> recordKey(const glsl::CellRecord& record) {
  const uint32_t n = record.info.x;
  const uint32_t all[8] = {record.pointsLow.x,  record.pointsLow.y,  record.pointsLow.z,  record.pointsLow.w,
                           record.pointsHigh.x, record.pointsHigh.y, record.pointsHigh.z, record.pointsHigh.w};
  return key(std::vector<uint32_t>(all, all + n));
}

struct OrderResult {
  size_t violations = 0;  // distinct (front, back) pairs drawn the wrong way round
  uint64_t cycles = 0, gapEdges = 0;
};

OrderResult checkOrder(const Mesh& mesh, const Camera& camera, SortMode sort, SubdivideMode mode) {
  CellFrameBuilder builder(mesh, std::vector<double>(mesh.pointCount(), 0.0), mode, sort);
  CellFrame frame;
  builder.build(camera, ColorMethod::Average, &frame);
  OrderResult result;
  result.cycles = frame.cycleBreaks;
  result.gapEdges = frame.gapEdges;
  std::map<std::vector<uint32_t>, size_t> position;
  for (size_t k = 0; k < frame.drawn.size(); ++k) position[recordKey(frame.cell(k))] = k;
  const TetMesh tets = buildTetMesh(mesh);
  // The frame's position of the cell a reference tetrahedron lies in.
  std::vector<size_t> place(tets.tets.size());
  for (size_t t = 0; t < tets.tets.size(); ++t) {
    const auto& ids = tets.tets[t];
    if (mode == SubdivideMode::Tets) {
      const auto found = position.find(key({ids.begin(), ids.end()}));
      place[t] = found == position.end() ? SIZE_MAX : found->second;
    } else {
      auto cell = mesh.cellVertices(tets.parentCells[t]);
      const auto found = position.find(key({cell.begin(), cell.end()}));
      place[t] = found == position.end() ? SIZE_MAX : found->second;
    }
  }
  const LinearReference reference(mesh, std::vector<double>(mesh.pointCount(), 0.0));
  const CameraFrame axes = cameraFrame(camera);
  std::set<std::pair<size_t, size_t>> violations;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const std::vector<RaySegment> segments = reference.traceRay(cameraRay(camera, axes, x + 0.5, y + 0.5));
      for (size_t s = 0; s + 1 < segments.size(); ++s) {
        const size_t pf = place[segments[s].tet], pb = place[segments[s + 1].tet];
        // Cells reaching behind the near plane are not drawn (SIZE_MAX).
        if (pf == SIZE_MAX || pb == SIZE_MAX) continue;
        if (pb > pf) violations.insert({pf, pb});
      }
    }
  result.violations = violations.size();
  return result;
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
    const OrderResult mpvo = checkOrder(box.mesh, view(ortho), SortMode::Mpvo, SubdivideMode::Tets);
    const OrderResult mpvonc = checkOrder(box.mesh, view(ortho), SortMode::Mpvonc, SubdivideMode::Tets);
    const OrderResult sxmpvo = checkOrder(box.mesh, view(ortho), SortMode::Sxmpvo, SubdivideMode::Tets);
    const OrderResult centroid = checkOrder(box.mesh, view(ortho), SortMode::Centroid, SubdivideMode::Tets);
    std::printf("%s: mpvo %zu violations, mpvonc %zu, sxmpvo %zu, centroid %zu\n", ortho ? "ortho" : "persp",
                mpvo.violations, mpvonc.violations, sxmpvo.violations, centroid.violations);
    EXPECT_EQ(mpvo.violations, 0u) << "ortho " << ortho;
    EXPECT_EQ(mpvonc.violations, 0u) << "ortho " << ortho;
    EXPECT_EQ(sxmpvo.violations, 0u) << "ortho " << ortho;
    // A convex mesh has no gaps.
    EXPECT_EQ(sxmpvo.gapEdges, 0u);
    // The checker sees what the centroid order gets wrong among split
    // cells (measured: 2 pairs in perspective, none orthographic).
    if (!ortho) {
      EXPECT_GT(centroid.violations, 0u);
    }
    EXPECT_EQ(mpvo.cycles + mpvonc.cycles + sxmpvo.cycles, 0u);
  }
}

TEST(OrderChecker, InDegreesFromTheArrowsMatchTheEdges) {
  // MPVO's in-degrees are counted from each cell's own arrows while the
  // graph is built; they must equal the edges' (whole cells, split quads
  // next to subdivided cells, tetrahedra, gap edges), or the emission
  // stalls or goes early.
  const Mesh mesh = testing::smallTwistedShell();
  const Camera camera = testing::smallShellCamera();
  for (SubdivideMode mode : {SubdivideMode::None, SubdivideMode::Problem, SubdivideMode::Tets})
    for (SortMode sort : {SortMode::Mpvo, SortMode::Sxmpvo}) {
      CellFrameBuilder builder(mesh, std::vector<double>(mesh.pointCount(), 0.0), mode, sort);
      CellFrame frame;
      for (int step = 0; step < 3; ++step) {
        builder.build(orbitCamera(camera, 25.0 * step, 10.0 * step), ColorMethod::Average, &frame);
        EXPECT_TRUE(builder.inDegreesMatchEdges()) << "mode " << int(mode) << " sort " << int(sort) << " step " << step;
        if (mode == SubdivideMode::Problem && step == 0) {
          EXPECT_GT(frame.view.subdividedCells, 0u);
        }
      }
    }
}

TEST(OrderChecker, SxmpvoIsExactOnNonConvexMeshes) {
  // The exact sort has no violations; the face-graph sorts and the
  // centroid order each fail on these meshes somewhere, which shows the
  // checker catches what they get wrong.
  size_t centroidTotal = 0, mpvoTotal = 0, mpvoncTotal = 0;
  for (testing::NonConvexCase c : testing::nonConvexCases()) {
   for (bool ortho : {false, true}) {
    if (ortho && c.orthoHeight == 0) continue;
    c.camera.ortho = ortho;
    c.camera.orthoHeight = c.orthoHeight;
    for (SubdivideMode mode : {SubdivideMode::Tets, SubdivideMode::Faces}) {
      // The shell's warped hexahedra are not convex: `faces` cannot be exact.
      if (mode == SubdivideMode::Faces && std::string(c.name).rfind("shell", 0) == 0) continue;
      const OrderResult sx = checkOrder(c.mesh, c.camera, SortMode::Sxmpvo, mode);
      const OrderResult centroid = checkOrder(c.mesh, c.camera, SortMode::Centroid, mode);
      const OrderResult mpvo = checkOrder(c.mesh, c.camera, SortMode::Mpvo, mode);
      const OrderResult mpvonc = checkOrder(c.mesh, c.camera, SortMode::Mpvonc, mode);
      const std::string modeName = std::string(mode == SubdivideMode::Tets ? "tets" : "faces") + (ortho ? ", ortho" : "");
      std::printf("%s (%s): violations centroid %zu, mpvo %zu, mpvonc %zu, sxmpvo %zu (gap edges %llu, cycles %llu)\n",
                  c.name, modeName.c_str(), centroid.violations, mpvo.violations, mpvonc.violations, sx.violations,
                  (unsigned long long)sx.gapEdges, (unsigned long long)sx.cycles);
      EXPECT_EQ(sx.violations, 0u) << c.name << " " << modeName;
      EXPECT_GT(sx.gapEdges, 0u) << c.name << ": the view crosses no gap";
      EXPECT_EQ(sx.cycles, 0u) << c.name << " " << modeName;
      centroidTotal += centroid.violations;
      mpvoTotal += mpvo.violations;
      mpvoncTotal += mpvonc.violations;
    }
   }
  }
  EXPECT_GT(centroidTotal, 0u);
  EXPECT_GT(mpvoTotal, 0u);
  EXPECT_GT(mpvoncTotal, 0u);
}

}  // namespace
}  // namespace cellproj
