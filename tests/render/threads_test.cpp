// The CPU half split over threads (CellFrameBuilder::setThreads, issue 12)
// makes the same frame as one thread: the same camera-space points,
// records, order and statistics, frame after frame of an orbit, for the
// paper's mode with its cycle passes, the exact sort and the eye inside.
#include <gtest/gtest.h>

#include <string>

#include "engine/io/scene.h"
#include "engine/render/cell_frame.h"
#include "engine/render/scene_render.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;

void expectSameFrame(const CellFrame& a, const CellFrame& b, const std::string& what) {
  ASSERT_EQ(a.points.size(), b.points.size()) << what;
  for (size_t k = 0; k < a.points.size(); ++k) ASSERT_EQ(a.points[k], b.points[k]) << what << " point " << k;
  ASSERT_EQ(a.records.size(), b.records.size()) << what;
  for (size_t k = 0; k < a.records.size(); ++k) {
    ASSERT_EQ(a.records[k].info, b.records[k].info) << what << " record " << k;
    ASSERT_EQ(a.records[k].pointsLow, b.records[k].pointsLow) << what << " record " << k;
    ASSERT_EQ(a.records[k].pointsHigh, b.records[k].pointsHigh) << what << " record " << k;
  }
  EXPECT_EQ(a.drawn, b.drawn) << what;
  EXPECT_EQ(a.tetTriangles, b.tetTriangles) << what;
  EXPECT_EQ(a.classes, b.classes) << what;
  EXPECT_EQ(a.otherCells, b.otherCells) << what;
  EXPECT_EQ(a.clippedNearPlane, b.clippedNearPlane) << what;
  EXPECT_EQ(a.sortPasses, b.sortPasses) << what;
  EXPECT_EQ(a.cycleBreaks, b.cycleBreaks) << what;
  EXPECT_EQ(a.view.problemCells, b.view.problemCells) << what;
  EXPECT_EQ(a.view.problemFaces, b.view.problemFaces) << what;
  EXPECT_EQ(a.view.foldConflictCells, b.view.foldConflictCells) << what;
  EXPECT_EQ(a.view.exactArrows, b.view.exactArrows) << what;
  EXPECT_EQ(a.view.poolCells, b.view.poolCells) << what;
}

TEST(Threads, TheFrameIsTheSameOnEveryThreadCount) {
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  Camera inside = scene.camera;
  inside.eye = {0.0, -1.0, 1.5};  // in the shell's hollow, looking through its wall
  for (SortMode sort : {SortMode::Mpvonc, SortMode::Sxmpvo}) {
    CellFrameBuilder one(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    one.setThreads(1);
    CellFrameBuilder two(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    two.setThreads(2);
    CellFrameBuilder three(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    three.setThreads(3);
    EXPECT_EQ(three.threads(), 3);
    CellFrame a, b, c;
    for (int frame = 0; frame < 6; ++frame) {
      const Camera camera = frame == 5 ? inside : orbitCamera(scene.camera, 20.0 * frame);
      one.build(camera, ColorMethod::PixelExact, &a);
      two.build(camera, ColorMethod::PixelExact, &b);
      three.build(camera, ColorMethod::PixelExact, &c);
      const std::string what = std::string(methodName(sort)) + " frame " + std::to_string(frame);
      expectSameFrame(a, b, what + ", 2 threads");
      expectSameFrame(a, c, what + ", 3 threads");
    }
    EXPECT_GT(a.view.problemCells + a.view.foldConflictCells, 0u);
    EXPECT_GT(a.clippedNearPlane, 0u);
  }
}

TEST(FaceSlots, KeptSlotsAreTheSlotsMadeAfresh) {
  // The face slots are made again only for the cells the pool changed and
  // their neighbours (CellFrameBuilder::updateFaceSlots): frame after frame
  // of an orbit, with `problem`'s cycle passes (a second pool update in a
  // frame), a jump and the eye inside, the frame is the one made from
  // every cell's slots afresh.
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  Camera inside = scene.camera;
  inside.eye = {0.0, -1.0, 1.5};
  for (SortMode sort : {SortMode::Mpvonc, SortMode::Mpvo, SortMode::Sxmpvo}) {
    CellFrameBuilder kept(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    CellFrameBuilder fresh(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    fresh.setFaceSlotsKept(false);
    CellFrame a, b;
    uint64_t changed = 0;
    for (int frame = 0; frame < 8; ++frame) {
      const Camera camera = frame == 7 ? inside : orbitCamera(scene.camera, frame == 5 ? 40.0 : 2.0 * frame);
      kept.build(camera, ColorMethod::PixelExact, &a);
      fresh.build(camera, ColorMethod::PixelExact, &b);
      if (frame > 0) changed += a.view.subdivided + a.view.restored;
      expectSameFrame(a, b, std::string(methodName(sort)) + " frame " + std::to_string(frame));
      EXPECT_EQ(a.sortEdges, b.sortEdges);
    }
    EXPECT_GT(changed, 1000u) << methodName(sort);  // the pool did change
  }
}

}  // namespace
}  // namespace cellproj
