// Float special functions for the GPU optics (GLSL 450 and C++, see
// glsl_cpp.h). GLSL has no erf, erfcx or Dawson function, so they are here.
//
// These are float approximations, not double ones evaluated in float: the
// CPU reference uses the double versions of engine/optics/special_functions.h
// (std::erfc, a continued fraction, Rybicki's sum with a finer step, more
// terms), which a GPU neither has nor needs. The twin test
// (tests/optics/optics_test.cpp) holds these to 1e-6 relative of the
// double ones for |x| from 0 to 1e30 (measured: erfcx 2.5e-7, Dawson 7e-7;
// erfcx of x < 0, which the optics never need, 1e-6 (1 + x²)).
#ifndef CELLPROJ_OPTICS_SPECIAL_H
#define CELLPROJ_OPTICS_SPECIAL_H

#include "glsl_cpp.h"

CELLPROJ_SHARED_BEGIN

// erfcx(x) = exp(x²) erfc(x), any x (overflows to +inf below x ≈ -9.3).
// For x >= 0: erfcx(x) = t g(u), t = 2 / (2 + x), u = 2t - 1 in (-1, 1],
// where g is smooth on [-1, 1] (g(-1) = 2 / sqrt(pi) is the 1/(x sqrt(pi))
// tail) and is approximated by its degree-11 Chebyshev interpolant, written
// in powers of u (fitted to 40-digit values; interpolation error 5e-9, the
// rest is float rounding). One division, no exponential.
CELLPROJ_FN float erfcxApproxNonNegative(float x) {
  float t = 2.0f / (2.0f + x);
  float u = 2.0f * t - 1.0f;
  float g = -1.97733429e-06f;
  g = g * u + 4.20878746e-05f;
  g = g * u - 3.11484371e-05f;
  g = g * u - 0.000299199669f;
  g = g * u + 0.000425197107f;
  g = g * u + 0.00152899732f;
  g = g * u - 0.00324104592f;
  g = g * u - 0.0107515693f;
  g = g * u + 0.018221237f;
  g = g * u + 0.139735726f;
  g = g * u + 0.343580341f;
  g = g * u + 0.510791357f;
  return t * g;
}

CELLPROJ_FN float erfcxApprox(float x) {
  float positive = erfcxApproxNonNegative(abs(x));
  if (x >= 0.0f) return positive;
  return 2.0f * exp(x * x) - positive;  // erfc(-x) = 2 - erfc(x)
}

// Dawson's integral F(x) = exp(-x²) ∫_0^x exp(t²) dt, any x (odd).
//  |x| < 0.5: Taylor series x Σ (-2x²)^k / (2k+1)!!, 8 terms (the next is
//             below 1e-8 relative).
//  |x| < 10:  Rybicki's sum F(x) ≈ (1/sqrt(pi)) Σ_{n odd} exp(-(x - n h)²) / n
//             with h = 0.4 (error about exp(-(pi / 2h)²) = 2e-7) over the
//             12 odd n nearest x / h (Rybicki 1989; Numerical Recipes §6.10).
//             The weights exp(-((2i+1) h)²) follow from each other by the
//             factor exp(-8 (i+1) h²), so no table is needed.
//  otherwise: asymptotic series (1/2x)(1 + r + 3r² + 15r³), r = 1/(2x²):
//             the next term, 105 r⁴, is below 7e-8 at |x| = 10.
CELLPROJ_FN float dawsonApprox(float x) {
  float ax = abs(x);
  float value;
  if (ax < 0.5f) {
    float x2 = ax * ax;
    float p = -6.31467298e-05f;
    p = p * x2 + 0.000473600474f;
    p = p * x2 - 0.00307840308f;
    p = p * x2 + 0.0169312169f;
    p = p * x2 - 0.0761904762f;
    p = p * x2 + 0.266666667f;
    p = p * x2 - 0.666666667f;
    p = p * x2 + 1.0f;
    value = ax * p;
  } else if (ax < 10.0f) {
    const float spacing = 0.4f;
    float n0 = 2.0f * floor(0.5f * ax / spacing + 0.5f);  // even n nearest x / h
    float offset = ax - n0 * spacing;                   // in [-h, h]
    float growth = exp(2.0f * spacing * offset);
    float growthSquared = growth * growth;
    float power = growth;  // exp(2 h offset (2i + 1))
    float upper = n0 + 1.0f;
    float lower = n0 - 1.0f;
    float weight = 0.852143789f;  // exp(-h²)
    float ratio = 0.2780373f;     // exp(-8 h²)
    float sum = 0.0f;
    for (int i = 0; i < 6; ++i) {
      sum += weight * (power / upper + 1.0f / (lower * power));
      weight *= ratio;
      ratio *= 0.2780373f;
      power *= growthSquared;
      upper += 2.0f;
      lower -= 2.0f;
    }
    value = 0.564189584f * exp(-offset * offset) * sum;
  } else {
    float r = 0.5f / (ax * ax);
    value = (1.0f + r * (1.0f + r * (3.0f + r * 15.0f))) / (2.0f * ax);
  }
  return x < 0.0f ? -value : value;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_OPTICS_SPECIAL_H
