// The frame on the Vulkan device (lavapipe here), validation on: against
// its CPU twins (same inputs, same outputs) and against the `linear`
// reference where the method is exact.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/generators.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/scene_render.h"
#include "engine/render/gpu_renderer.h"
#include "gpu/gpu_test_support.h"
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
    for (int method : {g::kColorPixelExp, g::kColorThickExact}) {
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
  BoxParams params;
  params.cells = {2, 3, 2};
  params.gradient = {0.3, -0.4, 0.8};
  params.twistDeg = 40;  // warped quads: split faces take part too
  const LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const g::TransferTable table = makeTransferTable(rampRows(), "test");
  const Mesh tets = tetrahedralize(box.mesh);
  for (bool ortho : {false, true})
    for (const Mesh* mesh : {&box.mesh, &tets}) {
      Camera camera = obliqueCamera();
      camera.ortho = ortho;
      camera.orthoHeight = 2.5;
      GpuRenderer renderer(context(), *mesh, scalar, table, camera.width, camera.height);
      for (int method : {g::kColorAverage, g::kColorPixelExp, g::kColorThickExact}) {
        GpuFrameStats stats;
        const Image gpuImage = renderer.render(camera, method, true, &stats, nullptr);
        CellFrameBuilder builder(*mesh, scalar);
        CellFrame frame;
        builder.build(camera, method, &frame);
        const std::vector<g::RasterVertex> vertices = projectFrameOnCpu(frame, table);
        EXPECT_EQ(stats.triangles, vertices.size() / 3) << "ortho " << ortho << " method " << method;
        const Image twin = rasterizeOnCpu(vertices, frame.constants, camera.width, camera.height);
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
  renderer.render(near, g::kColorThickExact, false, &nearSync, nullptr);
  renderer.render(far, g::kColorThickExact, false, &farSync, nullptr);
  renderer.submit(near, g::kColorThickExact);
  renderer.submit(far, g::kColorThickExact);
  renderer.submit(near, g::kColorThickExact);  // waits for the first
  ASSERT_TRUE(renderer.finish(&second, nullptr));
  ASSERT_TRUE(renderer.finish(&third, nullptr));
  EXPECT_FALSE(renderer.finish(&first, nullptr));
  EXPECT_NE(nearSync.triangles, farSync.triangles);
  EXPECT_EQ(second.triangles, farSync.triangles);
  EXPECT_EQ(third.triangles, nearSync.triangles);
  EXPECT_EQ(third.view.problemCells, nearSync.view.problemCells);
}

TEST_F(GpuFrame, LinearFieldAgainstTheReference) {
  BoxParams params;
  params.cells = {3, 3, 3};
  params.gradient = {0.3, -0.4, 0.8};
  const LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  const Camera camera = obliqueCamera();
  const Image truth = linearReferenceImage(box.mesh, scalar, camera, rampRows());
  const Mesh tets = tetrahedralize(box.mesh);
  GpuRenderer renderer(context(), tets, scalar, makeTransferTable(rampRows(), "test"), camera.width, camera.height);
  // Stated per method (measured on this scene: average 7e-3, pixel-exp
  // 7e-4, thick-exact 4e-4 mean absolute error).
  const double meanBound[3] = {1.5e-2, 1.5e-3, 1e-3};
  for (int method : {g::kColorAverage, g::kColorPixelExp, g::kColorThickExact}) {
    const ImageErrors e = compareImages(renderer.render(camera, method, true, nullptr, nullptr), truth);
    std::printf("method %d: mean %.2e max %.2e\n", method, e.mean, e.max);
    EXPECT_LT(e.mean, meanBound[method]) << method;
  }
}

}  // namespace
}  // namespace cellproj
