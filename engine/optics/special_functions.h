// Double-precision special functions of the emission–absorption integrals
// (DESIGN.md §1): the closed forms of a piece whose extinction varies
// linearly need ∫ exp(±x²), which these give without overflow or underflow.
//
// Accuracy (tests/optics/optics_test.cpp, against 30-digit references):
// a relative error of a few units of 1e-16 over the whole real line.
// The float twins that the GPU runs are in shaders/include/optics_special.h.
#pragma once

namespace cellproj {

// Scaled complementary error function erfcx(x) = exp(x²) erfc(x).
// Finite and accurate for every x >= 0 (erfcx(x) ~ 1/(x sqrt(pi)) for
// large x, where erfc alone underflows past x ≈ 26.5); for x < 0 it grows
// like 2 exp(x²) and overflows to +inf below x ≈ -26.6. NaN gives NaN.
double erfcx(double x);

// Dawson's integral F(x) = exp(-x²) ∫_0^x exp(t²) dt. Odd; F(x) ~ 1/(2x)
// for large |x|. NaN gives NaN.
double dawson(double x);

}  // namespace cellproj
