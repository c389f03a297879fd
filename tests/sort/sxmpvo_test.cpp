// SXMPVO's gap edges (engine/sort/sxmpvo): the per-pixel lists of exterior
// faces, the edge rule, and which neighbouring pairs make edges.
#include "engine/sort/sxmpvo.h"

#include <gtest/gtest.h>

namespace cellproj {
namespace {

// An 8 x 8 orthographic image of ndc [-1, 1]^2 (halfX = halfY = 1): pixel
// centre k sits at ndc (k + 0.5) / 4 - 1.
GapSampling sampling() {
  GapSampling s;
  s.width = s.height = 8;
  s.ortho = true;
  s.halfX = s.halfY = 1;
  return s;
}

// A square of two triangles at depth z whose edges run through pixel
// centres: x in [-0.625, 0.375] holds centres 1.5 .. 5.5 (pixels 1..5 on
// its edges included), y likewise.
void addSquare(std::vector<glm::vec4>* points, std::vector<ExteriorFace>* faces, float z, uint32_t node,
               uint32_t entering) {
  const uint32_t first = uint32_t(points->size());
  for (auto [x, y] : {std::pair{-0.625f, -0.625f}, {0.375f, -0.625f}, {0.375f, 0.375f}, {-0.625f, 0.375f}})
    points->push_back(glm::vec4(x, y, z, 0.0f));
  faces->push_back({{first, first + 1, first + 2}, node, entering});
  faces->push_back({{first + 2, first + 3, first}, node, entering});  // the other winding
}

// A scene of exterior faces and what the builder makes of it.
struct Scene {
  std::vector<glm::vec4> points;
  std::vector<ExteriorFace> faces;
  std::vector<uint64_t> gaps;
  GapStats build(const GapSampling& s = sampling()) {
    GapEdgeBuilder builder;
    return builder.build(points, faces, s, &gaps);
  }
};

TEST(GapEdges, EachPixelCentreOnASharedEdgeBelongsToOneTriangle) {
  Scene scene;
  addSquare(&scene.points, &scene.faces, 1.0f, 0, 0);
  const GapStats stats = scene.build();
  // 5 x 5 centres lie in the closed square; the top-left rule keeps the
  // left column and the top row, not the right and bottom: 4 x 4, and the
  // 4 centres on the diagonal once each.
  EXPECT_EQ(stats.fragments, 16u);
  EXPECT_TRUE(scene.gaps.empty());
}

TEST(GapEdges, LeavingThenEnteringIsAGapEdgeFromTheFarCell) {
  Scene scene;
  // Node 3 is left at depth 1, node 7 entered at depth 2: 7 is behind 3.
  addSquare(&scene.points, &scene.faces, 2.0f, 7, 1);
  addSquare(&scene.points, &scene.faces, 1.0f, 3, 0);
  const GapStats stats = scene.build();
  EXPECT_EQ(stats.fragments, 32u);
  ASSERT_EQ(scene.gaps.size(), 1u);  // one edge, however many pixels show it
  EXPECT_EQ(scene.gaps[0], (uint64_t(7) << 32) | 3u);
  EXPECT_EQ(stats.gapEdges, 1u);
}

TEST(GapEdges, EnteringThenLeavingIsNoGap) {
  // The two sides of one body: no edge (the face graph orders inside).
  Scene scene;
  addSquare(&scene.points, &scene.faces, 1.0f, 3, 1);
  addSquare(&scene.points, &scene.faces, 2.0f, 7, 0);
  scene.build();
  EXPECT_TRUE(scene.gaps.empty());
}

TEST(GapEdges, FacesBehindTheNearPlaneAndFlatFacesAreLeftOut) {
  Scene scene;
  addSquare(&scene.points, &scene.faces, -1.0f, 7, 1);  // behind the eye plane
  addSquare(&scene.points, &scene.faces, 1.0f, 3, 0);
  // Seen edge on: no area.
  const uint32_t first = uint32_t(scene.points.size());
  scene.points.push_back({0.0f, -0.5f, 1.0f, 0.0f});
  scene.points.push_back({0.0f, 0.5f, 1.0f, 0.0f});
  scene.points.push_back({0.0f, 0.0f, 3.0f, 0.0f});
  scene.faces.push_back({{first, first + 1, first + 2}, 9, 1});
  const GapStats stats = scene.build();
  EXPECT_EQ(stats.fragments, 16u);
  EXPECT_TRUE(scene.gaps.empty());
}

TEST(GapEdges, PerspectiveFacesAreOrderedAlongTheRay) {
  // Perspective, 90 degrees: ndc = x / z. A flat face left at z = 2, and a
  // steeply tilted face entered from z = 2.1 to 40 over the same pixels
  // (its vertices' mean depth, 21, says nothing of the pixels near 2.1):
  // depth from 1/z, affine on the screen, puts it behind at every pixel.
  GapSampling s = sampling();
  s.ortho = false;
  s.tanHalfX = s.tanHalfY = 1;
  s.nearZ = 1e-3f;
  Scene scene;
  std::vector<glm::vec4>& points = scene.points;
  std::vector<ExteriorFace>& faces = scene.faces;
  // Flat leave face at z = 2 over ndc [-0.5, 0.5]^2.
  for (auto [x, y] : {std::pair{-1.0f, -1.0f}, {1.0f, -1.0f}, {1.0f, 1.0f}, {-1.0f, 1.0f}})
    points.push_back(glm::vec4(x, y, 2.0f, 0.0f));
  faces.push_back({{0, 1, 2}, 1, 0});
  faces.push_back({{2, 3, 0}, 1, 0});
  // Enter face from z = 2.1 (left) to z = 40 (right), over the same ndc.
  for (auto [nx, ny, z] : {std::tuple{-0.5f, -0.5f, 2.1f}, {0.5f, -0.5f, 40.0f}, {0.5f, 0.5f, 40.0f},
                           {-0.5f, 0.5f, 2.1f}})
    points.push_back(glm::vec4(nx * z, ny * z, z, 0.0f));
  faces.push_back({{4, 5, 6}, 2, 1});
  faces.push_back({{6, 7, 4}, 2, 1});
  scene.build(s);
  ASSERT_EQ(scene.gaps.size(), 1u);
  EXPECT_EQ(scene.gaps[0], (uint64_t(2) << 32) | 1u);
}

}  // namespace
}  // namespace cellproj
