#include "engine/optics/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/core/error.h"

namespace cellproj {

TransferFunction::TransferFunction(std::vector<double> scalars, std::vector<glm::dvec3> colors,
                                   std::vector<double> taus)
    : scalars_(std::move(scalars)), colors_(std::move(colors)), taus_(std::move(taus)) {
  if (scalars_.empty()) throw std::invalid_argument("transfer function: no points");
  if (colors_.size() != scalars_.size() || taus_.size() != scalars_.size()) {
    throw std::invalid_argument(concat("transfer function: ", scalars_.size(), " scalars, ", colors_.size(),
                                       " colours, ", taus_.size(), " taus"));
  }
  for (size_t pointIndex = 0; pointIndex < scalars_.size(); ++pointIndex) {
    const double s = scalars_[pointIndex];
    const glm::dvec3& c = colors_[pointIndex];
    const double tau = taus_[pointIndex];
    if (!std::isfinite(s) || !std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b) || !std::isfinite(tau)) {
      throw std::invalid_argument(concat("transfer point ", pointIndex, ": not a finite number"));
    }
    if (tau < 0.0) {
      throw std::invalid_argument(concat("transfer point ", pointIndex, ": tau ", tau, " is negative"));
    }
    if (pointIndex > 0 && s < scalars_[pointIndex - 1]) {
      throw std::invalid_argument(concat("transfer point ", pointIndex, ": s ", s, " is below the previous point's ",
                                         scalars_[pointIndex - 1]));
    }
  }
}

TransferFunction TransferFunction::fromRows(std::span<const std::array<double, 5>> rows) {
  std::vector<double> scalars, taus;
  std::vector<glm::dvec3> colors;
  for (const auto& row : rows) {
    scalars.push_back(row[0]);
    colors.emplace_back(row[1], row[2], row[3]);
    taus.push_back(row[4]);
  }
  return TransferFunction(std::move(scalars), std::move(colors), std::move(taus));
}

TransferSample TransferFunction::evaluateOnInterval(ptrdiff_t interval, double s) const {
  const ptrdiff_t last = static_cast<ptrdiff_t>(scalars_.size()) - 1;
  if (interval < 0) return node(0);
  if (interval >= last) return node(static_cast<size_t>(last));
  const size_t lower = static_cast<size_t>(interval);
  const double s0 = scalars_[lower], s1 = scalars_[lower + 1];
  // (1 - w) v0 + w v1 rather than v0 + w (v1 - v0): exact at w = 0 and w = 1,
  // so a piece that ends on a breakpoint sees that breakpoint's value.
  const double w = std::clamp((s - s0) / (s1 - s0), 0.0, 1.0);
  return {(1.0 - w) * colors_[lower] + w * colors_[lower + 1], (1.0 - w) * taus_[lower] + w * taus_[lower + 1]};
}

TransferSample TransferFunction::evaluate(double s) const {
  if (std::isnan(s)) return {};
  // The last breakpoint with s_i <= s (right-continuous at steps).
  const ptrdiff_t interval = std::upper_bound(scalars_.begin(), scalars_.end(), s) - scalars_.begin() - 1;
  return evaluateOnInterval(interval, s);
}

ScalarNormalization ScalarNormalization::fromRange(double min, double max) {
  ScalarNormalization n;
  n.offset = min;
  n.scale = max > min ? 1.0 / (max - min) : 0.0;
  return n;
}

}  // namespace cellproj
