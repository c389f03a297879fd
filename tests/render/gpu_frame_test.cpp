// The frame on the Vulkan device (lavapipe here), validation on: against
// its CPU twins (same inputs, same outputs) and against the `linear`
// reference where the method is exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/generators.h"
#include "engine/io/scene.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/scene_render.h"
#include "engine/render/gpu_renderer.h"
#include "gpu/gpu_test_support.h"
#include "support/non_convex.h"
#include "support/meshes.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;
using testing::compareImages;
using testing::ImageErrors;
using testing::linearReferenceImage;

using GpuFrame = cellproj::testing::GpuTest;

std::vector<std::array<double, 5>> constantRows() { return {{0.0, 0.9, 0.5, 0.2, 3.0}, {1.0, 0.9, 0.5, 0.2, 3.0}}; }
std::vector<std::array<double, 5>> rampRows() {
  return {{-0.4, 0.1, 0.2, 0.9, 0.5}, {0.3, 0.9, 0.9, 0.9, 2.5}, {1.2, 0.9, 0.1, 0.1, 6.0}};
}

Camera obliqueCamera() { return testing::obliqueBoxCamera(40, 30); }


TEST_F(GpuFrame, ConstantCellsMatchTheReferenceExactly) {
  BoxParams params;
  params.cells = {2, 2, 2};
  const LoadedMesh box = makeBox(params);
  const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
  const Camera camera = obliqueCamera();
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, constantRows());
  for (bool tets : {false, true}) {
    const Mesh mesh = tets ? tetrahedralize(box.mesh) : box.mesh;
    GpuRenderer renderer(context(), mesh, scalar, makeTransferTable(constantRows(), "test"), camera.width,
                         camera.height);
    for (ColorMethod method : {ColorMethod::PixelExp, ColorMethod::ThickExact}) {
      GpuFrameStats stats;
      const Image image = renderer.render(camera, method, true, &stats, nullptr);
      const ImageErrors e = compareImages(image, truth);
      EXPECT_LT(e.mean, 1e-3) << "tets " << tets << " method " << method;
      EXPECT_LT(e.max, 1.0 / 255.0) << "tets " << tets << " method " << method;
      EXPECT_EQ(stats.overflowCells, 0u);
    }
  }
}

TEST_F(GpuFrame, MatchesItsCpuTwin) {
  // Twisted 40 degrees: warped quads, so split faces take part too.
  const LoadedMesh box = testing::linearBox({2, 3, 2}, 40);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const g::TransferTable table = makeTransferTable(rampRows(), "test");
  const Mesh tets = tetrahedralize(box.mesh);
  for (bool ortho : {false, true})
    for (const Mesh* mesh : {&box.mesh, &tets}) {
      Camera camera = obliqueCamera();
      camera.ortho = ortho;
      camera.orthoHeight = 2.5;
      GpuRenderer renderer(context(), *mesh, scalar, table, camera.width, camera.height);
      PreintegrationTwin preintegration;
      const auto [low, high] = std::minmax_element(scalar.begin(), scalar.end());
      preintegration.axes = g::preintegrationAxes(float(*low), float(*high), float(mesh->longestCellDiagonal()));
      preintegration.entries = g::preintegrationTable(table, preintegration.axes);
      for (ColorMethod method : {ColorMethod::Average, ColorMethod::PixelExp, ColorMethod::ThickExact,
                                 ColorMethod::PixelExact, ColorMethod::Preintegrated}) {
        GpuFrameStats stats;
        const Image gpuImage = renderer.render(camera, method, true, &stats, nullptr);
        CellFrameBuilder builder(*mesh, scalar);
        CellFrame frame;
        builder.build(camera, method, &frame);
        std::vector<g::uvec2> records;
        const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table, &records);
        EXPECT_EQ(stats.triangles, vertices.size() / 3) << "ortho " << ortho << " method " << method;
        const Image twin =
            rasterizeOnCpu(frame, vertices, table, camera.width, camera.height, records, &preintegration);
        const ImageErrors e = compareImages(gpuImage, twin);
        // Same float math; the raster's own interpolation differs from the
        // twin's double barycentrics by rounding only.
        EXPECT_LT(e.mean, 1e-5) << "ortho " << ortho << " method " << method;
        EXPECT_LT(e.fractionOver, 0.002) << "ortho " << ortho << " method " << method;
      }
    }
}

TEST_F(GpuFrame, PipelinedFramesReportInOrderAndMatchSynchronousOnes) {
  // Two frames in flight (the CPU builds the next while the GPU renders),
  // validation on: the reports come oldest first and equal what the same
  // views give one at a time.
  BoxParams params;
  params.cells = {3, 3, 3};
  params.twistDeg = 40;
  const LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const Camera near = obliqueCamera();
  const Camera far = orbitCamera(near, 60.0, 10.0);
  GpuRenderer renderer(context(), box.mesh, scalar, makeTransferTable(rampRows(), "test"), near.width, near.height,
                       SubdivideMode::Problem);
  GpuFrameStats nearSync, farSync, first, second, third;
  renderer.render(near, ColorMethod::ThickExact, false, &nearSync, nullptr);
  renderer.render(far, ColorMethod::ThickExact, false, &farSync, nullptr);
  renderer.submit(near, ColorMethod::ThickExact);
  renderer.submit(far, ColorMethod::ThickExact);
  renderer.submit(near, ColorMethod::ThickExact);  // waits for the first
  ASSERT_TRUE(renderer.finish(&second, nullptr));
  ASSERT_TRUE(renderer.finish(&third, nullptr));
  EXPECT_FALSE(renderer.finish(&first, nullptr));
  EXPECT_NE(nearSync.triangles, farSync.triangles);
  EXPECT_EQ(second.triangles, farSync.triangles);
  EXPECT_EQ(third.triangles, nearSync.triangles);
  EXPECT_EQ(third.view.problemCells, nearSync.view.problemCells);
}

TEST_F(GpuFrame, LinearFieldAgainstTheReference) {
  const LoadedMesh box = testing::linearBox({3, 3, 3});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const Camera camera = obliqueCamera();
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rampRows());
  const Mesh tets = tetrahedralize(box.mesh);
  GpuRenderer renderer(context(), tets, scalar, makeTransferTable(rampRows(), "test"), camera.width, camera.height);
  // Stated per method (measured on this scene: average 7e-3, pixel-exp
  // 7e-4, thick-exact 4e-4 mean absolute error).
  const double meanBound[3] = {1.5e-2, 1.5e-3, 1e-3};
  for (ColorMethod method : {ColorMethod::Average, ColorMethod::PixelExp, ColorMethod::ThickExact}) {
    const ImageErrors e = compareImages(renderer.render(camera, method, true, nullptr, nullptr), truth);
    std::printf("method %s: mean %.2e max %.2e\n", methodName(method).data(), e.mean, e.max);
    EXPECT_LT(e.mean, meanBound[int(method)]) << method;
  }
}

// Breakpoints inside the field's range, extinction from 0.5 to 8 per unit:
// colour and opacity vary non-linearly along every ray.
std::vector<std::array<double, 5>> breakpointRows() {
  return {{-0.2, 0.1, 0.2, 0.9, 0.5},
          {0.25, 0.2, 0.9, 0.3, 4.0},
          {0.5, 0.95, 0.95, 0.2, 1.0},
          {0.7, 0.9, 0.3, 0.1, 8.0},
          {1.2, 0.6, 0.1, 0.5, 2.0}};
}

TEST_F(GpuFrame, PixelExactIsExactOnEveryZooTypeWithBreakpoints) {
  // pixel-exact integrates each pixel's own segment (DESIGN.md §3): on
  // planar pieces with a linear field it is the `linear` truth to float
  // rounding, whatever the cell's size or the transfer function. One cell
  // of each zoo type, and a 3x3x3 box of hexahedra, in perspective, whole
  // and as tetrahedra.
  struct Case {
    std::string name;
    LoadedMesh loaded;
  };
  std::vector<Case> cases;
  for (const char* type : {"tetra", "pyramid", "wedge", "hexahedron"}) {
    CellParams params;
    params.type = type;
    params.gradient = {0.6, -0.5, 0.9};
    params.offset = 0.1;
    cases.push_back({type, makeCells(params)});
  }
  BoxParams boxParams;
  boxParams.cells = {3, 3, 3};
  boxParams.gradient = {0.3, -0.4, 0.8};
  cases.push_back({"box", makeBox(boxParams)});
  const Camera camera = testing::obliqueBoxCamera(80, 60);
  const std::vector<std::array<double, 5>> rows = breakpointRows();
  for (const Case& c : cases) {
    const std::vector<double> scalar = c.loaded.mesh.findPointField("s")->values;
    const Image truth = linearReferenceImage(c.loaded.mesh, scalar, camera, rows);
    // Every mode on the box; a single cell's quads are planar, so there
    // none, problem and faces draw the same whole cell.
    std::vector<SubdivideMode> modes = {SubdivideMode::None, SubdivideMode::Tets};
    if (c.name == "box") modes = {SubdivideMode::None, SubdivideMode::Problem, SubdivideMode::Faces, SubdivideMode::Tets};
    for (SubdivideMode mode : modes) {
      GpuRenderer renderer(context(), c.loaded.mesh, scalar, makeTransferTable(rows, "test"), camera.width,
                           camera.height, mode, SortMode::Mpvo);
      const ImageErrors exact = compareImages(renderer.render(camera, ColorMethod::PixelExact, true, nullptr, nullptr), truth);
      const ImageErrors paper = compareImages(renderer.render(camera, ColorMethod::ThickExact, true, nullptr, nullptr), truth);
      const ImageErrors table =
          compareImages(renderer.render(camera, ColorMethod::Preintegrated, true, nullptr, nullptr), truth);
      std::printf("%s %s: pixel-exact mean %.2e max %.2e; preintegrated mean %.2e max %.2e; thick-exact mean %.2e "
                  "max %.2e\n",
                  c.name.c_str(), methodName(mode).data(), exact.mean, exact.max, table.mean, table.max, paper.mean,
                  paper.max);
      EXPECT_LE(exact.mean, 1e-4) << c.name << " " << mode;
      EXPECT_LE(exact.max, 1.0 / 255.0) << c.name << " " << mode;
      // The 64 x 64 x 128 table's own error (the bounds).
      EXPECT_LE(table.mean, 1e-3) << c.name << " " << mode;
      EXPECT_LE(table.max, 2e-2) << c.name << " " << mode;
      // The case is hard enough that the paper's interpolated colour is off.
      if (c.name == "box") {
        EXPECT_GT(paper.max, 4.0 * exact.max) << mode;
      }
    }
  }
}

TEST_F(GpuFrame, CellsAcrossTheNearPlaneAreClippedThere) {
  // camera.near well inside the box: the cells across the plane are drawn
  // as their parts beyond it (tetrahedra and wedges with the plane as a
  // face), the rays of the reference start there too, and pixel-exact is
  // exact again. Before, such cells were dropped.
  const LoadedMesh box = testing::linearBox({4, 4, 4});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = breakpointRows();
  Camera camera = testing::obliqueBoxCamera(80, 60);
  // Through the box's centre: its middle vertex lies on the plane.
  camera.nearDepth = glm::length(camera.lookAt - camera.eye);
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  for (SubdivideMode mode : {SubdivideMode::None, SubdivideMode::Tets})
    for (SortMode sort : {SortMode::Centroid, SortMode::Mpvo}) {
      GpuRenderer renderer(context(), box.mesh, scalar, makeTransferTable(rows, "test"), camera.width, camera.height,
                           mode, sort);
      GpuFrameStats stats;
      const ImageErrors e = compareImages(renderer.render(camera, ColorMethod::PixelExact, true, &stats, nullptr), truth);
      std::printf("%s %s: %llu clipped, %llu culled; mean %.2e max %.2e\n", methodName(mode).data(),
                  methodName(sort).data(), (unsigned long long)stats.clippedNearPlane,
                  (unsigned long long)stats.culledNearPlane, e.mean, e.max);
      EXPECT_GT(stats.clippedNearPlane, 20u);
      EXPECT_GT(stats.culledNearPlane, 0u);
      EXPECT_LE(e.mean, 1e-4) << mode << " " << sort;
      // The centroid order of tetrahedra is not exact (measured 6e-3 max).
      if (sort == SortMode::Mpvo) {
        EXPECT_LE(e.max, 1.0 / 255.0) << mode;
      }
    }
}

TEST_F(GpuFrame, EyeInsideTheShellDrawsWithEverySort) {
  // The eye inside the twisted shell: every sort runs (sxmpvo once crashed
  // in its cycle walk here) and the frame is drawn, clipped at the near
  // plane.
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml",
                                {"camera.width=64", "camera.height=48", "camera.eye=[0.0, 1.3, 1.5]",
                                 "camera.look_at=[-1.0, -1.0, 1.5]", "mesh.params.cells=[19, 13, 10]"});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  for (SortMode sort : {SortMode::Centroid, SortMode::Mpvo, SortMode::Mpvonc, SortMode::Sxmpvo}) {
    GpuRenderer renderer(context(), setup.renderMesh, setup.scalar, setup.transfer, scene.camera.width,
                         scene.camera.height, SubdivideMode::Tets, sort);
    GpuFrameStats stats;
    const Image image = renderer.render(scene.camera, ColorMethod::PixelExact, true, &stats, nullptr);
    double alpha = 0;
    for (const glm::vec4& p : image.pixels) alpha += p.a;
    EXPECT_GT(stats.clippedNearPlane, 0u) << sort;
    EXPECT_GT(alpha / double(image.pixels.size()), 0.3) << sort;
  }
}

TEST_F(GpuFrame, WarpedQuadsPastTheToleranceAreSplit) {
  // render.warp_tolerance: a whole cell's quadrilateral warped past it
  // takes part as its two triangles. With tolerance 0 every warped quad of
  // a twisted box is split, so `problem` draws what `faces` draws; with none
  // it keeps the paper's whole quads, whose interpolated depth is off
  // across the diagonal (thick-exact). Pixel-exact walks the cells'
  // tetrahedra (cell_walk.h), so it is exact either way, and so is faces.
  const LoadedMesh box = testing::linearBox({3, 3, 3}, 40);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const std::vector<std::array<double, 5>> rows = breakpointRows();
  const Camera camera = testing::obliqueBoxCamera(80, 60);
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rows);
  const g::TransferTable table = makeTransferTable(rows, "test");
  auto render = [&](SubdivideMode mode, double tolerance, ColorMethod color, uint64_t* split, bool byClass = true) {
    GpuRenderer renderer(context(), box.mesh, scalar, table, camera.width, camera.height, mode, SortMode::Mpvo,
                         tolerance);
    renderer.setWholeCellsByClass(byClass);
    if (split) *split = renderer.warpedQuadSlots();
    return renderer.render(camera, color, true, nullptr, nullptr);
  };
  const double inf = std::numeric_limits<double>::infinity();
  uint64_t splitAll = 0, splitNone = 0;
  const Image all = render(SubdivideMode::Problem, 0.0, ColorMethod::ThickExact, &splitAll);
  const Image paper = render(SubdivideMode::Problem, inf, ColorMethod::ThickExact, &splitNone);
  EXPECT_EQ(splitNone, 0u);
  EXPECT_GT(splitAll, 100u);
  const ImageErrors e = compareImages(all, truth), p = compareImages(paper, truth);
  // The same with every whole cell that no overlay class takes on the
  // general overlay (the paper's method throughout) instead of its
  // tetrahedra (setWholeCellsByClass).
  const ImageErrors overlaySplit =
      compareImages(render(SubdivideMode::Problem, 0.0, ColorMethod::ThickExact, nullptr, false), truth);
  const ImageErrors overlayWhole =
      compareImages(render(SubdivideMode::Problem, inf, ColorMethod::ThickExact, nullptr, false), truth);
  std::printf("twisted box, problem, thick-exact: %llu quad slots split: mean %.2e max %.2e; none split: mean %.2e "
              "max %.2e\n",
              (unsigned long long)splitAll, e.mean, e.max, p.mean, p.max);
  std::printf("the same on the general overlay: split mean %.2e max %.2e, none split mean %.2e max %.2e\n",
              overlaySplit.mean, overlaySplit.max, overlayWhole.mean, overlayWhole.max);
  EXPECT_LT(e.mean, p.mean);
  // The worst pixel lies in a cell no class takes either way (drawn as the
  // same tetrahedra in both), so the maxima may be equal.
  EXPECT_LE(e.max, p.max);
  EXPECT_LT(overlaySplit.mean, overlayWhole.mean);
  EXPECT_LT(overlaySplit.max, overlayWhole.max);
  // Measured: the tetrahedra beat the overlay (2.5e-3 / 0.236 against
  // 4.2e-3 / 0.266 split, 3.6e-3 / 0.236 against 4.8e-3 / 0.273 whole).
  EXPECT_LT(e.mean, overlaySplit.mean);
  EXPECT_LT(p.mean, overlayWhole.mean);
  EXPECT_LE(e.max, overlaySplit.max);
  for (const auto& [mode, tolerance] : {std::pair{SubdivideMode::Problem, 0.0}, std::pair{SubdivideMode::Problem, inf},
                                         std::pair{SubdivideMode::Faces, inf}}) {
    const ImageErrors exact = compareImages(render(mode, tolerance, ColorMethod::PixelExact, nullptr), truth);
    std::printf("pixel-exact, %s, tolerance %g: mean %.2e max %.2e\n", methodName(mode).data(), tolerance, exact.mean,
                exact.max);
    EXPECT_LE(exact.mean, 1e-6) << mode << " " << tolerance;
    EXPECT_LE(exact.max, 1e-4) << mode << " " << tolerance;
  }
}

TEST_F(GpuFrame, EverySortRunsOnEveryScene) {
  // Every scene of scenes/ (each with its own subdivide mode), small, with
  // each sort: it draws, and the exact sort reports no cycle except where
  // the scene is made of one. Scenes of real data past 20,000 cells (the
  // blunt fin, the combustor) take their own sort only: four sorts of them
  // cost 3 minutes under the sanitizers.
  std::vector<std::filesystem::path> scenes;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(CELLPROJ_SOURCE_DIR) + "/scenes"))
    if (entry.path().extension() == ".toml") scenes.push_back(entry.path());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_GE(scenes.size(), 6u);
  for (const auto& path : scenes) {
    const Scene scene = loadScene(path.string(), {"camera.width=48", "camera.height=36"});
    const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
    const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
    std::vector<SortMode> sorts{SortMode::Centroid, SortMode::Mpvo, SortMode::Mpvonc, SortMode::Sxmpvo};
    if (sceneMesh.loaded.mesh.cellCount() > 20000) sorts = {scene.sort};
    for (SortMode sort : sorts) {
      GpuRenderer renderer(context(), setup.renderMesh, setup.scalar, setup.transfer, scene.camera.width,
                           scene.camera.height, setup.subdivide, sort);
      GpuFrameStats stats;
      const Image image = renderer.render(scene.camera, setup.color, true, &stats, nullptr);
      float alpha = 0;
      for (const glm::vec4& p : image.pixels) alpha = std::max(alpha, p.a);
      EXPECT_GT(alpha, 0.05f) << path << " sort " << int(sort);
      if (sort == SortMode::Sxmpvo && path.stem() == "three_sticks") {
        EXPECT_GE(stats.cycleBreaks, 1u);
      }
    }
  }
}

TEST_F(GpuFrame, SortsAgainstTheReferenceOnNonConvexMeshes) {
  // What exactness buys in the image: each sort with subdivide = tets (the
  // geometry exact), thick-exact colour, against the `linear` reference,
  // on the order checker's non-convex cases.
  const std::vector<std::array<double, 5>> rows = {{0.0, 0.1, 0.2, 0.9, 3.0}, {1.0, 0.9, 0.1, 0.1, 3.0}};
  for (const testing::NonConvexCase& c : testing::nonConvexCases()) {
    std::vector<double> scalar(c.mesh.pointCount());
    double low = 1e300, high = -1e300;
    // Linear in space, so that pieces across a gap differ in colour.
    auto field = [](const Vec3& p) { return p.x - 1.5 * p.z; };
    for (const Vec3& p : c.mesh.points) low = std::min(low, field(p)), high = std::max(high, field(p));
    for (size_t k = 0; k < scalar.size(); ++k) scalar[k] = (field(c.mesh.points[k]) - low) / (high - low);
    const Image truth = linearReferenceImage(c.mesh, scalar, c.camera, rows);
    ImageErrors errors[4];
    const SortMode sorts[4] = {SortMode::Centroid, SortMode::Mpvo, SortMode::Mpvonc, SortMode::Sxmpvo};
    for (int k = 0; k < 4; ++k) {
      GpuRenderer renderer(context(), c.mesh, scalar, makeTransferTable(rows, "test"), c.camera.width,
                           c.camera.height, SubdivideMode::Tets, sorts[k]);
      errors[k] = compareImages(renderer.render(c.camera, ColorMethod::ThickExact, true, nullptr, nullptr), truth);
    }
    std::printf("%s: mean / max error centroid %.2e / %.3f, mpvo %.2e / %.3f, mpvonc %.2e / %.3f, sxmpvo %.2e / %.3f\n",
                c.name, errors[0].mean, errors[0].max, errors[1].mean, errors[1].max, errors[2].mean, errors[2].max,
                errors[3].mean, errors[3].max);
    // The exact order leaves the colour method's error (measured: at most
    // 1.1e-3 mean, on the long slab); no sort does visibly better. The
    // wrong orders show where their pairs cover pixels (measured: mpvo
    // 0.046 max on two blocks, 0.079 on the shell; centroid 0.012 on the
    // U, 0.023 on the comb; sxmpvo 0.002-0.006 there).
    EXPECT_LT(errors[3].mean, 1.2e-3) << c.name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(errors[3].mean, errors[k].mean + 2e-6) << c.name << " sort " << k;
      EXPECT_LE(errors[3].max, errors[k].max + 1.0 / 255.0) << c.name << " sort " << k;
    }
  }
}

TEST_F(GpuFrame, EyeInsideTrianglesMatchTheirCpuTwin) {
  // The eye inside the box, the near plane through the cells around it:
  // the device's triangles (read back) equal the twin's, vertex for vertex,
  // and so does its image. The twin's raster is exact against the
  // reference there (FrameTwin.EyeInsideTheBoxMatchesTheReference). The
  // image matched only once pixel-exact stopped reading interpolated
  // attributes (it walks the cell, cell_walk.h): lavapipe's clipping of the
  // triangles that reach far outside the view changed them (4.9e-3 mean,
  // 0.026 max).
  const LoadedMesh box = testing::linearBox({4, 4, 4});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const g::TransferTable table = makeTransferTable(rampRows(), "test");
  const Camera camera = testing::eyeInsideBoxCamera(48, 36);
  GpuRenderer renderer(context(), box.mesh, scalar, table, camera.width, camera.height, SubdivideMode::Tets);
  GpuFrameStats stats;
  const Image gpuImage = renderer.render(camera, ColorMethod::PixelExact, true, &stats, nullptr);
  CellFrameBuilder builder(box.mesh, scalar, SubdivideMode::Tets);
  CellFrame frame;
  builder.build(camera, ColorMethod::PixelExact, &frame);
  ASSERT_GT(frame.clippedNearPlane, 0u);
  std::vector<g::uvec2> records;
  const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table, &records);
  const std::vector<g::RasterVertex> gpuVertices = renderer.readTriangles();
  ASSERT_EQ(gpuVertices.size(), vertices.size());
  size_t differing = 0;
  for (size_t k = 0; k < vertices.size(); ++k) {
    const g::vec4 d = glm::abs(gpuVertices[k].geometry - vertices[k].geometry);
    const float scale = 1e-4f * (1.0f + glm::length(vertices[k].geometry));
    // The colour's bits name the vertex's record and face (perPixelVertexColor).
    differing += d.x + d.y + d.z + d.w > scale ||
                 glm::floatBitsToUint(gpuVertices[k].color) != glm::floatBitsToUint(vertices[k].color);
  }
  EXPECT_EQ(differing, 0u);
  const ImageErrors e =
      compareImages(gpuImage, rasterizeOnCpu(frame, vertices, table, camera.width, camera.height, records));
  std::printf("eye inside: %zu triangles; device raster against the twin's: mean %.2e max %.2e\n",
              vertices.size() / 3, e.mean, e.max);
  EXPECT_LT(e.mean, 1e-6);
}

TEST_F(GpuFrame, EyeInsideThickExactVerticesMatchTheirCpuTwin) {
  // As above with a thick-vertex method: the corners the near plane makes
  // (points past the mesh's) take their colour from the transfer function
  // the renderer evaluates per frame after the frame's points
  // (FrameConstants.crossingTransfer), the mesh's corners from the table
  // made once. Both must equal the twin's, which evaluates every vertex.
  const LoadedMesh box = testing::linearBox({4, 4, 4});
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const g::TransferTable table = makeTransferTable(breakpointRows(), "test");
  const Camera camera = testing::eyeInsideBoxCamera(48, 36);
  GpuRenderer renderer(context(), box.mesh, scalar, table, camera.width, camera.height, SubdivideMode::Tets);
  renderer.render(camera, ColorMethod::ThickExact, false, nullptr, nullptr);
  CellFrameBuilder builder(box.mesh, scalar, SubdivideMode::Tets);
  CellFrame frame;
  builder.build(camera, ColorMethod::ThickExact, &frame);
  ASSERT_GT(frame.points.size(), box.mesh.pointCount());  // there are crossings
  const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table, nullptr);
  const std::vector<g::RasterVertex> gpuVertices = renderer.readTriangles();
  ASSERT_EQ(gpuVertices.size(), vertices.size());
  size_t differing = 0;
  for (size_t k = 0; k < vertices.size(); ++k) {
    const float geometry = glm::length(gpuVertices[k].geometry - vertices[k].geometry);
    const float color = glm::length(gpuVertices[k].color - vertices[k].color);
    differing += geometry > 1e-4f * (1.0f + glm::length(vertices[k].geometry)) ||
                 color > 1e-5f * (1.0f + glm::length(vertices[k].color));
  }
  EXPECT_EQ(differing, 0u) << "of " << vertices.size();
}

TEST_F(GpuFrame, FlyThroughTheShell) {
  // 30 frames along a path that enters the default twisted shell, passes
  // through it and leaves: every frame against the reference, whose
  // rays start at the same near plane.
  const Scene scene = loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml",
                                {"camera.width=64", "camera.height=48"});
  const SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
  const LinearReference reference(setup.renderMesh, setup.scalar);
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  const SegmentIntegral integral = transferIntegral(transfer);  // holds a reference to transfer
  GpuRenderer tets(context(), setup.renderMesh, setup.scalar, setup.transfer, 64, 48, SubdivideMode::Tets,
                   SortMode::Sxmpvo);
  GpuRenderer problem(context(), setup.renderMesh, setup.scalar, setup.transfer, 64, 48, SubdivideMode::Problem,
                      SortMode::Sxmpvo);
  // From outside on one side, into the shell's wall, through its hollow and
  // out, looking along the way (the last third sees nothing).
  const Vec3 start{4.0, 2.5, 1.4}, end{-4.0, -2.5, 1.6};
  double worstTetsMean = 0, worstTetsMax = 0, worstProblemMean = 0;
  uint64_t clippedFrames = 0;
  for (int frame = 0; frame < 30; ++frame) {
    Camera camera = scene.camera;
    camera.eye = start + (end - start) * (frame / 29.0);
    camera.lookAt = camera.eye + (end - start);
    const Image truth = reference.render(camera, integral, {}, nullptr);
    GpuFrameStats stats;
    const ImageErrors t = compareImages(tets.render(camera, ColorMethod::PixelExact, true, &stats, nullptr), truth);
    clippedFrames += stats.clippedNearPlane > 0;
    const ImageErrors p = compareImages(problem.render(camera, ColorMethod::PixelExact, true, nullptr, nullptr), truth);
    worstTetsMean = std::max(worstTetsMean, t.mean);
    worstTetsMax = std::max(worstTetsMax, t.max);
    worstProblemMean = std::max(worstProblemMean, p.mean);
    // The bounds: tets' mean and max, and problem's mean (whole
    // cells walk their tetrahedra, cell_walk.h; up to 1.1e-2 when their
    // scalar was linear between their faces).
    EXPECT_LE(t.mean, 2e-4) << "frame " << frame;
    EXPECT_LE(t.max, 1e-2) << "frame " << frame;
    EXPECT_LE(p.mean, 1e-3) << "frame " << frame;
  }
  std::printf("fly-through, worst frame: tets mean %.2e max %.2e; problem mean %.2e; %llu frames clipped\n",
              worstTetsMean, worstTetsMax, worstProblemMean, (unsigned long long)clippedFrames);
  EXPECT_GE(clippedFrames, 5u);
}

}  // namespace
}  // namespace cellproj
