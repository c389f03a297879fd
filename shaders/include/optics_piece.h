// The emission–absorption integral over one ray piece along which extinction
// and colour vary linearly (DESIGN.md §1), in float, for the GPU and for its
// C++ twin (glsl_cpp.h). The double reference that this follows formula for
// formula is engine/optics/segment_integral.h; its .cpp derives the forms.
//
// Units: tau is extinction per world unit, lengths are world units, so
// tau * length is dimensionless. Colours going in are not premultiplied;
// rgb coming out is premultiplied (the colour emitted towards the eye,
// already attenuated inside the piece).
//
// Accuracy (tests/optics, against the double closed forms on the same float
// inputs, for tau from 1e-3 to 1e3 per world unit and optical depths up to
// 50): relative error below 1e-5 on rgb, alpha and transmittance. Measured
// worst: rgb and alpha 1.0e-6 on that grid, the weights 1.3e-6 (the
// quadrature's, within a step); transmittance 2e-6, all of it the float
// rounding of the optical depth (depth * 6e-8) that exp amplifies.
#ifndef CELLPROJ_OPTICS_PIECE_H
#define CELLPROJ_OPTICS_PIECE_H

#include "glsl_cpp.h"
#include "optics_special.h"

CELLPROJ_SHARED_BEGIN

// Value types, not buffer layouts (no std430 layout is promised; a buffer
// of them would need its own static_asserts).
//
// A piece of ray, or several composited: rgb premultiplied, alpha its
// opacity 1 - exp(-∫tau), transmittance exp(-∫tau). Both are kept because
// 1 - alpha loses all its digits once alpha is near 1 (what lies behind an
// almost opaque piece still needs its true, tiny, weight).
struct SegmentOptics {
  vec3 rgb;
  float alpha;
  float transmittance;
};

// The weights of a linear piece: rgb = front * C_front + back * C_back,
// alpha = front + back (to rounding), transmittance = exp(-optical depth).
struct PieceWeights {
  float front;
  float back;
  float alpha;
  float transmittance;
};

CELLPROJ_FN SegmentOptics transparentSegment() {
  SegmentOptics s;
  s.rgb = vec3(0.0f);
  s.alpha = 0.0f;
  s.transmittance = 1.0f;
  return s;
}

// The deepest end of a step (tau * length). Within it stepWeights is
// within 1.3e-6 of the weights, relative, each of them.
const float kPieceStepDepth = 2.0f;

// One Gauss–Legendre node's share of a step's weights: u in [0, 1] along
// the step, weight the node's (summing to 1 over [0, 1]).
CELLPROJ_FN vec2 gaussNodeWeights(float a, float d, float u, float weight) {
  float tau = a + 2.0f * d * u;
  float share = weight * tau * exp(-(a + d * u) * u);
  return vec2((1.0f - u) * share, u * share);
}

// The weights of linearPieceWeights (below) for a step whose ends are at
// most kPieceStepDepth deep, both ends' tau * length (a, b): front =
// ∫ (1-u) tau(u) exp(-T(u)) du and back = ∫ u tau(u) exp(-T(u)) du, T(u) =
// a u + d u², by 5-point Gauss–Legendre quadrature. Every node's share is
// positive, so nothing cancels as the depth -> 0; no branch, no special
// function. Why a quadrature, not the series in u (16 terms up to depth 1,
// or 8 up to 1/4): a shader runs every term for every step, and 5 nodes up
// to depth 2 cost no more on thin steps and take half the steps of 4 nodes
// up to depth 1 in deep cells (measured on lavapipe: the default shell's tets 2 % faster
// than 4 nodes up to depth 1, box_linear's 27 %; 6 nodes up to depth 3:
// the shell 5 % slower).
CELLPROJ_FN PieceWeights stepWeights(float a, float b) {
  float d = 0.5f * (b - a);
  vec2 sum = gaussNodeWeights(a, d, 0.0469100770306680f, 0.1184634425280945f) +
             gaussNodeWeights(a, d, 0.2307653449471585f, 0.2393143352496832f) +
             gaussNodeWeights(a, d, 0.5f, 0.2844444444444444f) +
             gaussNodeWeights(a, d, 0.7692346550528415f, 0.2393143352496832f) +
             gaussNodeWeights(a, d, 0.9530899229693320f, 0.1184634425280945f);
  PieceWeights w;
  w.front = sum.x;
  w.back = sum.y;
  w.alpha = w.front + w.back;  // GLSL has no expm1; this sum is as accurate
  w.transmittance = exp(-0.5f * (a + b));
  return w;
}

// Weights of a piece with tau * length = tauLengthFront at the end nearer
// the eye and tauLengthBack at the other (both >= 0; negative values are
// taken as 0). See engine/optics/segment_integral.cpp for the derivation:
// with u in [0, 1] along the piece, a = tauLengthFront, b = tauLengthBack,
// T(u) = a u + d u², d = (b - a) / 2, and E = ∫_0^1 exp(-T(u)) du,
//   front = 1 - E,   back = E - exp(-T(1)).
// The closed forms in one step, the float twin of engine/optics' double
// ones; the shaders integrate in quadrature steps instead
// (integrateLinearPiece), and the tests hold both to the double forms.
CELLPROJ_FN PieceWeights linearPieceWeights(float tauLengthFront, float tauLengthBack) {
  float a = max(tauLengthFront, 0.0f);
  float b = max(tauLengthBack, 0.0f);
  float opticalDepth = 0.5f * (a + b);
  PieceWeights w;
  w.front = 0.0f;
  w.back = 0.0f;
  w.alpha = 0.0f;
  w.transmittance = 1.0f;
  if (opticalDepth <= 0.0f) return w;
  float d = 0.5f * (b - a);
  w.transmittance = exp(-opticalDepth);
  if (max(a, b) <= kPieceStepDepth) return stepWeights(a, b);
  float meanExp;  // E
  if (abs(d) < 1e-30f) {
    // Constant tau (or a difference GPUs would flush to zero): E = (1 - e^-a) / a.
    meanExp = (1.0f - w.transmittance) / opticalDepth;
  } else if (d > 0.0f) {
    // Increasing tau: complete the square, ∫ exp(-x²) = (sqrt(pi)/2) (erfc(x0) - erfc(x1)),
    // and let erfcx carry the exponentials: exp(x0² - a²/4d) = 1, exp(x1² - a²/4d) = e^-T(1).
    float r = sqrt(d);
    meanExp = (0.886226925f / r) *
              (erfcxApprox(a / (2.0f * r)) - w.transmittance * erfcxApprox(b / (2.0f * r)));
  } else {
    // Decreasing tau: ∫ exp(+y²) between y1 = b / 2r and y0 = a / 2r, through Dawson's F.
    float r = sqrt(-d);
    meanExp = (dawsonApprox(a / (2.0f * r)) - w.transmittance * dawsonApprox(b / (2.0f * r))) / r;
  }
  w.front = 1.0f - meanExp;
  w.back = meanExp - w.transmittance;
  w.alpha = 1.0f - w.transmittance;  // the depth exceeds 1/2 here: no cancellation
  return w;
}

// `back` seen through `front` (front nearer the eye).
CELLPROJ_FN SegmentOptics compositeFrontToBack(SegmentOptics front, SegmentOptics back) {
  SegmentOptics s;
  s.rgb = front.rgb + front.transmittance * back.rgb;
  s.alpha = front.alpha + front.transmittance * back.alpha;
  s.transmittance = front.transmittance * back.transmittance;
  return s;
}

// Quadrature steps (stepWeights: each step's ends at most
// kPieceStepDepth deep) until the light left is below kPieceOpaque: what
// follows adds less than that to rgb and alpha. A shader then runs one
// branch-free quadrature per step where linearPieceWeights' three closed
// forms would all run (a SIMD device executes every branch some lane
// takes). A thin piece
// is one step. A full step is at least kPieceStepDepth / 2 deep (its
// deeper end is at the bound), so a piece is opaque after at most
// 2 ln(1 / kPieceOpaque) / kPieceStepDepth + 1 = 17 steps.
const float kPieceOpaque = 1e-7f;
const int kMaxPieceSteps = 40;

// A stretch of a ray segment segmentLength world units long, on which
// colour and extinction (rgb, tau per world unit) run linearly in u, the
// fraction of the segment: `start` at u = `from`, changing by `perU` per
// unit of u, up to u = `to`.
struct LinearStretch {
  vec4 start;
  vec4 perU;
  float from;
  float to;
};

// The stretch from v0 at u0 to v1 at u1 (u1 >= u0; an empty one is
// constant).
CELLPROJ_FN LinearStretch linearStretch(vec4 v0, vec4 v1, float u0, float u1) {
  LinearStretch stretch;
  stretch.start = v0;
  stretch.perU = u1 > u0 ? (v1 - v0) / (u1 - u0) : vec4(0.0f);
  stretch.from = u0;
  stretch.to = u1;
  return stretch;
}

// One quadrature step of a stretch (shared by integrateLinearPiece and
// integrateTransfer): from u to `end`, as far as the step depth allows
// (each end at most kPieceStepDepth deep) and at most to the stretch's
// end (forced there where `last`).
struct PieceStep {
  SegmentOptics optics;
  float end;
};

CELLPROJ_FN PieceStep pieceStep(LinearStretch stretch, float segmentLength, float u, bool last) {
  vec4 here = stretch.start + stretch.perU * (u - stretch.from);
  // Depth per unit of u at u, and its rate of change.
  float rate = max(segmentLength * here.w, 0.0f);
  float slope = segmentLength * stretch.perU.w;
  // The step h from u: (rate + slope h) h <= bound where the rate rises,
  // rate h <= bound where it falls (the root below is bound / rate then);
  // the rest of the stretch if that is shorter.
  float bound = kPieceStepDepth;
  float root = rate + sqrt(rate * rate + 4.0f * max(slope, 0.0f) * bound);
  float h = root > 0.0f ? 2.0f * bound / root : 3.0e38f;
  PieceStep step;
  step.end = last ? stretch.to : min(u + h, stretch.to);
  h = step.end - u;
  vec4 there = stretch.start + stretch.perU * (step.end - stretch.from);
  PieceWeights w = stepWeights(rate * h, max(segmentLength * there.w, 0.0f) * h);
  step.optics.rgb = vec3(here) * w.front + vec3(there) * w.back;
  step.optics.alpha = w.alpha;
  step.optics.transmittance = w.transmittance;
  return step;
}

// The piece of length pieceLength (world units) with extinction tauFront,
// tauBack (per world unit) and colours colorFront, colorBack (not
// premultiplied) at its ends, front = nearer the eye; each varies linearly.
// In quadrature steps, composited front to back, until the light left is below
// kPieceOpaque; the transmittance is the closed form's (exact where the
// steps stopped early: what lies behind an opaque piece keeps its true
// weight).
CELLPROJ_FN SegmentOptics integrateLinearPiece(float tauFront, float tauBack, vec3 colorFront,
                                               vec3 colorBack, float pieceLength) {
  float len = max(pieceLength, 0.0f);
  vec4 front = vec4(colorFront, max(tauFront, 0.0f));
  vec4 back = vec4(colorBack, max(tauBack, 0.0f));
  LinearStretch stretch = linearStretch(front, back, 0.0f, 1.0f);
  SegmentOptics total = transparentSegment();
  float u = 0.0f;
  // A loop that leaves at the end of its body (one that tests first runs
  // its body once more, for no lane, on a SIMD device).
  for (int k = 0; k < kMaxPieceSteps; ++k) {
    PieceStep step = pieceStep(stretch, len, u, k == kMaxPieceSteps - 1);
    total = compositeFrontToBack(total, step.optics);
    u = step.end;
    if (!(u < 1.0f) || total.transmittance < kPieceOpaque) break;
  }
  total.transmittance = exp(-0.5f * (front.w * len + back.w * len));
  return total;
}

CELLPROJ_SHARED_END

#endif  // CELLPROJ_OPTICS_PIECE_H
