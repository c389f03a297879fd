// Double special functions; see special_functions.h for the contracts.
#include "engine/optics/special_functions.h"

#include <array>
#include <cmath>
#include <limits>

namespace cellproj {
namespace {

constexpr double kInvSqrtPi = 0.56418958354775628695;  // 1 / sqrt(pi)

// exp(x²) with x² split exactly into hi + lo by an fma.
// exp(fl(x²)) alone would carry a relative error of x² · 1e-16 (4e-15 at
// x = 6), because the rounding of x² is amplified by the exponential.
double expOfSquare(double x) {
  const double hi = x * x;
  const double lo = std::fma(x, x, -hi);
  return std::exp(hi) * (1.0 + lo);  // |lo| <= ulp(hi) / 2, so exp(lo) = 1 + lo to double
}

// erfcx for x >= 4 by the Laplace continued fraction
//   erfcx(x) = (1/sqrt(pi)) / (x + (1/2) / (x + (2/2) / (x + (3/2) / (x + ...)))),
// evaluated bottom-up from a fixed depth. The depths were found against
// 40-digit references: below 1e-17 relative for every x at or above the
// bound of each row.
double erfcxContinuedFraction(double x) {
  const int depth = x < 5.0 ? 32 : x < 10.0 ? 20 : 12;
  double denominator = x;
  for (int level = depth; level >= 1; --level) denominator = x + 0.5 * level / denominator;
  return kInvSqrtPi / denominator;
}

// Rybicki's method (Rybicki 1989; Press et al., Numerical Recipes §6.10):
//   F(x) = lim_{h→0} (1/sqrt(pi)) Σ_{n odd} exp(-(x - n h)²) / n,
// whose error for a finite step h is about exp(-(pi / 2h)²): 7e-18 for
// h = 1/4. The sum is centred on the even n0 nearest x/h, so that only the
// odd n with |n - n0| < 2 kRybickiTerms matter: the first one left out
// weighs less than exp(-(2 kRybickiTerms h)²) = 6e-19 of the sum. Used for
// 0.5 <= x < 10: below that the terms of both signs cancel, above it the
// asymptotic series is cheaper.
constexpr double kRybickiStep = 0.25;
constexpr int kRybickiTerms = 13;

const std::array<double, kRybickiTerms>& rybickiWeights() {
  static const std::array<double, kRybickiTerms> weights = [] {
    std::array<double, kRybickiTerms> w{};
    for (int i = 0; i < kRybickiTerms; ++i) {
      const double offset = (2 * i + 1) * kRybickiStep;
      w[i] = std::exp(-offset * offset);
    }
    return w;
  }();
  return weights;
}

double dawsonRybicki(double x) {
  const auto& weights = rybickiWeights();
  const double n0 = 2.0 * std::nearbyint(0.5 * x / kRybickiStep);
  const double offset = x - n0 * kRybickiStep;  // in [-h, h]
  const double growth = std::exp(2.0 * offset * kRybickiStep);
  const double growthSquared = growth * growth;
  double power = growth;  // exp(2 offset h (2i + 1))
  double upper = n0 + 1.0, lower = n0 - 1.0;
  double sum = 0.0;
  for (int i = 0; i < kRybickiTerms; ++i) {
    sum += weights[i] * (power / upper + 1.0 / (lower * power));
    upper += 2.0;
    lower -= 2.0;
    power *= growthSquared;
  }
  return kInvSqrtPi * std::exp(-offset * offset) * sum;
}

}  // namespace

double erfcx(double x) {
  if (std::isnan(x)) return x;
  if (x < 0.0) return 2.0 * expOfSquare(x) - erfcx(-x);  // erfc(-x) = 2 - erfc(x)
  // std::erfc is accurate to a few ulp while it does not underflow; the
  // product exp(x²) erfc(x) keeps that accuracy. From x = 4 on the
  // continued fraction converges fast and needs no exponential at all.
  if (x < 4.0) return expOfSquare(x) * std::erfc(x);
  return erfcxContinuedFraction(x);
}

double dawson(double x) {
  if (std::isnan(x)) return x;
  const double ax = std::fabs(x);
  double value;
  if (ax < 0.5) {
    // Taylor series x Σ (-2x²)^k / (2k+1)!!; |2x²| < 1/2, so 14 terms
    // reach 1e-20 and the alternation costs at most a factor 1.3.
    const double ratio = -2.0 * ax * ax;
    double term = 1.0, sum = 1.0;
    for (int k = 1; k <= 16; ++k) {
      term *= ratio / (2 * k + 1);
      sum += term;
    }
    value = ax * sum;
  } else if (ax < 10.0) {
    value = dawsonRybicki(ax);
  } else {
    // Asymptotic series (1/2x) Σ (2k-1)!! / (2x²)^k: at x >= 10 its terms
    // fall below 1e-17 after 12 of them, long before they would grow.
    const double inverseTwoXSquared = 0.5 / (ax * ax);
    double term = 1.0, sum = 1.0;
    for (int k = 1; k <= 16 && term > 1e-18; ++k) {
      term *= (2 * k - 1) * inverseTwoXSquared;
      sum += term;
    }
    value = sum / (2.0 * ax);
  }
  return x < 0.0 ? -value : value;
}

}  // namespace cellproj
