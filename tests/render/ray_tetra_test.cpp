// The per-pixel walk's tetrahedron along a pixel's ray (walk_inputs.h
// RayTetra, made once per vertex, evaluated per fragment) against the same
// span in double: on needles and slivers, which make three of the four
// barycentric gradients steep, seen by a perspective and an orthographic
// camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <glm/glm.hpp>

#include "walk_inputs.h"

namespace cellproj {
namespace {

namespace g = cellproj::glsl;

struct DoubleSpan {
  double tIn = 0, sIn = 0, tOut = 0, sOut = 0;
  bool empty = true;
};

// The ray origin + t direction through the tetrahedron q (w: scalar), in
// double from the same float corners.
DoubleSpan spanInDouble(const g::vec4 q[4], glm::dvec3 origin, glm::dvec3 direction) {
  glm::dvec3 p[4];
  for (int k = 0; k < 4; ++k) p[k] = glm::dvec3(g::vec3(q[k]));
  const glm::dmat3 inverse = glm::inverse(glm::dmat3(p[1] - p[0], p[2] - p[0], p[3] - p[0]));
  const glm::dvec3 a = inverse * (origin - p[0]), b = inverse * direction;  // lambda 1..3 = a + t b
  const double at[4] = {1 - a.x - a.y - a.z, a.x, a.y, a.z};
  const double slope[4] = {-b.x - b.y - b.z, b.x, b.y, b.z};
  DoubleSpan span;
  span.tIn = 0;
  span.tOut = 1e300;
  for (int k = 0; k < 4; ++k) {
    if (slope[k] > 0) span.tIn = std::max(span.tIn, -at[k] / slope[k]);
    if (slope[k] < 0) span.tOut = std::min(span.tOut, -at[k] / slope[k]);
    if (slope[k] == 0 && at[k] < 0) return span;
  }
  span.empty = !(span.tIn < span.tOut);
  auto scalarAt = [&](double t) {
    double s = 0;
    for (int k = 0; k < 4; ++k) s += (at[k] + t * slope[k]) * double(q[k].w);
    return s;
  };
  span.sIn = scalarAt(span.tIn);
  span.sOut = scalarAt(span.tOut);
  return span;
}

TEST(RayTetra, NeedlesAndSliversKeepTheirCrossings) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (bool ortho : {false, true}) {
    g::ProjectionParams params{};
    params.tanHalfX = 0.31f;
    params.tanHalfY = 0.24f;
    params.halfX = 3.1f;
    params.halfY = 2.4f;
    params.ortho = ortho ? 1 : 0;
    double worstT = 0, worstS = 0;
    int spans = 0;
    for (int trial = 0; trial < 4000; ++trial) {
      // A small tetrahedron about 10 units away, off the axis: a needle
      // (three corners close together, one far) or a sliver (one corner
      // close to the opposite face), of size 0.05 and thinness 1e-3.
      const g::vec3 centre(unit(rng) * 4.0f - 2.0f, unit(rng) * 3.0f - 1.5f, 9.0f + unit(rng) * 2.0f);
      auto jitter = [&](float size) {
        return g::vec3(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f) * size;
      };
      g::vec3 p[4];
      const bool needle = trial % 2 == 0;
      if (needle) {
        p[0] = centre + jitter(1e-3f);
        p[1] = centre + jitter(1e-3f);
        p[2] = centre + jitter(1e-3f);
        p[3] = centre + jitter(0.1f);
      } else {
        p[0] = centre + jitter(0.05f);
        p[1] = centre + jitter(0.05f);
        p[2] = centre + jitter(0.05f);
        p[3] = (p[0] + p[1] + p[2]) / 3.0f + glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0])) * 1e-3f * 0.05f;
      }
      // Rotate which corner is special, so every slot of the RayTetra is.
      std::rotate(p, p + trial % 4, p + 4);
      g::vec4 q[4];
      for (int k = 0; k < 4; ++k) q[k] = g::vec4(p[k], unit(rng));
      // A pixel whose ray passes through the tetrahedron's centroid
      // region (a random interior point).
      float w[4] = {unit(rng) + 0.05f, unit(rng) + 0.05f, unit(rng) + 0.05f, unit(rng) + 0.05f};
      const float sum = w[0] + w[1] + w[2] + w[3];
      const g::vec3 inside = (w[0] * p[0] + w[1] * p[1] + w[2] * p[2] + w[3] * p[3]) / sum;
      const g::vec2 ndc = ortho ? g::vec2(inside.x / params.halfX, inside.y / params.halfY)
                                : g::vec2(inside.x / (inside.z * params.tanHalfX), inside.y / (inside.z * params.tanHalfY));
      const g::vec3 origin = g::rayOrigin(params, ndc), direction = g::rayDirection(params, ndc);
      const DoubleSpan truth = spanInDouble(q, glm::dvec3(origin), glm::dvec3(direction));
      // The cell's reference: another point near it (its corner 0).
      const g::vec4 reference = g::rayReference(params, centre + jitter(0.05f));
      g::vec4 span = g::rayTetraSpan(g::rayTetra(params, reference, q[0], q[1], q[2], q[3]), reference, ndc);
      span.x += reference.z;
      span.z += reference.z;
      if (truth.empty) continue;
      spans += 1;
      // What a colour error comes from: each end's depth relative to the
      // distance (a span the float walk finds empty is off by its length),
      // and each end's scalar, where the span is long enough to weigh.
      const double depth = std::max(1.0, truth.tOut);
      if (!(span.x < span.z)) {
        worstT = std::max(worstT, (truth.tOut - truth.tIn) / depth);
        continue;
      }
      worstT = std::max({worstT, std::abs(span.x - truth.tIn) / depth, std::abs(span.z - truth.tOut) / depth});
      if (truth.tOut - truth.tIn > 1e-4 * depth)
        worstS = std::max({worstS, std::abs(span.y - truth.sIn), std::abs(span.w - truth.sOut)});
    }
    std::printf("%s: %d spans, depth off by at most %.2e of the distance, scalar by %.2e\n",
                ortho ? "ortho" : "perspective", spans, worstT, worstS);
    EXPECT_GT(spans, 3000);
    // Measured: 1.5e-6 / 4.2e-4 (perspective), 1.7e-6 / 1.05e-3
    // (orthographic; the needles are 1e-3 wide, and a pixel's float ndc
    // places the ray to about 2e-7 of a unit). Seen from a point near the
    // eye instead of one near the cell: 4.8e-6 / 2.8e-3 and 1.6e-5 / 1.1e-2.
    EXPECT_LT(worstT, 2.5e-6);
    EXPECT_LT(worstS, 1.5e-3);
  }
}

}  // namespace
}  // namespace cellproj
