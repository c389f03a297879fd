// The whole frame on the CPU twins (cell_frame + cpu_twin) against the
// `linear` reference: this is what the GPU path must reproduce.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/generators.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"
#include "support/meshes.h"
#include "support/reference_optics.h"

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
  std::vector<uint32_t> records;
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
    std::vector<uint32_t> records;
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

}  // namespace
}  // namespace cellproj
