// Closed forms of the emission–absorption integral over a linear piece, and
// the split of a segment at transfer-function breakpoints (DESIGN.md §1;
// Williams and Max 1992; Max 1995).
//
// One piece of length L, u = t / L in [0, 1], a = tau_front L, b = tau_back L:
//   tau(u) L = a + (b - a) u,   T(u) = ∫_0^u tau L = a u + d u²,   d = (b - a) / 2,
//   C(u) = (1 - u) C_front + u C_back.
// Then rgb = ∫_0^1 C tau L e^{-T} du = C_front W_front + C_back W_back with
//   W_back  = ∫_0^1 u       tau L e^{-T} du = E - e^{-T(1)}   (by parts, -d/du e^{-T} = tau L e^{-T})
//   W_front = ∫_0^1 (1 - u) tau L e^{-T} du = 1 - E
//   E       = ∫_0^1 e^{-T(u)} du,   T(1) = (a + b) / 2 = optical depth,
// and alpha = W_front + W_back = 1 - e^{-T(1)}. This is the by-parts form
// C_front - C_back e^{-T(1)} + (C_back - C_front) E regrouped by end colour:
// both weights are non-negative, so rgb never subtracts one colour term
// from another.
//
// Where each form is used, and why it is stable there:
//  - max(a, b) <= 1 (thin piece): the power series of e^{-T(u)} integrated
//    term by term. 1 - E and E - e^{-T(1)} would both cancel as the depth
//    goes to 0 (relative error 1e-16 / depth); the series starts each weight
//    with its exact first-order term, (2a + b)/6 and (a + 2b)/6.
//  - d > 0 (tau increasing): completing the square, T(u) = d (u + a/2d)² - a²/4d, so
//      E = (sqrt(pi) / 2 sqrt(d)) (erfcx(x0) - e^{-T(1)} erfcx(x1)),
//      x0 = a / (2 sqrt d), x1 = b / (2 sqrt d) (>= 0).
//    erfcx absorbs the factors exp(x²) that would overflow, and both terms
//    are positive with the second the smaller by at least e^{-T(1)} <
//    e^{-1/2}, so at most a factor 2.5 is lost to the subtraction.
//  - d < 0 (tau decreasing): T(u) = a²/4|d| - |d| (a/2|d| - u)², so
//      E = (F(y0) - e^{-T(1)} F(y1)) / sqrt(|d|),
//      y0 = a / (2 sqrt|d|) > y1 = b / (2 sqrt|d|) >= 0, F = Dawson's integral.
//    F is not monotone, so the subtraction has no bound as simple as
//    erfcx's; scanned over a >= 1 > b and 1 <= b < a <= 200 it loses at
//    most a factor 2.
//  - d = 0 (constant tau): E = (1 - e^{-a}) / a.
// The forms stay accurate when |d| is tiny but not zero (x0, y0 then are
// large and erfcx, F behave like 1/x), so no perturbation series in d is
// needed: a difference tau_back - tau_front of 1e-6 / L is as exact as any.
// Outside the series the depth exceeds 1/2, so 1 - E and E - e^{-T(1)} lose
// little more (the two subtractions together: a factor 6 to 10; measured
// relative errors against quadrature: below 6e-15).
#include "engine/optics/segment_integral.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/optics/special_functions.h"

namespace cellproj {
namespace {

constexpr double kHalfSqrtPi = 0.88622692545275801365;  // sqrt(pi) / 2
constexpr double kSeriesBound = 1.0;
constexpr int kMaxSeriesTerms = 64;

// Thin piece, max(a, b) <= 1. e^{-T(u)} = Σ c_m u^m with c_0 = 1 and
// (m + 1) c_{m+1} = -a c_m - 2d c_{m-1} (from f' = -(a + 2du) f), so
//   W_front = Σ c_m (a / ((m+1)(m+2)) + 2d / ((m+2)(m+3))),
//   W_back  = Σ c_m (a / (m+2) + 2d / (m+3)).
// The c_m fall at least as fast as the coefficients of e^{u + u²/2}
// (1/m! times the involution numbers): below 1e-18 by m = 36.
struct EndWeights {
  double front, back;
};

EndWeights thinPieceWeights(double a, double b) {
  const double d = 0.5 * (b - a);
  const double scale = a + 2.0 * std::fabs(d);
  double previous = 0.0, c = 1.0;
  double front = 0.0, back = 0.0;
  for (int m = 0; m < kMaxSeriesTerms; ++m) {
    const double fm = m;
    front += c * (a / ((fm + 1.0) * (fm + 2.0)) + 2.0 * d / ((fm + 2.0) * (fm + 3.0)));
    back += c * (a / (fm + 2.0) + 2.0 * d / (fm + 3.0));
    const double next = -(a * c + 2.0 * d * previous) / (fm + 1.0);
    previous = c;
    c = next;
    // Both c_m and c_{m-1} feed the next terms (with a = 0 every odd c_m is 0).
    if ((std::fabs(c) + std::fabs(previous)) * scale <= 1e-18 * std::min(front, back)) break;
  }
  return {front, back};
}

// E = ∫_0^1 exp(-a u - d u²) du outside the thin-piece range.
double meanAttenuation(double a, double b, double transmittance) {
  const double d = 0.5 * (b - a);
  if (d == 0.0) return -std::expm1(-a) / a;
  if (d > 0.0) {
    const double r = std::sqrt(d);
    return (kHalfSqrtPi / r) * (erfcx(a / (2.0 * r)) - transmittance * erfcx(b / (2.0 * r)));
  }
  const double r = std::sqrt(-d);
  return (dawson(a / (2.0 * r)) - transmittance * dawson(b / (2.0 * r))) / r;
}

}  // namespace

PieceWeights linearPieceWeights(double tauLengthFront, double tauLengthBack) {
  const double a = tauLengthFront, b = tauLengthBack;
  CELLPROJ_CHECK(a >= 0.0 && b >= 0.0 && std::isfinite(a) && std::isfinite(b),
                 "tau * length must be finite and >= 0: front ", a, ", back ", b);
  PieceWeights w;
  const double opticalDepth = 0.5 * (a + b);
  if (opticalDepth == 0.0) return w;
  w.transmittance = std::exp(-opticalDepth);
  w.alpha = -std::expm1(-opticalDepth);
  if (std::max(a, b) <= kSeriesBound) {
    const EndWeights thin = thinPieceWeights(a, b);
    w.front = thin.front;
    w.back = thin.back;
    return w;
  }
  const double mean = meanAttenuation(a, b, w.transmittance);
  w.front = 1.0 - mean;
  w.back = mean - w.transmittance;
  return w;
}

SegmentOptics integrateLinearPiece(double tauFront, double tauBack, const glm::dvec3& colorFront,
                                   const glm::dvec3& colorBack, double length) {
  CELLPROJ_CHECK(length >= 0.0 && std::isfinite(length), "piece length ", length);
  const PieceWeights w = linearPieceWeights(tauFront * length, tauBack * length);
  SegmentOptics piece;
  piece.rgb = w.front * colorFront + w.back * colorBack;
  piece.alpha = w.alpha;
  piece.transmittance = w.transmittance;
  return piece;
}

SegmentOptics compositeFrontToBack(const SegmentOptics& front, const SegmentOptics& back) {
  SegmentOptics both;
  both.rgb = front.rgb + front.transmittance * back.rgb;
  both.alpha = front.alpha + front.transmittance * back.alpha;
  both.transmittance = front.transmittance * back.transmittance;
  return both;
}

SegmentOptics integrateSegment(const TransferFunction& transfer, double scalarFront, double scalarBack, double length) {
  CELLPROJ_CHECK(length >= 0.0 && std::isfinite(length), "segment length ", length);
  if (std::isnan(scalarFront) || std::isnan(scalarBack) || length == 0.0) return {};
  if (scalarFront == scalarBack) {
    const TransferSample value = transfer.evaluate(scalarFront);
    return integrateLinearPiece(value.tau, value.tau, value.color, value.color, length);
  }

  // Walk the transfer function's linear intervals from the front scalar to
  // the back one. Interval i runs from breakpoint i to i + 1; -1 and size-1
  // are the constant ends. Each piece lies in one interval, so its tau and
  // colour are linear in t; a piece that ends on a breakpoint takes that
  // breakpoint's exact value, and at a step (equal breakpoints) each side
  // takes its own side's value.
  const std::span<const double> breaks = transfer.breakpoints();
  const ptrdiff_t breakCount = static_cast<ptrdiff_t>(breaks.size());
  const bool ascending = scalarBack > scalarFront;
  const double scalarSpan = scalarBack - scalarFront;
  ptrdiff_t interval = ascending ? std::upper_bound(breaks.begin(), breaks.end(), scalarFront) - breaks.begin() - 1
                                 : std::lower_bound(breaks.begin(), breaks.end(), scalarFront) - breaks.begin() - 1;

  SegmentOptics total;
  double pieceFront = scalarFront;
  TransferSample valueFront = transfer.evaluateOnInterval(interval, pieceFront);
  for (;;) {
    bool lastPiece;
    double pieceBack;
    if (ascending) {
      lastPiece = interval + 1 >= breakCount || breaks[interval + 1] >= scalarBack;
      pieceBack = lastPiece ? scalarBack : breaks[interval + 1];
    } else {
      lastPiece = interval < 0 || breaks[interval] <= scalarBack;
      pieceBack = lastPiece ? scalarBack : breaks[interval];
    }
    const TransferSample valueBack = transfer.evaluateOnInterval(interval, pieceBack);
    // A ratio in [0, 1] times the length: no overflow however close the scalars.
    const double pieceLength = length * ((pieceBack - pieceFront) / scalarSpan);
    total = compositeFrontToBack(
        total, integrateLinearPiece(valueFront.tau, valueBack.tau, valueFront.color, valueBack.color, pieceLength));
    if (lastPiece) break;

    pieceFront = pieceBack;
    if (ascending) {
      ++interval;
      while (interval + 1 < breakCount && breaks[interval + 1] == breaks[interval]) ++interval;
    } else {
      --interval;
      while (interval >= 0 && breaks[interval] == breaks[interval + 1]) --interval;
    }
    valueFront = transfer.evaluateOnInterval(interval, pieceFront);
  }
  return total;
}

}  // namespace cellproj
