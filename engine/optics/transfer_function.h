// Piecewise-linear transfer function (DESIGN.md §1): scalar s -> colour
// C(s) = (r, g, b), not premultiplied, and extinction tau(s) >= 0 per world
// unit of length.
#pragma once

#include <array>
#include <cstddef>
#include <glm/glm.hpp>
#include <span>
#include <vector>

namespace cellproj {

// The transfer function's value at one scalar.
struct TransferSample {
  glm::dvec3 color{0.0};  // not premultiplied
  double tau = 0.0;       // extinction per world unit
};

// Breakpoints (s_i, C_i, tau_i), i = 0 .. size()-1, stored as flat arrays.
// Between breakpoints C and tau are linear in s; a scalar below s_0 or
// above the last breakpoint takes the value of that end point (VTK's
// clamping). Equal neighbouring s make a step: evaluate() at the step gives
// the value of the later breakpoint (right-continuous), and the segment
// integrals use each side's value on each side. A NaN scalar is
// transparent: black, tau 0.
class TransferFunction {
 public:
  // scalars non-decreasing and finite; colors and taus as many (at least
  // one); taus >= 0 and finite; colours finite. Throws std::invalid_argument
  // naming the first bad breakpoint (the scene loader adds file and line).
  TransferFunction(std::vector<double> scalars, std::vector<glm::dvec3> colors, std::vector<double> taus);
  // Rows [s, r, g, b, tau] as in a scene's [transfer] points.
  static TransferFunction fromRows(std::span<const std::array<double, 5>> rows);

  TransferSample evaluate(double s) const;

  size_t size() const { return scalars_.size(); }
  // The breakpoints s_i, non-decreasing.
  std::span<const double> breakpoints() const { return scalars_; }
  std::span<const glm::dvec3> colors() const { return colors_; }
  std::span<const double> taus() const { return taus_; }
  TransferSample node(size_t index) const { return {colors_[index], taus_[index]}; }

  // The value on linear interval `interval`: -1 is the constant part below
  // s_0, size()-1 the constant part above the last breakpoint, and i in
  // between runs from breakpoint i to i+1 (which must differ). s is clamped
  // to the interval, and its ends give the breakpoint values exactly.
  TransferSample evaluateOnInterval(ptrdiff_t interval, double s) const;

 private:
  std::vector<double> scalars_;
  std::vector<glm::dvec3> colors_;
  std::vector<double> taus_;
};

// The optional [transfer] normalize = true: s is mapped from the field's
// [min, max] to [0, 1] by the caller before the transfer function sees it.
// A degenerate range (max == min) maps every scalar to 0.
struct ScalarNormalization {
  double offset = 0.0;  // subtracted first
  double scale = 1.0;   // then multiplied

  static ScalarNormalization fromRange(double min, double max);
  double apply(double s) const { return (s - offset) * scale; }
};

}  // namespace cellproj
