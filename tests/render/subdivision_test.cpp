// The subdivision modes on the device (engine/view's pool through the
// frame): watertightness on a twisted box, where every quadrilateral is
// warped, and stability with the eye on and across face planes.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/error.h"
#include "engine/io/generators.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"
#include "gpu/gpu_test_support.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;
using Subdivision = cellproj::testing::GpuTest;

// Constant colour and extinction: opacity depends only on the length inside
// the mesh, so any gap or overlap between projected pieces shows in alpha.
std::vector<std::array<double, 5>> constantRows() { return {{0.0, 1.0, 1.0, 1.0, 2.0}, {1.0, 1.0, 1.0, 1.0, 2.0}}; }

struct AlphaErrors {
  double mean = 0, max = 0, fractionOver = 0;  // fractionOver: pixels off by more than 1e-3
};

AlphaErrors alphaErrors(const Image& a, const Image& b) {
  AlphaErrors e;
  size_t over = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = std::abs(double(a.pixels[k].a) - double(b.pixels[k].a));
    e.mean += d;
    e.max = std::max(e.max, d);
    over += d > 1e-3;
  }
  e.mean /= double(a.pixels.size());
  e.fractionOver = double(over) / double(a.pixels.size());
  return e;
}

LoadedMesh twistedBox() {
  BoxParams params;
  params.cells = {3, 3, 3};
  params.twistDeg = 75;
  return makeBox(params);
}

TEST_F(Subdivision, FacesAndTetsAreWatertightOnATwistedBox) {
  const LoadedMesh box = twistedBox();
  const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
  for (bool ortho : {false, true}) {
    Camera camera;
    camera.eye = {2.4, -1.7, 2.0};
    camera.lookAt = {0.5, 0.5, 0.5};
    camera.fovYDeg = 40;
    camera.ortho = ortho;
    camera.orthoHeight = 2.2;
    camera.width = 96;
    camera.height = 72;
    const Image truth = testing::linearReferenceImage(box.mesh, scalar, camera, constantRows());
    double meanOf[4] = {0, 0, 0, 0};
    for (SubdivideMode mode : {SubdivideMode::None, SubdivideMode::Problem, SubdivideMode::Faces, SubdivideMode::Tets}) {
      GpuRenderer renderer(context(), box.mesh, scalar, makeTransferTable(constantRows(), "test"), camera.width,
                           camera.height, mode);
      GpuFrameStats stats;
      const Image image = renderer.render(camera, ColorMethod::PixelExp, true, &stats, nullptr);
      const AlphaErrors e = alphaErrors(image, truth);
      std::printf("%s %s: alpha mean %.2e max %.2e over 1e-3 %.4f (problem cells %llu)\n", ortho ? "ortho" : "persp",
                  methodName(mode).data(), e.mean, e.max, e.fractionOver, (unsigned long long)stats.view.problemCells);
      RecordProperty(std::string(ortho ? "ortho_" : "persp_") + std::string(methodName(mode)) + "_alpha_max",
                     std::to_string(e.max));
      meanOf[int(mode)] = e.mean;
      if (mode == SubdivideMode::Faces || mode == SubdivideMode::Tets) {
        // The same planar triangles as the reference: float rounding only
        // (measured: mean 1e-7, max 3e-5).
        EXPECT_LT(e.mean, 1e-6) << std::string(methodName(mode)) << " ortho " << ortho;
        EXPECT_LT(e.max, 1e-4) << std::string(methodName(mode)) << " ortho " << ortho;
      }
    }
    // `problem` splits the cells a ray can cross twice; what is left is the
    // paper's §4 inconsistency: a piece that spans a whole warped quad's
    // diagonal interpolates depth linearly across it (measured: problem
    // 1.9e-3 / 2.3e-3 mean, none 4.5e-3 / 5.3e-3).
    EXPECT_LT(meanOf[int(SubdivideMode::Problem)], 0.6 * meanOf[int(SubdivideMode::None)]) << "ortho " << ortho;
  }
}

TEST_F(Subdivision, EyeOnAndAcrossFacePlanesIsStable) {
  // The eye moves across the plane x = 1 of interior faces (and, twisted,
  // across the planes of warped halves near it): on the plane the arrows
  // say so and the frame renders. Constant optics make `faces` and `tets`
  // exact, so any flicker between neighbouring eyes would be geometry;
  // `problem` switches cells between whole and split as arrows flip, and
  // is held to its stated error instead (the watertightness test's).
  for (double twist : {0.0, 40.0}) {
    BoxParams params;
    params.cells = {2, 2, 2};
    params.size = {2.0, 2.0, 2.0};
    params.twistDeg = twist;
    const LoadedMesh box = makeBox(params);
    const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
    for (SubdivideMode mode : {SubdivideMode::Problem, SubdivideMode::Faces, SubdivideMode::Tets}) {
      GpuRenderer renderer(context(), box.mesh, scalar, makeTransferTable(constantRows(), "test"), 64, 48, mode);
      Image previous;
      for (double dx : {-1e-9, 0.0, 1e-9}) {
        Camera camera;
        camera.eye = {1.0 + dx, -3.0, 0.7};
        camera.lookAt = {1.0, 1.0, 1.0};
        camera.width = 64;
        camera.height = 48;
        GpuFrameStats stats;
        const Image image = renderer.render(camera, ColorMethod::PixelExp, true, &stats, nullptr);
        if (dx == 0.0 && twist == 0.0) {
          EXPECT_EQ(stats.view.onPlaneArrows, 8u);  // the interior quads at x = 1
        }
        const Image truth = testing::linearReferenceImage(box.mesh, scalar, camera, constantRows());
        const testing::ImageErrors e = testing::compareImages(image, truth);
        const std::string what = concat("twist ", twist, " ", std::string(methodName(mode)), " dx ", dx);
        std::printf("%s: mean %.2e max %.2e\n", what.c_str(), e.mean, e.max);
        if (mode == SubdivideMode::Problem) {
          // Planar: exact. Twisted 40 degrees over two cells and seen at a
          // grazing angle, the §4 inconsistency of whole warped quads
          // (measured: mean 1.1e-2 to 1.2e-2, max 0.13 to 0.16).
          EXPECT_LT(e.mean, twist == 0.0 ? 1e-6 : 1.5e-2) << what;
          EXPECT_LT(e.max, twist == 0.0 ? 1e-4 : 0.2) << what;
          continue;
        }
        EXPECT_LT(e.max, 1e-4) << what;
        if (!previous.pixels.empty()) {
          EXPECT_LT(testing::compareImages(image, previous).max, 1e-4) << what;
        }
        previous = image;
      }
    }
  }
}

TEST_F(Subdivision, ExtremeTwistStaysWatertightInFacesAndTets) {
  // 270 degrees over three cells: cells become reflex at their own edges
  // (always subdivided) and folds are reflex everywhere; the split modes
  // still tile exactly.
  BoxParams params;
  params.cells = {3, 3, 3};
  params.twistDeg = 270;
  const LoadedMesh box = makeBox(params);
  const std::vector<double> scalar(box.mesh.pointCount(), 0.5);
  Camera camera;
  camera.eye = {2.4, -1.7, 2.0};
  camera.lookAt = {0.5, 0.5, 0.5};
  camera.fovYDeg = 40;
  camera.width = 80;
  camera.height = 60;
  const Image truth = testing::linearReferenceImage(box.mesh, scalar, camera, constantRows());
  for (SubdivideMode mode : {SubdivideMode::Problem, SubdivideMode::Faces, SubdivideMode::Tets}) {
    GpuRenderer renderer(context(), box.mesh, scalar, makeTransferTable(constantRows(), "test"), camera.width,
                         camera.height, mode);
    GpuFrameStats stats;
    const AlphaErrors e = alphaErrors(renderer.render(camera, ColorMethod::PixelExp, true, &stats, nullptr), truth);
    std::printf("%s: alpha mean %.2e max %.2e; problem %llu, always %llu\n", methodName(mode).data(), e.mean, e.max,
                (unsigned long long)stats.view.problemCells, (unsigned long long)stats.view.alwaysSubdivided);
    EXPECT_GT(stats.view.alwaysSubdivided, 0u);
    if (mode != SubdivideMode::Problem) {
      EXPECT_LT(e.mean, 1e-6) << std::string(methodName(mode));
      EXPECT_LT(e.max, 1e-4) << std::string(methodName(mode));
    }
  }
}

}  // namespace
}  // namespace cellproj
