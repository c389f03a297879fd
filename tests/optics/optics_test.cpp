// engine/optics and its float twin shaders/include/optics_piece.h.
//
// The yardstick is the model integral itself (DESIGN.md §1), integrated by
// composite 10-point Gauss–Legendre quadrature with 100,000 points in long
// double; it knows nothing of the closed forms. Only the optical depth
// inside one linear piece uses the model's linearity (the trapezoid rule is
// exact for a linear tau).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/optics/segment_integral.h"
#include "engine/optics/special_functions.h"
#include "engine/optics/transfer_function.h"
#include "optics_piece.h"

namespace cellproj {
namespace {

using glm::dvec3;

// ---------------------------------------------------------------- quadrature

constexpr int kGaussOrder = 10;
constexpr int kQuadraturePoints = 100000;
constexpr int kPanels = kQuadraturePoints / kGaussOrder;

struct GaussRule {
  std::array<long double, kGaussOrder> nodes{};  // on [-1, 1]
  std::array<long double, kGaussOrder> weights{};
};

// Legendre roots by Newton's method from Chebyshev-like starting points.
const GaussRule& gaussLegendre() {
  static const GaussRule rule = [] {
    GaussRule r;
    const long double pi = 3.141592653589793238462643383279502884L;
    for (int k = 0; k < kGaussOrder; ++k) {
      long double x = std::cos(pi * (k + 0.75L) / (kGaussOrder + 0.5L));
      long double derivative = 0.0L;
      for (int iteration = 0; iteration < 100; ++iteration) {
        long double p0 = 1.0L, p1 = x;
        for (int n = 2; n <= kGaussOrder; ++n) {
          const long double p2 = ((2 * n - 1) * x * p1 - (n - 1) * p0) / n;
          p0 = p1;
          p1 = p2;
        }
        derivative = kGaussOrder * (x * p1 - p0) / (x * x - 1.0L);
        const long double step = p1 / derivative;
        x -= step;
        if (std::fabs(step) < 1e-30L) break;
      }
      r.nodes[k] = x;
      r.weights[k] = 2.0L / ((1.0L - x * x) * derivative * derivative);
    }
    return r;
  }();
  return rule;
}

struct ReferenceOptics {
  std::array<long double, 3> rgb{};
  long double alpha = 0.0L;
  long double transmittance = 1.0L;
};

// One linear piece of length `length`: tau and the colours (two colour
// pairs at once, so that both colour orders share the nodes) linear in t.
struct ReferencePair {
  ReferenceOptics first, second;
};

ReferencePair referencePiece(double tauFront, double tauBack, const dvec3& colorFront, const dvec3& colorBack,
                             double length) {
  const GaussRule& rule = gaussLegendre();
  ReferencePair out;
  const long double tau0 = tauFront, tau1 = tauBack, len = length;
  const long double panel = len / kPanels;
  for (int panelIndex = 0; panelIndex < kPanels; ++panelIndex) {
    const long double panelStart = panel * panelIndex;
    for (int k = 0; k < kGaussOrder; ++k) {
      const long double t = panelStart + 0.5L * panel * (rule.nodes[k] + 1.0L);
      const long double u = t / len;
      const long double tau = tau0 + (tau1 - tau0) * u;
      const long double depth = 0.5L * t * (tau0 + tau);
      const long double weight = 0.5L * panel * rule.weights[k] * tau * std::exp(-depth);
      for (int channel = 0; channel < 3; ++channel) {
        const long double c0 = colorFront[channel], c1 = colorBack[channel];
        out.first.rgb[channel] += weight * ((1.0L - u) * c0 + u * c1);
        out.second.rgb[channel] += weight * ((1.0L - u) * c1 + u * c0);
      }
    }
  }
  const long double depth = 0.5L * len * (tau0 + tau1);
  out.first.alpha = out.second.alpha = -std::expm1(-depth);
  out.first.transmittance = out.second.transmittance = std::exp(-depth);
  return out;
}

// A segment through a transfer function: the scalar is linear in t, C and
// tau come from TransferFunction::evaluate at quadrature nodes only. The
// test finds the breakpoint crossings itself and gives each smooth piece
// its share of the panels, so no panel straddles a kink.
ReferenceOptics referenceSegment(const TransferFunction& transfer, double scalarFront, double scalarBack,
                                 double length) {
  const GaussRule& rule = gaussLegendre();
  const long double sf = scalarFront, sb = scalarBack, len = length;
  auto scalarAt = [&](long double t) { return static_cast<double>(sf + (sb - sf) * (t / len)); };

  std::vector<long double> cuts = {0.0L, len};
  for (double s : transfer.breakpoints()) {
    if (s > std::min(scalarFront, scalarBack) && s < std::max(scalarFront, scalarBack)) {
      cuts.push_back(len * ((s - sf) / (sb - sf)));
    }
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  ReferenceOptics out;
  long double depthAtPieceStart = 0.0L;
  for (size_t pieceIndex = 0; pieceIndex + 1 < cuts.size(); ++pieceIndex) {
    const long double t0 = cuts[pieceIndex], t1 = cuts[pieceIndex + 1];
    const long double pieceLength = t1 - t0;
    if (pieceLength <= 0.0L) continue;
    // tau is linear on the piece; its end values from two interior points
    // (the ends themselves may sit on a step of the transfer function).
    const long double tauThird = transfer.evaluate(scalarAt(t0 + pieceLength / 3.0L)).tau;
    const long double tauTwoThirds = transfer.evaluate(scalarAt(t0 + 2.0L * pieceLength / 3.0L)).tau;
    const long double tauStart = 2.0L * tauThird - tauTwoThirds;
    const long double tauEnd = 2.0L * tauTwoThirds - tauThird;
    const int panels = std::max(1, static_cast<int>(std::lround(kPanels * (pieceLength / len))));
    const long double panel = pieceLength / panels;
    for (int panelIndex = 0; panelIndex < panels; ++panelIndex) {
      for (int k = 0; k < kGaussOrder; ++k) {
        const long double t = t0 + panel * panelIndex + 0.5L * panel * (rule.nodes[k] + 1.0L);
        const TransferSample value = transfer.evaluate(scalarAt(t));
        const long double tau = value.tau;
        const long double depth = depthAtPieceStart + 0.5L * (t - t0) * (tauStart + tau);
        const long double weight = 0.5L * panel * rule.weights[k] * tau * std::exp(-depth);
        for (int channel = 0; channel < 3; ++channel) out.rgb[channel] += weight * value.color[channel];
      }
    }
    depthAtPieceStart += 0.5L * pieceLength * (tauStart + tauEnd);
  }
  out.alpha = -std::expm1(-depthAtPieceStart);
  out.transmittance = std::exp(-depthAtPieceStart);
  return out;
}

double relativeError(double value, long double reference) {
  if (reference == 0.0L) return value == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return static_cast<double>(std::fabs((value - reference) / reference));
}

// Largest relative error of rgb, alpha and transmittance.
double worstError(const SegmentOptics& value, const ReferenceOptics& reference) {
  double worst = 0.0;
  for (int channel = 0; channel < 3; ++channel) {
    worst = std::max(worst, relativeError(value.rgb[channel], reference.rgb[channel]));
  }
  worst = std::max(worst, relativeError(value.alpha, reference.alpha));
  return std::max(worst, relativeError(value.transmittance, reference.transmittance));
}

// ------------------------------------------------------------------- grids

// Colours varying linearly: red falls, green rises, blue rises from 0.
const dvec3 kColorA{0.9, 0.1, 0.0};
const dvec3 kColorB{0.2, 0.7, 0.5};

struct PieceCase {
  double tauFront, tauBack, length;
};

// tau_front, tau_back log-spaced over [1e-3, 1e3] in both orders, each pair
// at optical depths (mean tau times length) from 1e-8 to 50, including both
// sides of the thin-piece bound; then nearly constant pairs with
// |tau_back - tau_front| * length = 1e-6, 1e-4, 1e-2, either sign.
std::vector<PieceCase> pieceGrid() {
  const double taus[] = {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3};
  const double depths[] = {1e-8, 1e-4, 0.01, 0.3, 0.9, 1.5, 5.0, 20.0, 50.0};
  std::vector<PieceCase> cases;
  for (double tauFront : taus) {
    for (double tauBack : taus) {
      for (double depth : depths) cases.push_back({tauFront, tauBack, 2.0 * depth / (tauFront + tauBack)});
    }
  }
  const double nearDepths[] = {0.01, 0.5, 2.0, 20.0, 50.0};
  for (double tau : taus) {
    for (double difference : {1e-6, 1e-4, 1e-2}) {
      for (double sign : {1.0, -1.0}) {
        for (double depth : nearDepths) {
          const double length = depth / tau;
          const double tauBack = tau + sign * difference / length;
          if (tauBack >= 0.0) cases.push_back({tau, tauBack, length});
        }
      }
    }
  }
  return cases;
}

// ------------------------------------------------------- special functions

struct SpecialValue {
  double x, erfcx, dawson;
};

// 30-digit values (mpmath), rounded to 17 digits; the cutovers of both
// implementations (erfcx 4; Dawson 0.5 and 10) are bracketed.
const SpecialValue kSpecialValues[] = {
    {0, 1.0, 0.0},
    {1e-8, 0.99999998871620843, 9.9999999999999993e-9},
    {0.001, 0.99887262008115141, 0.0009999993333336},
    {0.1, 0.89645697996912664, 0.099335992397852861},
    {0.19, 0.81713249292935233, 0.18549268702269875},
    {0.25, 0.77034654773099674, 0.23983916356289821},
    {0.4999, 0.61574161666889748, 0.42437882001833692},
    {0.5, 0.61569034419292587, 0.4244363835020223},
    {0.75, 0.50693765029314481, 0.52301276774451825},
    {1, 0.427583576155807, 0.53807950691276842},
    {1.5, 0.3215854164543175, 0.42824907108539863},
    {2, 0.25539567631050574, 0.30134038892379197},
    {3, 0.17900115118138995, 0.17827103061055829},
    {3.999, 0.13703184859827121, 0.1293827950368445},
    {4, 0.13699945762506139, 0.12934800123600512},
    {4.5, 0.12248480427384142, 0.11408861022682498},
    {5, 0.11070463773306863, 0.10213407442427684},
    {6.5, 0.085805670104894602, 0.077867818986069871},
    {7.5, 0.074573693062876683, 0.067275811644630616},
    {9.999, 0.056146552603965943, 0.050258924646993476},
    {10, 0.056140992743822586, 0.050253847187598528},
    {10.001, 0.056135433979420346, 0.050248770759384255},
    {26, 0.021683584850562907, 0.019245024851840634},
    {30, 0.018795888861416751, 0.016675941401059176},
    {100, 0.0056416137829894329, 0.0050002500375093783},
    {1e4, 5.6418958072680841e-5, 5.0000000250000004e-5},
    {1e8, 5.6418958354775626e-9, 5.0000000000000002e-9},
};

constexpr double kSpecialTolerance = 2e-15;  // measured worst 7e-16 over a dense grid

TEST(OpticsSpecial, ErfcxMatchesHighPrecisionValues) {
  for (const SpecialValue& v : kSpecialValues) {
    EXPECT_NEAR(erfcx(v.x), v.erfcx, kSpecialTolerance * v.erfcx) << "x = " << v.x;
  }
  // Published 16-digit values: the tolerance is their rounding plus ours.
  EXPECT_DOUBLE_EQ(erfcx(0.0), 1.0);
  EXPECT_NEAR(erfcx(1.0), 0.4275835761558070, 1.5e-16);
  EXPECT_NEAR(erfcx(10.0), 0.05614099274382259, 1.5e-17);
}

TEST(OpticsSpecial, DawsonMatchesHighPrecisionValues) {
  for (const SpecialValue& v : kSpecialValues) {
    EXPECT_NEAR(dawson(v.x), v.dawson, kSpecialTolerance * v.dawson) << "x = " << v.x;
  }
  // Published 16-digit values: the tolerance is their rounding plus ours.
  EXPECT_NEAR(dawson(1.0), 0.5380795069127684, 1.5e-16);
  EXPECT_NEAR(dawson(0.5), 0.4244363835020223, 1.5e-16);
  EXPECT_NEAR(dawson(5.0), 0.1021340744242768, 0.5e-16);
}

TEST(OpticsSpecial, NegativeArguments) {
  // 30-digit values: erfcx(-x) = 2 exp(x²) - erfcx(x) grows; Dawson is odd.
  const SpecialValue negative[] = {
      {-0.5, 1.9523604891825571, -0.4244363835020223},
      {-1, 5.0089800807622835, -0.53807950691276842},
      {-3, 16205.988853999587, -0.17827103061055829},
      {-10, 5.3762342836322709e+43, -0.050253847187598528},
  };
  for (const SpecialValue& v : negative) {
    EXPECT_NEAR(erfcx(v.x), v.erfcx, kSpecialTolerance * v.erfcx) << "x = " << v.x;
    EXPECT_NEAR(dawson(v.x), v.dawson, kSpecialTolerance * -v.dawson) << "x = " << v.x;
  }
  for (double x : {0.3, 2.0, 7.0, 50.0}) EXPECT_EQ(dawson(-x), -dawson(x));
  EXPECT_EQ(erfcx(-30.0), std::numeric_limits<double>::infinity());
}

TEST(OpticsSpecial, LargeArgumentAsymptotics) {
  // erfcx(x) x sqrt(pi) = 1 - 1/(2x²) + 3/(4x⁴) - ..., 2x F(x) = 1 + 1/(2x²) + 3/(4x⁴) + ...
  const double sqrtPi = 1.7724538509055160273;
  for (double x : {1e3, 1e5, 1e8, 1e20, 1e150, 1e300}) {
    const double r = 1.0 / (x * x);
    EXPECT_NEAR(erfcx(x) * x * sqrtPi, 1.0 - 0.5 * r + 0.75 * r * r, 4e-16) << "x = " << x;
    EXPECT_NEAR(dawson(x) * 2.0 * x, 1.0 + 0.5 * r + 0.75 * r * r, 4e-16) << "x = " << x;
  }
  EXPECT_EQ(erfcx(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(dawson(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_TRUE(std::isnan(erfcx(std::nan(""))));
  EXPECT_TRUE(std::isnan(dawson(std::nan(""))));
}

// The float approximations against the double functions at the same
// (float) arguments: 1e-6 relative (measured: erfcx 2.3e-7, Dawson 7e-7).
// erfcx(x < 0) = 2 exp(x²) - erfcx(-x) inherits the rounding of x² in
// float, amplified by exp: 1e-6 (1 + x²) there (the optics never ask for it).
TEST(OpticsSpecialFloat, MatchesDoubleToOnePartInAMillion) {
  std::vector<float> arguments;
  for (int i = 0; i <= 12000; ++i) arguments.push_back(0.001f * static_cast<float>(i));
  for (double x = 1e-7; x < 1e30; x *= 1.01) arguments.push_back(static_cast<float>(x));
  double worstErfcx = 0.0, worstErfcxNegative = 0.0, worstDawson = 0.0;
  for (float x : arguments) {
    for (float signedX : {x, -x}) {
      const double dawsonExact = dawson(signedX);
      if (dawsonExact != 0.0) {
        worstDawson = std::max(worstDawson, relativeError(glsl::dawsonApprox(signedX), dawsonExact));
      }
    }
    worstErfcx = std::max(worstErfcx, relativeError(glsl::erfcxApprox(x), erfcx(x)));
    if (x <= 9.0f) {
      const double error = relativeError(glsl::erfcxApprox(-x), erfcx(-x));
      worstErfcxNegative = std::max(worstErfcxNegative, error / (1.0 + double(x) * x));
    }
  }
  std::printf("float erfcx worst relative error %.3g (x >= 0), %.3g (1 + x²) (x < 0); Dawson %.3g\n", worstErfcx,
              worstErfcxNegative, worstDawson);
  EXPECT_LT(worstErfcx, 1e-6);
  EXPECT_LT(worstErfcxNegative, 1e-6);
  EXPECT_LT(worstDawson, 1e-6);
  EXPECT_EQ(glsl::dawsonApprox(0.0f), 0.0f);
  EXPECT_EQ(glsl::erfcxApprox(0.0f), 1.0f);
}

// -------------------------------------------------------- transfer function

TransferFunction threePoints() {
  return TransferFunction::fromRows(std::vector<std::array<double, 5>>{
      {0.0, 0.0, 0.0, 1.0, 0.0}, {0.5, 0.0, 1.0, 0.0, 2.0}, {1.0, 1.0, 0.0, 0.0, 4.0}});
}

TEST(OpticsTransferFunction, LinearBetweenBreakpointsClampedBeyond) {
  const TransferFunction transfer = threePoints();
  ASSERT_EQ(transfer.size(), 3u);
  EXPECT_EQ(std::vector<double>(transfer.breakpoints().begin(), transfer.breakpoints().end()),
            (std::vector<double>{0.0, 0.5, 1.0}));
  const TransferSample quarter = transfer.evaluate(0.25);
  EXPECT_DOUBLE_EQ(quarter.tau, 1.0);
  EXPECT_DOUBLE_EQ(quarter.color.g, 0.5);
  EXPECT_DOUBLE_EQ(quarter.color.b, 0.5);
  const TransferSample threeQuarters = transfer.evaluate(0.75);
  EXPECT_DOUBLE_EQ(threeQuarters.tau, 3.0);
  EXPECT_DOUBLE_EQ(threeQuarters.color.r, 0.5);
  EXPECT_EQ(transfer.evaluate(0.5).tau, 2.0);
  // Beyond the ends: the end values (VTK's clamping).
  EXPECT_EQ(transfer.evaluate(-7.0).tau, 0.0);
  EXPECT_EQ(transfer.evaluate(-7.0).color, dvec3(0.0, 0.0, 1.0));
  EXPECT_EQ(transfer.evaluate(1e9).tau, 4.0);
  EXPECT_EQ(transfer.evaluate(1e9).color, dvec3(1.0, 0.0, 0.0));
}

TEST(OpticsTransferFunction, StepIsRightContinuousAndNanIsTransparent) {
  const TransferFunction transfer = TransferFunction::fromRows(std::vector<std::array<double, 5>>{
      {0.0, 1.0, 0.0, 0.0, 1.0}, {0.5, 1.0, 0.0, 0.0, 1.0}, {0.5, 0.0, 1.0, 0.0, 3.0}, {1.0, 0.0, 1.0, 0.0, 3.0}});
  EXPECT_EQ(transfer.evaluate(0.5).tau, 3.0);
  EXPECT_EQ(transfer.evaluate(std::nextafter(0.5, 0.0)).tau, 1.0);
  const TransferSample nan = transfer.evaluate(std::nan(""));
  EXPECT_EQ(nan.tau, 0.0);
  EXPECT_EQ(nan.color, dvec3(0.0));
}

TEST(OpticsTransferFunction, RejectsBadPoints) {
  using Rows = std::vector<std::array<double, 5>>;
  EXPECT_THROW(TransferFunction::fromRows(Rows{}), std::invalid_argument);
  EXPECT_THROW(TransferFunction::fromRows(Rows{{0.5, 0, 0, 0, 1}, {0.4, 0, 0, 0, 1}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction::fromRows(Rows{{0.0, 0, 0, 0, -1}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction::fromRows(Rows{{std::nan(""), 0, 0, 0, 1}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction::fromRows(Rows{{0.0, 0, 0, 0, INFINITY}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({0.0, 1.0}, {dvec3(0.0)}, {1.0, 1.0}), std::invalid_argument);
  EXPECT_NO_THROW(TransferFunction::fromRows(Rows{{0.0, 0, 0, 0, 0}}));
}

TEST(OpticsTransferFunction, NormalizationMapsRangeToUnit) {
  const ScalarNormalization n = ScalarNormalization::fromRange(-2.0, 6.0);
  EXPECT_EQ(n.apply(-2.0), 0.0);
  EXPECT_EQ(n.apply(6.0), 1.0);
  EXPECT_EQ(n.apply(2.0), 0.5);
  EXPECT_EQ(ScalarNormalization::fromRange(3.0, 3.0).apply(3.0), 0.0);
}

// ------------------------------------------------------------- one piece

TEST(OpticsPiece, ConstantTauIsTheTextbookForm) {
  // a = 1 - exp(-tau l), rgb = C a; both sides of the thin-piece bound.
  for (double tau : {1e-3, 0.5, 1.0, 3.0, 1e3}) {
    for (double length : {1e-4, 0.3, 1.0, 2.0, 0.05}) {
      const SegmentOptics piece = integrateLinearPiece(tau, tau, kColorB, kColorB, length);
      const double alpha = -std::expm1(-tau * length);
      EXPECT_NEAR(piece.alpha, alpha, 1e-15 * alpha);
      EXPECT_NEAR(piece.transmittance, std::exp(-tau * length), 1e-15 * std::exp(-tau * length));
      for (int channel = 0; channel < 3; ++channel) {
        EXPECT_NEAR(piece.rgb[channel], kColorB[channel] * alpha, 2e-15 * kColorB[channel] * alpha)
            << "tau " << tau << " length " << length;
      }
    }
  }
}

TEST(OpticsPiece, ClosedFormsMatchQuadratureOverTheGrid) {
  double worst = 0.0;
  PieceCase worstCase{};
  for (const PieceCase& c : pieceGrid()) {
    const ReferencePair reference = referencePiece(c.tauFront, c.tauBack, kColorA, kColorB, c.length);
    const double error =
        std::max(worstError(integrateLinearPiece(c.tauFront, c.tauBack, kColorA, kColorB, c.length), reference.first),
                 worstError(integrateLinearPiece(c.tauFront, c.tauBack, kColorB, kColorA, c.length), reference.second));
    EXPECT_LT(error, 1e-9) << "tau " << c.tauFront << " -> " << c.tauBack << ", length " << c.length;
    if (error > worst) {
      worst = error;
      worstCase = c;
    }
  }
  std::printf("double piece worst relative error %.3g (tau %g -> %g, length %g)\n", worst, worstCase.tauFront,
              worstCase.tauBack, worstCase.length);
}

TEST(OpticsPiece, TransparentPiecesEmitNothing) {
  const SegmentOptics clear = integrateLinearPiece(0.0, 0.0, dvec3(5.0), dvec3(7.0), 3.0);
  EXPECT_EQ(clear.rgb, dvec3(0.0));
  EXPECT_EQ(clear.alpha, 0.0);
  EXPECT_EQ(clear.transmittance, 1.0);
  // Half transparent: tau rises from 0, or falls to 0.
  for (double tau : {1e-3, 0.7, 4.0, 300.0}) {
    for (double length : {1e-3, 0.5, 2.0}) {
      const ReferencePair rising = referencePiece(0.0, tau, kColorA, kColorB, length);
      EXPECT_LT(worstError(integrateLinearPiece(0.0, tau, kColorA, kColorB, length), rising.first), 1e-9);
      const ReferencePair falling = referencePiece(tau, 0.0, kColorA, kColorB, length);
      EXPECT_LT(worstError(integrateLinearPiece(tau, 0.0, kColorA, kColorB, length), falling.first), 1e-9);
    }
  }
}

TEST(OpticsPiece, ZeroLengthIsNothing) {
  const SegmentOptics piece = integrateLinearPiece(5.0, 9.0, kColorA, kColorB, 0.0);
  EXPECT_EQ(piece.rgb, dvec3(0.0));
  EXPECT_EQ(piece.alpha, 0.0);
  EXPECT_EQ(piece.transmittance, 1.0);
  const SegmentOptics segment = integrateSegment(threePoints(), 0.1, 0.9, 0.0);
  EXPECT_EQ(segment.alpha, 0.0);
  EXPECT_EQ(segment.transmittance, 1.0);
}

TEST(OpticsPiece, FormsAgreeAcrossTheThinPieceBound) {
  // max(a, b) = 1 is where the series hands over to erfcx, Dawson or the
  // constant form; one ulp either side of it the weights must agree. With
  // other = 1 the thick side has |d| of one ulp: the tiny-difference case.
  const double below = std::nextafter(1.0, 0.0), above = std::nextafter(1.0, 2.0);
  for (double other : {0.0, 1e-6, 0.3, 0.999999, 1.0}) {
    const double otherThin = std::min(other, below);
    for (bool frontOnBound : {true, false}) {
      const PieceWeights thin =
          frontOnBound ? linearPieceWeights(below, otherThin) : linearPieceWeights(otherThin, below);
      const PieceWeights thick = frontOnBound ? linearPieceWeights(above, other) : linearPieceWeights(other, above);
      EXPECT_NEAR(thin.front, thick.front, 1e-14) << other << " " << frontOnBound;
      EXPECT_NEAR(thin.back, thick.back, 1e-14) << other << " " << frontOnBound;
      EXPECT_NEAR(thin.front + thin.back, thin.alpha, 1e-15);
      EXPECT_NEAR(thick.front + thick.back, thick.alpha, 1e-15);
    }
  }
}

TEST(OpticsPiece, SplittingAPieceChangesNothing) {
  // A linear piece cut at its middle and composited front to back is the
  // same piece: the weights, the compositing and transmittance agree.
  for (const auto& [tau0, tau1, length] : {std::array<double, 3>{0.2, 30.0, 1.0},
                                           {30.0, 0.2, 1.0},
                                           {1e-3, 2e-3, 0.5},
                                           {5.0, 5.0 + 1e-7, 3.0},
                                           {900.0, 2.0, 0.05}}) {
    const SegmentOptics whole = integrateLinearPiece(tau0, tau1, kColorA, kColorB, length);
    const double tauMid = 0.5 * (tau0 + tau1);
    const dvec3 colorMid = 0.5 * (kColorA + kColorB);
    const SegmentOptics halves =
        compositeFrontToBack(integrateLinearPiece(tau0, tauMid, kColorA, colorMid, 0.5 * length),
                             integrateLinearPiece(tauMid, tau1, colorMid, kColorB, 0.5 * length));
    for (int channel = 0; channel < 3; ++channel) {
      EXPECT_NEAR(halves.rgb[channel], whole.rgb[channel], 1e-13 * whole.rgb[channel]);
    }
    EXPECT_NEAR(halves.alpha, whole.alpha, 1e-14 * whole.alpha);
    EXPECT_NEAR(halves.transmittance, whole.transmittance, 1e-13 * whole.transmittance);
  }
}

// ----------------------------------------------------------- whole segments

// Seven breakpoints with a transparent interval [0.3, 0.45] and an
// extinction that rises and falls by factors up to 15.
TransferFunction manyBreakpoints() {
  return TransferFunction::fromRows(std::vector<std::array<double, 5>>{
      {0.00, 0.1, 0.2, 0.9, 0.5},
      {0.15, 0.0, 0.8, 0.3, 4.0},
      {0.30, 0.9, 0.9, 0.1, 0.0},
      {0.45, 1.0, 0.0, 0.0, 0.0},
      {0.60, 0.2, 0.4, 1.0, 30.0},
      {0.80, 0.5, 0.5, 0.5, 2.0},
      {1.00, 0.0, 1.0, 0.0, 12.0},
  });
}

struct SegmentCase {
  double scalarFront, scalarBack, length;
};

const SegmentCase kSegments[] = {
    {-0.2, 1.3, 0.7},    // every breakpoint, both ends beyond the range
    {0.05, 0.95, 2.0},   // five breakpoints
    {0.15, 0.80, 0.3},   // starts and ends on breakpoints
    {0.59, 0.61, 1.0},   // one breakpoint, short scalar span
    {0.10, 0.90, 20.0},  // optical depth about 200
    {0.25, 0.50, 0.9},   // into and out of the transparent interval
    {0.0001, 0.9999, 1e-4},
};

TEST(OpticsSegment, BreakpointSplitMatchesQuadratureBothWays) {
  const TransferFunction transfer = manyBreakpoints();
  double worst = 0.0;
  for (const SegmentCase& c : kSegments) {
    for (bool reversed : {false, true}) {
      const double sf = reversed ? c.scalarBack : c.scalarFront;
      const double sb = reversed ? c.scalarFront : c.scalarBack;
      const double error =
          worstError(integrateSegment(transfer, sf, sb, c.length), referenceSegment(transfer, sf, sb, c.length));
      EXPECT_LT(error, 1e-9) << "s " << sf << " -> " << sb << ", length " << c.length;
      worst = std::max(worst, error);
    }
  }
  std::printf("double segment worst relative error %.3g\n", worst);
}

TEST(OpticsSegment, SeenFromTheOtherSideDiffersAndBothSidesAreRight) {
  const TransferFunction transfer = manyBreakpoints();
  const SegmentOptics forward = integrateSegment(transfer, 0.05, 0.95, 0.5);
  const SegmentOptics backward = integrateSegment(transfer, 0.95, 0.05, 0.5);
  EXPECT_LT(worstError(forward, referenceSegment(transfer, 0.05, 0.95, 0.5)), 1e-9);
  EXPECT_LT(worstError(backward, referenceSegment(transfer, 0.95, 0.05, 0.5)), 1e-9);
  // Opacity is the same from both sides, colour is not: the front of the
  // segment hides its back.
  EXPECT_NEAR(forward.alpha, backward.alpha, 1e-14);
  EXPECT_NEAR(forward.transmittance, backward.transmittance, 1e-14 * forward.transmittance);
  EXPECT_GT(glm::length(forward.rgb - backward.rgb), 0.05);
}

TEST(OpticsSegment, TransparentIntervalIsSkippedExactly) {
  const TransferFunction transfer = manyBreakpoints();
  const SegmentOptics inside = integrateSegment(transfer, 0.31, 0.44, 5.0);
  EXPECT_EQ(inside.rgb, dvec3(0.0));
  EXPECT_EQ(inside.alpha, 0.0);
  EXPECT_EQ(inside.transmittance, 1.0);
  // Across it: the two opaque parts composited, as if the gap were not there.
  const double length = 1.0, sf = 0.2, sb = 0.5;
  auto at = [&](double s) { return length * (s - sf) / (sb - sf); };
  const SegmentOptics across = integrateSegment(transfer, sf, sb, length);
  const SegmentOptics parts = compositeFrontToBack(integrateSegment(transfer, sf, 0.3, at(0.3)),
                                                   integrateSegment(transfer, 0.45, sb, length - at(0.45)));
  for (int channel = 0; channel < 3; ++channel) EXPECT_NEAR(across.rgb[channel], parts.rgb[channel], 1e-15);
  EXPECT_NEAR(across.alpha, parts.alpha, 1e-15);
}

TEST(OpticsSegment, StepTakesEachSidesValue) {
  // Constant red, tau 1 below 0.5; constant green, tau 3 above.
  const TransferFunction transfer = TransferFunction::fromRows(std::vector<std::array<double, 5>>{
      {0.0, 1.0, 0.0, 0.0, 1.0}, {0.5, 1.0, 0.0, 0.0, 1.0}, {0.5, 0.0, 1.0, 0.0, 3.0}, {1.0, 0.0, 1.0, 0.0, 3.0}});
  const double length = 0.8;  // 0.3 of it below the step for s from 0.2 to 1.0
  const double lowPart = length * 0.3 / 0.8, highPart = length - lowPart;
  const SegmentOptics red = integrateLinearPiece(1.0, 1.0, dvec3(1, 0, 0), dvec3(1, 0, 0), lowPart);
  const SegmentOptics green = integrateLinearPiece(3.0, 3.0, dvec3(0, 1, 0), dvec3(0, 1, 0), highPart);
  const SegmentOptics up = integrateSegment(transfer, 0.2, 1.0, length);
  const SegmentOptics down = integrateSegment(transfer, 1.0, 0.2, length);
  const SegmentOptics upExpected = compositeFrontToBack(red, green);
  const SegmentOptics downExpected = compositeFrontToBack(green, red);
  for (int channel = 0; channel < 3; ++channel) {
    EXPECT_NEAR(up.rgb[channel], upExpected.rgb[channel], 1e-15);
    EXPECT_NEAR(down.rgb[channel], downExpected.rgb[channel], 1e-15);
  }
  EXPECT_NEAR(up.alpha, upExpected.alpha, 1e-15);
  EXPECT_LT(worstError(up, referenceSegment(transfer, 0.2, 1.0, length)), 1e-9);
  EXPECT_LT(worstError(down, referenceSegment(transfer, 1.0, 0.2, length)), 1e-9);
  // Starting exactly on the step: each direction sees its own side.
  const SegmentOptics fromStepUp = integrateSegment(transfer, 0.5, 1.0, 0.1);
  const SegmentOptics fromStepDown = integrateSegment(transfer, 0.5, 0.0, 0.1);
  EXPECT_EQ(fromStepUp.rgb.r, 0.0);
  EXPECT_GT(fromStepUp.rgb.g, 0.0);
  EXPECT_EQ(fromStepDown.rgb.g, 0.0);
  EXPECT_GT(fromStepDown.rgb.r, 0.0);
}

TEST(OpticsSegment, ConstantAndNanScalars) {
  const TransferFunction transfer = threePoints();
  const SegmentOptics constant = integrateSegment(transfer, 0.75, 0.75, 0.4);
  const TransferSample value = transfer.evaluate(0.75);
  const double alpha = -std::expm1(-value.tau * 0.4);
  EXPECT_NEAR(constant.alpha, alpha, 1e-15);
  EXPECT_NEAR(constant.rgb.r, value.color.r * alpha, 1e-15);
  const SegmentOptics nan = integrateSegment(transfer, std::nan(""), 0.5, 1.0);
  EXPECT_EQ(nan.alpha, 0.0);
  EXPECT_EQ(nan.rgb, dvec3(0.0));
}

// ------------------------------------------------------------- float twin

// The float closed forms (shaders/include/optics_piece.h, as the GPU runs
// them) against the double ones, on the same float inputs, over the piece
// grid: 1e-5 relative on rgb, alpha and transmittance (measured worst is
// printed; about 2e-6).
TEST(OpticsFloat, PieceMatchesDoubleOverTheGrid) {
  const glm::vec3 colorA(kColorA), colorB(kColorB);
  double worstColor = 0.0, worstTransmittance = 0.0;
  PieceCase worstCase{};
  for (const PieceCase& c : pieceGrid()) {
    const float tauFront = static_cast<float>(c.tauFront), tauBack = static_cast<float>(c.tauBack);
    const float length = static_cast<float>(c.length);
    for (bool swapColors : {false, true}) {
      const glm::vec3 front = swapColors ? colorB : colorA, back = swapColors ? colorA : colorB;
      const glsl::SegmentOptics single = glsl::integrateLinearPiece(tauFront, tauBack, front, back, length);
      // The double reference sees exactly what the float code saw: the float
      // products tau * length.
      const PieceWeights w =
          linearPieceWeights(static_cast<double>(tauFront * length), static_cast<double>(tauBack * length));
      double colorError = relativeError(single.alpha, w.alpha);
      for (int channel = 0; channel < 3; ++channel) {
        const double exact = w.front * front[channel] + w.back * back[channel];
        colorError = std::max(colorError, relativeError(single.rgb[channel], exact));
      }
      const double transmittanceError = relativeError(single.transmittance, w.transmittance);
      EXPECT_LT(colorError, 1e-5) << "tau " << tauFront << " -> " << tauBack << ", length " << length;
      EXPECT_LT(transmittanceError, 1e-5) << "tau " << tauFront << " -> " << tauBack << ", length " << length;
      if (colorError > worstColor) {
        worstColor = colorError;
        worstCase = c;
      }
      worstTransmittance = std::max(worstTransmittance, transmittanceError);
    }
  }
  std::printf("float piece worst relative error: rgb and alpha %.3g (tau %g -> %g, length %g), transmittance %.3g\n",
              worstColor, worstCase.tauFront, worstCase.tauBack, worstCase.length, worstTransmittance);
}

// The float weights over a dense grid of (tau * length) at both ends, from
// the thin pieces of the series through its bound to the thick ones.
TEST(OpticsFloat, WeightsMatchDoubleOnADenseGrid) {
  std::vector<float> values;
  for (int i = 0; i <= 160; ++i) values.push_back(0.025f * static_cast<float>(i));  // 0 .. 4
  for (float v : {1e-7f, 1e-4f, 0.999f, 1.001f, 7.0f, 30.0f, 100.0f}) values.push_back(v);
  double worst = 0.0;
  for (float a : values) {
    for (float b : values) {
      if (a == 0.0f && b == 0.0f) continue;
      const glsl::PieceWeights single = glsl::linearPieceWeights(a, b);
      const PieceWeights exact = linearPieceWeights(a, b);
      const double error = std::max({relativeError(single.front, exact.front), relativeError(single.back, exact.back),
                                     relativeError(single.alpha, exact.alpha)});
      EXPECT_LT(error, 1e-5) << "a " << a << " b " << b;
      worst = std::max(worst, error);
    }
  }
  std::printf("float weights worst relative error %.3g\n", worst);
}

TEST(OpticsFloat, CompositingMatchesDouble) {
  const glsl::SegmentOptics front =
      glsl::integrateLinearPiece(2.0f, 40.0f, glm::vec3(kColorA), glm::vec3(kColorB), 0.5f);
  const glsl::SegmentOptics back =
      glsl::integrateLinearPiece(40.0f, 1.0f, glm::vec3(kColorB), glm::vec3(kColorA), 0.7f);
  const glsl::SegmentOptics both = glsl::compositeFrontToBack(front, back);
  const SegmentOptics expected = compositeFrontToBack(integrateLinearPiece(2.0, 40.0, kColorA, kColorB, 0.5),
                                                      integrateLinearPiece(40.0, 1.0, kColorB, kColorA, 0.7));
  for (int channel = 0; channel < 3; ++channel)
    EXPECT_NEAR(both.rgb[channel], expected.rgb[channel], 1e-5 * expected.rgb[channel]);
  EXPECT_NEAR(both.alpha, expected.alpha, 1e-6);
  EXPECT_NEAR(both.transmittance, expected.transmittance, 1e-5 * expected.transmittance);
  const glsl::SegmentOptics clear = glsl::transparentSegment();
  const glsl::SegmentOptics same = glsl::compositeFrontToBack(clear, front);
  EXPECT_EQ(same.rgb, front.rgb);
  EXPECT_EQ(same.alpha, front.alpha);
}

}  // namespace
}  // namespace cellproj
