// The float transfer table of shaders/include/transfer_table.h against the
// double optics of engine/optics.
#include <gtest/gtest.h>

#include <random>

#include "engine/optics/segment_integral.h"
#include "preintegration.h"
#include "transfer_eval.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;

struct Pair {
  TransferFunction cpu;
  g::TransferTable gpu;
};

Pair randomTransfer(std::mt19937& rng, int nodes) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> s, tau;
  std::vector<glm::dvec3> colors;
  g::TransferTable table{};
  double at = -0.2;
  for (int k = 0; k < nodes; ++k) {
    at += 0.05 + 0.3 * unit(rng);
    s.push_back(at);
    colors.push_back({unit(rng), unit(rng), unit(rng)});
    tau.push_back(k % 3 == 0 ? 0.0 : 8.0 * unit(rng));
    table.nodes[k] = g::vec4(float(colors.back().r), float(colors.back().g), float(colors.back().b), float(tau.back()));
    table.scalars[k / 4][k % 4] = float(at);
  }
  table.count = g::ivec4(nodes, 0, 0, 0);
  return {TransferFunction(s, colors, tau), table};
}

TEST(TransferTable, EvaluateMatchesDouble) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-0.5, 2.5);
  for (int trial = 0; trial < 20; ++trial) {
    Pair pair = randomTransfer(rng, 1 + trial % 9);
    for (int k = 0; k < 100; ++k) {
      const double s = unit(rng);
      const TransferSample cpu = pair.cpu.evaluate(s);
      const g::vec4 gpu = g::evaluateTransfer(pair.gpu, float(s));
      EXPECT_NEAR(gpu.r, cpu.color.r, 1e-5);
      EXPECT_NEAR(gpu.w, cpu.tau, 1e-4);
    }
  }
}

TEST(TransferTable, SegmentIntegralMatchesDouble) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(-0.5, 2.5), length(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    Pair pair = randomTransfer(rng, 2 + trial % 8);
    for (int k = 0; k < 50; ++k) {
      const double sFront = unit(rng), sBack = unit(rng), l = length(rng);
      const SegmentOptics cpu = integrateSegment(pair.cpu, sFront, sBack, l);
      const g::SegmentOptics gpu = g::integrateTransfer(pair.gpu, float(sFront), float(sBack), float(l));
      const double error = std::max({std::abs(gpu.alpha - cpu.alpha), std::abs(gpu.rgb.r - cpu.rgb.r),
                                     std::abs(gpu.rgb.g - cpu.rgb.g), std::abs(gpu.rgb.b - cpu.rgb.b)});
      worst = std::max(worst, error);
      EXPECT_LT(error, 2e-5) << trial << " " << k << " s " << sFront << " -> " << sBack << " l " << l;
    }
  }
  RecordProperty("worst", std::to_string(worst));
}

TEST(TransferTable, VertexColorMethods) {
  std::mt19937 rng(9);
  Pair pair = randomTransfer(rng, 5);
  const float sf = 0.3f, sb = 0.9f, l = 0.4f;
  const g::vec4 front = g::evaluateTransfer(pair.gpu, sf), back = g::evaluateTransfer(pair.gpu, sb);
  const g::vec4 average = g::vertexColor(pair.gpu, g::kColorAverage, sf, sb, l);
  EXPECT_NEAR(average.a, 1 - std::exp(-0.5 * (front.w + back.w) * l), 1e-6);
  const g::vec4 pixelExp = g::vertexColor(pair.gpu, g::kColorPixelExp, sf, sb, l);
  EXPECT_NEAR(pixelExp.a, 0.5 * (front.w + back.w), 1e-6);
  const g::vec4 exact = g::vertexColor(pair.gpu, g::kColorThickExact, sf, sb, l);
  const SegmentOptics cpu = integrateSegment(pair.cpu, sf, sb, l);
  EXPECT_NEAR(exact.r, cpu.rgb.r / cpu.alpha, 1e-4);
}

TEST(Preintegration, TableLookupAgainstTheClosedForm) {
  // The 64 x 64 x 128 table's own error (preintegration.h) on random
  // segments of random transfer functions with breakpoints and steep
  // extinction, lengths up to the longest cell: the lookup against the
  // exact closed form it was built from.
  std::mt19937 rng(11);
  double worst = 0, sum = 0;
  int samples = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const Pair pair = randomTransfer(rng, 5);
    const float sLow = pair.gpu.scalars[0][0], sHigh = pair.gpu.scalars[1][0];
    // The table spans the data's scalars, which may run past the breakpoints.
    const g::PreintegrationAxes axes = g::preintegrationAxes(sLow - 0.1f, sHigh + 0.1f, 1.0f);
    const std::vector<g::vec4> table = g::preintegrationTable(pair.gpu, axes);
    const g::PreintegrationScope scope(table);
    std::uniform_real_distribution<float> scalar(sLow - 0.1f, sHigh + 0.1f), length(0.0f, 1.0f);
    for (int k = 0; k < 4000; ++k) {
      const float sf = scalar(rng), sb = scalar(rng), l = length(rng) * length(rng);
      const g::SegmentOptics exact = g::integrateTransfer(pair.gpu, sf, sb, l);
      const g::vec4 looked = g::lookupPreintegrated(axes, sf, sb, l);
      const double error = std::max({std::abs(looked.r - exact.rgb.r), std::abs(looked.g - exact.rgb.g),
                                     std::abs(looked.b - exact.rgb.b), std::abs(looked.a - exact.alpha)});
      worst = std::max(worst, error);
      sum += error;
      ++samples;
    }
  }
  std::printf("preintegration table: mean %.2e max %.2e over %d segments\n", sum / samples, worst, samples);
  EXPECT_LT(sum / samples, 1e-3);
}

}  // namespace
}  // namespace cellproj
