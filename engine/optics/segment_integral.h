// The emission–absorption integral over one ray segment (DESIGN.md §1), in
// double: the CPU reference's optics and the yardstick of the GPU's float
// twin (shaders/include/optics_piece.h, the same formulas).
//
// Model, with t in world units from the segment's front (the end nearer the
// eye) to its back at t = l:
//   alpha = 1 - exp(-∫_0^l tau dt)
//   rgb   = ∫_0^l C(s(t)) tau(s(t)) exp(-∫_0^t tau) dt     (premultiplied)
// Segments composite front to back by compositeFrontToBack, back to front by
// rgb_new = (1 - alpha) rgb_old + rgb (the paper's equation (1)).
//
// Accuracy (tests/optics/optics_test.cpp, against 100,000-point
// Gauss–Legendre quadrature in long double; asserted 1e-9): relative error
// on rgb, alpha and transmittance at most 6e-15 per piece for tau from 1e-3
// to 1e3 per world unit in either order, optical depths from 1e-8 to 50 and
// tau differences down to 1e-6 / l; 4e-14 for segments across up to seven
// breakpoints (optical depths to 200).
//
// Why a separate double implementation rather than the shared header with a
// double type: the shared erfcx and Dawson are float-accurate fits (a
// degree-11 polynomial, Rybicki's sum with h = 0.4) and its series has a
// fixed 16 terms; the reference needs std::erfc, a continued fraction, a
// finer Rybicki step and a convergence test, none of which a shader wants.
// Both use the same formulas and switch forms at the same bound
// (max(tau_front, tau_back) * length = 1), so the twin test compares like
// with like.
#pragma once

#include <glm/glm.hpp>

#include "engine/optics/transfer_function.h"

namespace cellproj {

// A segment, or several composited.
struct SegmentOptics {
  glm::dvec3 rgb{0.0};         // premultiplied colour
  double alpha = 0.0;          // opacity 1 - exp(-∫tau)
  double transmittance = 1.0;  // exp(-∫tau): kept because 1 - alpha has no
                               // digits left once alpha is near 1
};

// The weights of a piece along which tau varies linearly: for a colour that
// also varies linearly from C_front to C_back,
//   rgb = front * C_front + back * C_back,   alpha = front + back (to rounding).
// front, back >= 0, so rgb has no cancellation for non-negative colours.
struct PieceWeights {
  double front = 0.0;
  double back = 0.0;
  double alpha = 0.0;
  double transmittance = 1.0;
};

// tauLengthFront = tau at the front end times the piece's length, likewise
// at the back; both >= 0 and finite (dimensionless; the optical depth is
// their mean). Depends on nothing else, so it also suits pre-integration
// tables.
PieceWeights linearPieceWeights(double tauLengthFront, double tauLengthBack);

// The piece of length >= 0 (world units) with extinction tauFront, tauBack
// >= 0 (per world unit) and colours colorFront, colorBack (not
// premultiplied) at its front and back ends, each linear along the piece.
SegmentOptics integrateLinearPiece(double tauFront, double tauBack, const glm::dvec3& colorFront,
                                   const glm::dvec3& colorBack, double length);

// `back` seen through `front` (front nearer the eye).
SegmentOptics compositeFrontToBack(const SegmentOptics& front, const SegmentOptics& back);

// The segment of length >= 0 (world units) along which the scalar runs
// linearly from scalarFront (nearer the eye) to scalarBack, through
// `transfer`: split at every breakpoint the scalar crosses, each piece
// integrated in closed form, the pieces composited front to back. Either
// scalar NaN: transparent.
SegmentOptics integrateSegment(const TransferFunction& transfer, double scalarFront, double scalarBack, double length);

}  // namespace cellproj
