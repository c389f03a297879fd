// The whole frame on the CPU twins (cell_frame + cpu_twin) against the
// `linear` reference: this is what the GPU path must reproduce.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/generators.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/reference.h"
#include "engine/reference/tet_mesh.h"
#include "engine/render/cpu_twin.h"
#include "engine/render/scene_render.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;

struct Transfer {
  TransferFunction cpu;
  g::TransferTable gpu;
};

Transfer makeTransfer(const std::vector<std::array<double, 5>>& rows) {
  g::TransferTable table{};
  for (size_t k = 0; k < rows.size(); ++k) {
    table.nodes[k] = g::vec4(float(rows[k][1]), float(rows[k][2]), float(rows[k][3]), float(rows[k][4]));
    table.scalars[k / 4][k % 4] = float(rows[k][0]);
  }
  table.count = g::ivec4(int(rows.size()), 0, 0, 0);
  return {TransferFunction::fromRows(rows), table};
}

Image referenceImage(const Mesh& mesh, const std::vector<double>& scalar, const Camera& camera, const TransferFunction& tf) {
  LinearReference reference(mesh, scalar);
  return reference.render(
      camera,
      [&](double sf, double sb, double l) {
        const SegmentOptics o = integrateSegment(tf, sf, sb, l);
        return SegmentColor{o.rgb.r, o.rgb.g, o.rgb.b, o.alpha};
      },
      {}, nullptr);
}


struct Errors {
  double mean = 0, max = 0;
};

Errors compare(const Image& a, const Image& b) {
  Errors e;
  for (size_t k = 0; k < a.pixels.size(); ++k)
    for (int c = 0; c < 4; ++c) {
      const double d = std::abs(double(a.pixels[k][c]) - double(b.pixels[k][c]));
      e.mean += d;
      e.max = std::max(e.max, d);
    }
  e.mean /= double(a.pixels.size() * 4);
  return e;
}

Image twinImage(const Mesh& mesh, const std::vector<double>& scalar, const Camera& camera, const g::TransferTable& table,
                int method) {
  CellFrameBuilder builder(mesh, scalar);
  CellFrame frame;
  builder.build(camera, method, &frame);
  return rasterizeOnCpu(projectFrameOnCpu(frame, table), frame.constants, camera.width, camera.height);
}

Camera obliqueCamera() {
  Camera camera;
  camera.eye = {2.6, -1.9, 2.2};
  camera.lookAt = {0.5, 0.5, 0.5};
  camera.fovYDeg = 40;
  camera.width = 48;
  camera.height = 36;
  return camera;
}

TEST(FrameTwin, ConstantCellsAreExactWithPixelExpAndThickExact) {
  // Constant colour and extinction: pixel-exp and thick-exact are exact.
  BoxParams params;
  params.cells = {2, 3, 2};
  LoadedMesh box = makeBox(params);
  const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
  Transfer tf = makeTransfer({{0.0, 0.9, 0.5, 0.2, 3.0}, {1.0, 0.9, 0.5, 0.2, 3.0}});
  const Camera camera = obliqueCamera();
  const Image truth = referenceImage(box.mesh, scalar, camera, tf.cpu);
  for (int method : {g::kColorPixelExp, g::kColorThickExact}) {
    for (bool tets : {false, true}) {
      const Mesh mesh = tets ? tetrahedralize(box.mesh) : box.mesh;
      const Errors e = compare(twinImage(mesh, scalar, camera, tf.gpu, method), truth);
      std::printf("method %d tets %d: mean %.2e max %.2e\n", method, int(tets), e.mean, e.max);
      EXPECT_LT(e.mean, 1e-3) << method << " tets " << tets;
      EXPECT_LT(e.max, 1.0 / 255.0) << method << " tets " << tets;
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
  Transfer tf = makeTransfer({{0.0, 0.2, 0.4, 1.0, 1.0}, {1.0, 1.0, 0.3, 0.1, 4.0}});
  Camera camera;
  camera.ortho = true;
  camera.orthoHeight = 0.8;
  camera.eye = {0.5, 0.5, 4.0};
  camera.lookAt = {0.5, 0.5, 0.0};
  camera.up = {0, 1, 0};
  camera.width = camera.height = 16;
  const Image truth = referenceImage(box.mesh, scalar, camera, tf.cpu);
  const Errors e = compare(twinImage(box.mesh, scalar, camera, tf.gpu, g::kColorThickExact), truth);
  EXPECT_LT(e.mean, 1e-3);
  EXPECT_LT(e.max, 1.0 / 255.0);
}

TEST(FrameTwin, LinearFieldPerspectiveErrorsAreSmall) {
  BoxParams params;
  params.cells = {3, 3, 3};
  params.gradient = {0.3, -0.4, 0.8};
  LoadedMesh box = makeBox(params);
  const std::vector<double> scalar = box.mesh.findPointField("s")->values;
  Transfer tf = makeTransfer({{-0.4, 0.1, 0.2, 0.9, 0.5}, {0.3, 0.9, 0.9, 0.9, 2.5}, {1.2, 0.9, 0.1, 0.1, 6.0}});
  const Camera camera = obliqueCamera();
  const Image truth = referenceImage(box.mesh, scalar, camera, tf.cpu);
  for (int method : {g::kColorAverage, g::kColorPixelExp, g::kColorThickExact}) {
    const Errors e = compare(twinImage(tetrahedralize(box.mesh), scalar, camera, tf.gpu, method), truth);
    RecordProperty("method" + std::to_string(method) + "_mean", std::to_string(e.mean));
    std::printf("method %d: mean %.2e max %.2e\n", method, e.mean, e.max);
    EXPECT_LT(e.mean, 0.02) << method;
  }
}

}  // namespace
}  // namespace cellproj
