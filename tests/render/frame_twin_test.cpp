// The whole frame on the CPU twins (cell_frame + cpu_twin) against the
// `linear` reference: this is what the GPU path must reproduce.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "cell_walk.h"
#include "engine/io/generators.h"
#include "engine/io/scene.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"
#include "support/meshes.h"
#include "support/reference_optics.h"
#include "walk_gather.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;
using testing::compareImages;
using testing::ImageErrors;
using testing::linearReferenceImage;


Image twinImage(const Mesh& mesh, const std::vector<double>& scalar, const Camera& camera, const g::TransferTable& table,
                ColorMethod method) {
  CellFrameBuilder builder(mesh, scalar);
  CellFrame frame;
  builder.build(camera, method, &frame);
  std::vector<g::uvec2> records;
  const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table, &records);
  return rasterizeOnCpu(frame, vertices, table, camera.width, camera.height, records);
}

Camera obliqueCamera() { return testing::obliqueBoxCamera(48, 36); }

TEST(FrameTwin, ConstantCellsAreExactWithPixelExpAndThickExact) {
  // Constant colour and extinction: pixel-exp and thick-exact are exact.
  BoxParams params;
  params.cells = {2, 3, 2};
  LoadedMesh box = makeBox(params);
  const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
  const std::vector<std::array<double, 5>> rows = {{0.0, 0.9, 0.5, 0.2, 3.0}, {1.0, 0.9, 0.5, 0.2, 3.0}};
  const g::TransferTable table = makeTransferTable(rows, "test");
  const Camera camera = obliqueCamera();
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  for (ColorMethod method : {ColorMethod::PixelExp, ColorMethod::ThickExact}) {
    for (bool tets : {false, true}) {
      const Mesh mesh = tets ? tetrahedralize(box.mesh) : box.mesh;
      const ImageErrors e = compareImages(twinImage(mesh, scalar, camera, table, method), truth);
      std::printf("method %s tets %d: mean %.2e max %.2e\n", methodName(method).data(), int(tets), e.mean, e.max);
      EXPECT_LT(e.mean, 1e-3) << methodName(method) << " tets " << tets;
      EXPECT_LT(e.max, 1.0 / 255.0) << methodName(method) << " tets " << tets;
    }
  }
}

TEST(FrameTwin, CellsNoClassTakesAreDrawnAsTheirTetrahedraInOrder) {
  // Seen edge-on (the eye level with the box's middle, off two of its
  // vertical edges), each cell has two front faces: neither the tripod
  // (three at a corner) nor a lone face. Such a cell is drawn as its
  // split's tetrahedra in the cell's place, in their order for the view:
  // the same picture as the box cut into the same tetrahedra and sorted
  // as a mesh (a back-to-front order composites the same).
  BoxParams params;
  params.cells = {2, 2, 1};
  params.gradient = {0.3, -0.4, 0.8};
  LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = {{-0.4, 0.1, 0.2, 0.9, 0.5}, {0.3, 0.9, 0.9, 0.9, 2.5}, {1.2, 0.9, 0.1, 0.1, 6.0}};
  const g::TransferTable table = makeTransferTable(rows, "test");
  Camera camera = obliqueCamera();
  camera.eye = {3.1, -2.3, 0.5};
  CellFrameBuilder builder(box.mesh, scalar);
  CellFrame frame;
  builder.build(camera, ColorMethod::ThickExact, &frame);
  EXPECT_EQ(frame.tetrahedralizedCells, 4u);
  EXPECT_EQ(frame.sortedCells, 4u);
  EXPECT_GE(frame.drawn.size(), 20u);
  const Image asCells = twinImage(box.mesh, scalar, camera, table, ColorMethod::ThickExact);
  const Image asMesh = twinImage(tetrahedralize(box.mesh), scalar, camera, table, ColorMethod::ThickExact);
  const ImageErrors e = compareImages(asCells, asMesh);
  // (Drawn in reverse inside each cell, the two differ by 0.09.)
  EXPECT_LT(e.max, 1e-5);
}

TEST(FrameTwin, AxisAlignedOrthoLinearFieldIsExact) {
  // Orthographic along an axis: every ray crosses whole cells through
  // parallel faces, thick-exact integrates exactly per vertex and the
  // vertices' colours are equal where the scalar is constant along x, y.
  BoxParams params;
  params.cells = {2, 2, 3};
  params.gradient = {0.0, 0.0, 1.0};
  LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = {{0.0, 0.2, 0.4, 1.0, 1.0}, {1.0, 1.0, 0.3, 0.1, 4.0}};
  const g::TransferTable table = makeTransferTable(rows, "test");
  Camera camera;
  camera.ortho = true;
  camera.orthoHeight = 0.8;
  camera.eye = {0.5, 0.5, 4.0};
  camera.lookAt = {0.5, 0.5, 0.0};
  camera.up = {0, 1, 0};
  camera.width = camera.height = 16;
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  const ImageErrors e = compareImages(twinImage(box.mesh, scalar, camera, table, ColorMethod::ThickExact), truth);
  EXPECT_LT(e.mean, 1e-3);
  EXPECT_LT(e.max, 1.0 / 255.0);
}

TEST(FrameTwin, LinearFieldPerspectiveErrorsAreSmall) {
  const LoadedMesh box = testing::linearBox({3, 3, 3});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = {{-0.4, 0.1, 0.2, 0.9, 0.5}, {0.3, 0.9, 0.9, 0.9, 2.5}, {1.2, 0.9, 0.1, 0.1, 6.0}};
  const g::TransferTable table = makeTransferTable(rows, "test");
  const Camera camera = obliqueCamera();
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  for (ColorMethod method : {ColorMethod::Average, ColorMethod::PixelExp, ColorMethod::ThickExact}) {
    const ImageErrors e = compareImages(twinImage(tetrahedralize(box.mesh), scalar, camera, table, method), truth);
    RecordProperty("method" + std::string(methodName(method)) + "_mean", std::to_string(e.mean));
    std::printf("method %s: mean %.2e max %.2e\n", methodName(method).data(), e.mean, e.max);
    EXPECT_LT(e.mean, 0.02) << method;
  }
}

TEST(FrameTwin, EyeInsideTheBoxMatchesTheReference) {
  // The eye inside a cell of the box, the near plane through the cells
  // around it: the twin's clipped frame against the reference whose rays
  // start at the same plane.
  const LoadedMesh box = testing::linearBox({4, 4, 4});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = {{-0.4, 0.1, 0.2, 0.9, 0.5}, {0.3, 0.9, 0.9, 0.9, 2.5}, {1.2, 0.9, 0.1, 0.1, 6.0}};
  const g::TransferTable table = makeTransferTable(rows, "test");
  const Camera camera = testing::eyeInsideBoxCamera(48, 36);
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  for (SubdivideMode mode : {SubdivideMode::None, SubdivideMode::Tets}) {
    CellFrameBuilder builder(box.mesh, scalar, mode);
    CellFrame frame;
    builder.build(camera, ColorMethod::PixelExact, &frame);
    std::vector<g::uvec2> records;
    const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table, &records);
    const Image image = rasterizeOnCpu(frame, vertices, table, camera.width, camera.height, records);
    const ImageErrors e = compareImages(image, truth);
    std::printf("eye inside, %s: %llu clipped; mean %.2e max %.2e at (%d, %d)\n", methodName(mode).data(),
                (unsigned long long)frame.clippedNearPlane, e.mean, e.max, e.maxX, e.maxY);
    EXPECT_GT(frame.clippedNearPlane, 0u);
    EXPECT_LE(e.mean, 1e-4) << mode;
    EXPECT_LE(e.max, 1.0 / 255.0) << mode;
  }
}


TEST(FrameTwin, EachPixelCountsEachCellOnce) {
  // The per-pixel methods draw each cell's front faces dilated (coverage is
  // conservative) and count the cell at a pixel only in the fragment whose
  // face holds the pixel (cell_walk.h ownsPixel). On the default shell,
  // where faces are warped and many are seen nearly edge-on: at every
  // pixel, every cell has at most one owning fragment, and one wherever the
  // ray passes through more than a sliver of it.
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml",
                                {"camera.width=160", "camera.height=116"});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  const int width = scene.camera.width, height = scene.camera.height;
  for (SubdivideMode mode : {SubdivideMode::Problem, SubdivideMode::Tets}) {
    CellFrameBuilder builder(setup.renderMesh, setup.scalar, mode, SortMode::Mpvonc);
    CellFrame frame;
    builder.build(scene.camera, ColorMethod::PixelExact, &frame);
    std::vector<g::uvec2> records;
    const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, setup.transfer, &records);
    const g::ProjectionParams params = g::frameProjection(frame.constants);
    const std::vector<uint32_t> splitWords = splitTableWords();
    const g::CellWalkSource walk{frame.points, frame.records, splitWords};
    const g::CellWalkScope walkScope(walk);
    const g::TransferScope transferScope(setup.transfer);
    // (pixel, record) -> (fragments, owners)
    std::map<uint64_t, std::pair<int, int>> counts;
    for (size_t t = 0; t + 2 < vertices.size(); t += 3) {
      glm::dvec2 p[3];
      for (int k = 0; k < 3; ++k)
        p[k] = {(vertices[t + k].geometry.x + 1.0) * 0.5 * width, (1.0 - vertices[t + k].geometry.y) * 0.5 * height};
      const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
      if (area == 0.0) continue;
      const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
      const int x1 = std::min(width - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
      const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
      const int y1 = std::min(height - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const glm::dvec2 c(x + 0.5, y + 0.5);
          bool inside = true;
          for (int k = 0; k < 3; ++k) {
            const glm::dvec2 a = p[k], b = p[(k + 1) % 3];
            inside &= (area > 0 ? 1.0 : -1.0) * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)) >= 0.0;
          }
          if (!inside) continue;
          const g::vec2 ndc(float(2.0 * c.x / width - 1.0), float(1.0 - 2.0 * c.y / height));
          auto& entry = counts[uint64_t(y * width + x) << 32 | records[t / 3].x];
          entry.first += 1;
          entry.second += g::ownsPixel(g::walkInputs(params, false, records[t / 3].x, records[t / 3].y), false, ndc);
        }
    }
    uint64_t duplicates = 0, lost = 0, counted = 0;
    double maxLost = 0;  // the largest opacity of a cell no fragment counted
    for (const auto& [key, value] : counts) {
      const int x = int((key >> 32) % uint64_t(width)), y = int((key >> 32) / uint64_t(width));
      const g::vec2 ndc(float(2.0 * (x + 0.5) / width - 1.0), float(1.0 - 2.0 * (y + 0.5) / height));
      const uint32_t record = uint32_t(key & 0xFFFFFFFFu);
      const float alpha =
          g::cellWalkColor(g::kColorPixelExact, false, params, ndc, g::walkInputs(params, false, record, g::kNoFace), {})
              .a;
      duplicates += value.second > 1;
      if (value.second == 0 && alpha > 0.0f) {
        lost += 1;
        maxLost = std::max(maxLost, double(alpha));
      }
      counted += value.second == 1;
    }
    std::printf("%s: %llu (pixel, cell) pairs counted, %llu twice, %llu lost (largest opacity %.2e)\n",
                methodName(mode).data(), (unsigned long long)counted, (unsigned long long)duplicates,
                (unsigned long long)lost, maxLost);
    EXPECT_GT(counted, 10000u);
    EXPECT_EQ(duplicates, 0u) << mode;
    // A ray through a cell's outline, where the float projection and the
    // float walk may disagree, crosses almost none of it.
    EXPECT_LE(maxLost, 1e-4) << mode;
  }
}

TEST(FrameTwin, ProblemIsAsExactAsTetsOnTheShell) {
  // issue 11: `problem` + pixel-exact on the default shell within 1.2 times
  // tets' largest error and 1.5 times its mean. The walk is exact in every
  // cell; what was left was the order: cells whose fold is seen from both
  // sides have no order while whole (0.0079 off), and broken visibility
  // cycles draw some pixel's cells out of order. `problem` subdivides both
  // (ViewState::foldConflicts, CellFrameBuilder::markCycleCells).
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml", {});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  const Image truth = linearReferenceImage(setup.renderMesh, setup.scalar, scene.camera, rows);
  for (SortMode sort : {SortMode::Sxmpvo, SortMode::Mpvonc}) {
    ImageErrors errors[2];
    for (SubdivideMode mode : {SubdivideMode::Tets, SubdivideMode::Problem}) {
      CellFrameBuilder builder(setup.renderMesh, setup.scalar, mode, sort);
      CellFrame frame;
      builder.build(scene.camera, ColorMethod::PixelExact, &frame);
      std::vector<g::uvec2> records;
      const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, setup.transfer, &records);
      const Image image =
          rasterizeOnCpu(frame, vertices, setup.transfer, scene.camera.width, scene.camera.height, records);
      const ImageErrors e = compareImages(image, truth);
      errors[mode == SubdivideMode::Problem] = e;
      std::printf("%s, %s: mean %.2e max %.2e; %llu records, %u sort passes, %llu cycles broken, "
                  "%llu fold-conflict cells, %llu cycle cells\n",
                  methodName(mode).data(), methodName(sort).data(), e.mean, e.max,
                  (unsigned long long)frame.records.size(), frame.sortPasses, (unsigned long long)frame.cycleBreaks,
                  (unsigned long long)frame.view.foldConflictCells, (unsigned long long)frame.view.cycleCells);
      if (mode == SubdivideMode::Problem) {
        EXPECT_GT(frame.view.cycleCells, 0u);  // the shell has cycles to remove
        EXPECT_LT(frame.records.size(), 114000u * 3 / 5);  // and stays far from all tetrahedra
      }
    }
    EXPECT_LE(errors[1].max, 1.2 * errors[0].max) << methodName(sort);
    EXPECT_LE(errors[1].mean, 1.5 * errors[0].mean) << methodName(sort);
    // `cycles = break`: the cycle cells stay whole, one sort, and the
    // order's error is back (measured 1.4e-4 mean / 0.18 max against
    // split's 8.7e-7 / 0.0042 on the GPU path).
    CellFrameBuilder builder(setup.renderMesh, setup.scalar, SubdivideMode::Problem, sort);
    builder.setCycles(CycleMode::Break);
    CellFrame frame;
    builder.build(scene.camera, ColorMethod::PixelExact, &frame);
    std::vector<g::uvec2> records;
    const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, setup.transfer, &records);
    const ImageErrors broken = compareImages(
        rasterizeOnCpu(frame, vertices, setup.transfer, scene.camera.width, scene.camera.height, records), truth);
    std::printf("problem, %s, cycles = break: mean %.2e max %.2e; %llu records, %llu cycles broken\n",
                methodName(sort).data(), broken.mean, broken.max, (unsigned long long)frame.records.size(),
                (unsigned long long)frame.cycleBreaks);
    EXPECT_EQ(frame.sortPasses, 1u) << methodName(sort);
    EXPECT_EQ(frame.view.cycleCells, 0u) << methodName(sort);
    EXPECT_GT(frame.cycleBreaks, 0u) << methodName(sort);
    EXPECT_GT(broken.mean, 10 * errors[1].mean) << methodName(sort);
    EXPECT_LT(broken.mean, 1e-3) << methodName(sort);
  }
}

}  // namespace
}  // namespace cellproj
