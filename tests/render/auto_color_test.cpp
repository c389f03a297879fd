// color = auto (engine/render/auto_color.h): the per-cell estimate, and the
// GPU frame that mixes thick-exact and pixel-exact cells in one order,
// validation on. Against the linear reference on the scenes its constant
// was measured on (the default shell, bluntfin, combustor).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/io/scene.h"
#include "engine/render/auto_color.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"
#include "gpu/gpu_test_support.h"
#include "support/reference_optics.h"

namespace cellproj {
namespace {

using testing::compareImages;
using testing::ImageErrors;
using testing::linearReferenceImage;

using AutoColorFrame = cellproj::testing::GpuTest;

glsl::TransferTable rampTable() {
  // Linear from 0 to 0.5, a breakpoint at 0.5 (colour bends), constant
  // above 0.8.
  return makeTransferTable({{0.0, 0.1, 0.2, 0.9, 1.0}, {0.5, 0.9, 0.9, 0.2, 4.0}, {0.8, 0.5, 0.1, 0.1, 4.0},
                            {1.0, 0.5, 0.1, 0.1, 4.0}},
                           "test");
}

TEST(AutoColor, EstimateGrowsWithWhatThickExactInterpolatesBadly) {
  const AutoColor estimate(rampTable());
  // Constant transfer function over the range: nothing to get wrong.
  EXPECT_EQ(estimate.cellEstimate(0.85f, 0.95f, 1.0f), 0.0);
  // No depth, no error.
  EXPECT_EQ(estimate.cellEstimate(0.1f, 0.4f, 0.0f), 0.0);
  const double linear = estimate.cellEstimate(0.1f, 0.4f, 0.2f);
  const double acrossBreakpoint = estimate.cellEstimate(0.35f, 0.65f, 0.2f);
  EXPECT_GT(linear, 0.0);
  EXPECT_GT(acrossBreakpoint, 2 * linear);
  EXPECT_GT(estimate.cellEstimate(0.1f, 0.4f, 2.0f), linear);  // thicker: more attenuation, more opacity
  // NaN scalars: unknown, so the most (pixel-exact draws it).
  EXPECT_EQ(estimate.cellEstimate(NAN, 0.4f, 0.2f), 1.0);
}

struct Loaded {  // a scene file with its render setup
  Scene scene;
  RenderSetup setup;
};

Loaded load(const std::string& name) {
  Loaded l{loadScene(std::string(CELLPROJ_SOURCE_DIR) + "/scenes/" + name + ".toml", {}), {}};
  const SceneMesh mesh = prepareSceneMesh(l.scene, false);
  l.setup = prepareRender(l.scene, mesh.loaded.mesh);
  return l;
}

Image truthOf(const Loaded& l) {
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : l.scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  return linearReferenceImage(l.setup.renderMesh, l.setup.scalar, l.scene.camera, rows);
}

TEST_F(AutoColorFrame, TheEndsAreTheTwoMethods) {
  // max_error 0: every cell pixel-exact; 1: every cell thick-exact (one
  // draw). Each frame then equals that method's own frame, although its
  // cells run through the other group's lists and pipelines.
  const Loaded l = load("twisted_shell");
  Camera camera = l.scene.camera;
  camera.width = 200;
  camera.height = 145;
  const auto renderer = makeRenderer(context(), l.setup, camera.width, camera.height);
  GpuFrameStats stats;
  const Image thick = renderer->render(camera, ColorMethod::ThickExact, true, nullptr, nullptr);
  const Image exact = renderer->render(camera, ColorMethod::PixelExact, true, nullptr, nullptr);
  renderer->setMaxError(0);
  const Image allExact = renderer->render(camera, ColorMethod::Auto, true, &stats, nullptr);
  EXPECT_EQ(stats.autoColor.thickCells, 0u);
  EXPECT_GT(stats.autoColor.exactCells, 0u);
  EXPECT_LT(compareImages(allExact, exact).max, 1e-5);
  renderer->setMaxError(1);
  const Image allThick = renderer->render(camera, ColorMethod::Auto, true, &stats, nullptr);
  EXPECT_EQ(stats.autoColor.exactCells, 0u);
  EXPECT_EQ(stats.rasterDraws, 1u);
  EXPECT_EQ(compareImages(allThick, thick).max, 0.0);
  // Between them, many runs of each, and the image between the two.
  renderer->setMaxError(1e-4);
  const Image mixed = renderer->render(camera, ColorMethod::Auto, true, &stats, nullptr);
  EXPECT_GT(stats.autoColor.exactCells, 1000u);
  EXPECT_GT(stats.autoColor.thickCells, 1000u);
  EXPECT_GT(stats.rasterDraws, 100u);
  EXPECT_LT(compareImages(mixed, exact).mean, compareImages(thick, exact).mean / 2);
}

TEST_F(AutoColorFrame, MeetsMaxErrorOnTheShellAndThreeRealFiles) {
  // issue 13: auto with E = 1e-3 meets E against the reference on the
  // default shell and two real files (measured at these sizes: shell
  // 6.7e-4 / 9.4e-5 at 1e-3 / 1e-4, bluntfin 4.3e-4 / 7.1e-5, combustor
  // 2.9e-4 / 6.2e-5), with most cells still thick-exact at 1e-3; and on
  // one file the constant was not fitted on (spx_tet: 2.7e-4 / 8.9e-6).
  for (const char* name : {"twisted_shell", "bluntfin", "combustor", "spx_tet"}) {
    const Loaded l = load(name);
    const Image truth = truthOf(l);
    const auto renderer = makeRenderer(context(), l.setup, l.scene.camera.width, l.scene.camera.height);
    const double thickMean =
        compareImages(renderer->render(l.scene.camera, ColorMethod::ThickExact, true, nullptr, nullptr), truth).mean;
    for (double maxError : {1e-3, 1e-4}) {
      renderer->setMaxError(maxError);
      GpuFrameStats stats;
      const Image image = renderer->render(l.scene.camera, ColorMethod::Auto, true, &stats, nullptr);
      const ImageErrors e = compareImages(image, truth);
      std::printf("%s E=%g: mean %.3e (thick-exact %.3e), estimate %.3e, %llu of %llu cells pixel-exact\n", name,
                  maxError, e.mean, thickMean, stats.autoColor.estimate, (unsigned long long)stats.autoColor.exactCells,
                  (unsigned long long)(stats.autoColor.exactCells + stats.autoColor.thickCells));
      EXPECT_LE(e.mean, maxError) << name;
      EXPECT_LE(stats.autoColor.estimate, maxError) << name;
      if (maxError == 1e-3) {
        EXPECT_LT(stats.autoColor.exactCells, stats.autoColor.thickCells) << name;
      }
    }
  }
}

TEST_F(AutoColorFrame, SubdivideAutoKeepsWholeWhatFitsMaxError) {
  // subdivide = auto: of the cells `problem` splits, those whose estimate
  // (opacity times projected box) fits max_error stay whole. 0: none does,
  // and the frame is problem's; 1: every fold-conflict cell does (the
  // cycle passes still split the cells on cycles). Between, on the default
  // shell with pixel-exact (measured 5.9e-5 at 1e-4, 3.4e-6 at 1e-5, where
  // problem is 8.7e-7 and none 1.0e-4), E is met.
  Loaded l = load("twisted_shell");
  const Image truth = truthOf(l);
  const Image problem = [&] {
    const auto renderer = makeRenderer(context(), l.setup, l.scene.camera.width, l.scene.camera.height);
    return renderer->render(l.scene.camera, ColorMethod::PixelExact, true, nullptr, nullptr);
  }();
  l.setup.subdivide = SubdivideMode::Auto;
  const auto renderer = makeRenderer(context(), l.setup, l.scene.camera.width, l.scene.camera.height);
  GpuFrameStats stats;
  renderer->setMaxError(0);
  const Image none = renderer->render(l.scene.camera, ColorMethod::PixelExact, true, &stats, nullptr);
  EXPECT_EQ(stats.view.autoKeptWhole, 0u);
  EXPECT_EQ(compareImages(none, problem).max, 0.0);
  renderer->setMaxError(1);
  renderer->render(l.scene.camera, ColorMethod::PixelExact, true, &stats, nullptr);
  EXPECT_GE(stats.view.autoKeptWhole, stats.view.foldConflictCells);
  EXPECT_GT(stats.view.autoKeptWhole, 2000u);
  for (double maxError : {1e-4, 1e-5}) {
    renderer->setMaxError(maxError);
    const Image image = renderer->render(l.scene.camera, ColorMethod::PixelExact, true, &stats, nullptr);
    const ImageErrors e = compareImages(image, truth);
    std::printf("subdivide auto E=%g: mean %.3e, %llu cells kept whole, estimate %.3e\n", maxError, e.mean,
                (unsigned long long)stats.view.autoKeptWhole, stats.view.autoKeptEstimate);
    EXPECT_LE(e.mean, maxError);
    EXPECT_LE(stats.view.autoKeptEstimate, maxError);
    EXPECT_GT(stats.view.autoKeptWhole, 0u);
  }
}

}  // namespace
}  // namespace cellproj
