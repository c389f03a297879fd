#include "engine/render/auto_color.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "cell_projection.h"

namespace cellproj {

namespace g = cellproj::glsl;

namespace {

// budgetBin's bins: a quarter octave from 2^-40 (below: bin 0, with 0) to
// 2^2.
constexpr int kBinsPerOctave = 4;
constexpr int kLowestOctave = -40;
constexpr int kBins = (2 - kLowestOctave) * kBinsPerOctave + 1;

}  // namespace

int budgetBin(float key) {
  if (!(key > 0)) return 0;
  const int bin = 1 + int(std::floor((std::log2(key) - float(kLowestOctave)) * float(kBinsPerOctave)));
  return std::clamp(bin, 0, kBins - 1);
}

int budgetKeepBin(std::span<const float> keys, std::span<const float> weights, double budget) {
  std::array<double, kBins> binWeight{};
  double total = 0;
  for (size_t k = 0; k < keys.size(); ++k) {
    binWeight[size_t(budgetBin(keys[k]))] += weights[k];
    total += weights[k];
  }
  if (total <= budget) return kBins - 1;
  double running = 0;
  int keep = -1;
  while (keep + 1 < kBins && running + binWeight[size_t(keep + 1)] <= budget) running += binWeight[size_t(++keep)];
  return keep;
}

AutoColor::AutoColor(const g::TransferTable& table) {
  for (int k = 0; k < table.count.x; ++k) {
    scalars_.push_back(table.scalars[k / 4][k % 4]);
    nodes_.push_back(table.nodes[k]);
  }
}

g::vec4 AutoColor::at(float s) const {
  if (s <= scalars_.front()) return nodes_.front();
  if (s >= scalars_.back()) return nodes_.back();
  const size_t k = size_t(std::upper_bound(scalars_.begin(), scalars_.end(), s) - scalars_.begin());
  const float width = scalars_[k] - scalars_[k - 1];
  const float t = width > 0 ? (s - scalars_[k - 1]) / width : 1.0f;
  return nodes_[k - 1] + (nodes_[k] - nodes_[k - 1]) * t;
}

double AutoColor::cellEstimate(float s0, float s1, float depth) const {
  if (!(s0 <= s1)) return 1.0;  // NaN scalars: nothing is known, so pixel-exact
  const g::vec4 a = at(s0), b = at(s1);
  g::vec4 low = glm::min(a, b), high = glm::max(a, b);
  g::vec4 bend(0.0f);
  for (size_t k = 0; k < scalars_.size(); ++k) {
    if (!(scalars_[k] > s0 && scalars_[k] < s1)) continue;
    const g::vec4 v = nodes_[k];
    const g::vec4 chord = a + (b - a) * ((scalars_[k] - s0) / (s1 - s0));
    bend = glm::max(bend, glm::abs(v - chord));
    low = glm::min(low, v);
    high = glm::max(high, v);
  }
  const double tau = high.w, l = std::max(0.0f, depth);
  const double opacity = 1.0 - std::exp(-tau * l);
  const double spread = std::max({high.x - low.x, high.y - low.y, high.z - low.z});
  const double bendColor = std::max({bend.x, bend.y, bend.z});
  return kTightness * (opacity * (bendColor + spread * std::sqrt(std::min(1.0, tau * l))) +
                       (1.0 - std::exp(-double(bend.w) * l)));
}

void AutoColor::choose(const CellFrame& frame, int width, int height, double maxError, std::vector<uint8_t>* exact,
                       AutoColorChoice* choice) {
  const size_t count = frame.drawn.size();
  exact->assign(count, 0);
  density_.resize(count);
  weight_.resize(count);
  boxes_.resize(count);
  const g::ProjectionParams params = g::frameProjection(frame.constants);
  const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
  tileOpacity_.assign(size_t(tilesX) * size_t(tilesY), 0.0f);
  // Pass 1: each cell's estimate, box (in tiles) and opacity spread over
  // the tiles of its box.
  for (size_t k = 0; k < count; ++k) {
    const g::CellRecord& record = frame.cell(k);
    const uint32_t ids[8] = {record.pointsLow.x,  record.pointsLow.y,  record.pointsLow.z,  record.pointsLow.w,
                             record.pointsHigh.x, record.pointsHigh.y, record.pointsHigh.z, record.pointsHigh.w};
    const int n = std::min<int>(8, int(record.info.x));
    float s0 = INFINITY, s1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
    g::vec2 box0(INFINITY), box1(-INFINITY);
    bool nan = false;
    for (int c = 0; c < n; ++c) {
      const g::vec4 p = frame.points[ids[c]];
      nan |= std::isnan(p.w);
      s0 = std::min(s0, p.w);
      s1 = std::max(s1, p.w);
      z0 = std::min(z0, p.z);
      z1 = std::max(z1, p.z);
      const g::vec2 ndc = g::projectToNdc(params, g::vec3(p));
      box0 = glm::min(box0, ndc);
      box1 = glm::max(box1, ndc);
    }
    // The box within the view, in pixels (x right, y down as the image's).
    const float x0 = std::clamp((box0.x + 1.0f) * 0.5f * float(width), 0.0f, float(width));
    const float x1 = std::clamp((box1.x + 1.0f) * 0.5f * float(width), 0.0f, float(width));
    const float y0 = std::clamp((1.0f - box1.y) * 0.5f * float(height), 0.0f, float(height));
    const float y1 = std::clamp((1.0f - box0.y) * 0.5f * float(height), 0.0f, float(height));
    const double area = double(std::max(0.0f, x1 - x0)) * double(std::max(0.0f, y1 - y0));
    const double e = nan ? 1.0 : cellEstimate(s0, s1, z1 - z0);
    const double tau = nan ? 0.0 : std::max(at(s0).w, at(s1).w);
    const double opacity = nan ? 1.0 : 1.0 - std::exp(-tau * double(std::max(0.0f, z1 - z0)));
    Box& box = boxes_[k];
    box.x0 = uint16_t(std::min(int(x0) / kTile, tilesX - 1));
    box.x1 = uint16_t(std::min(int(x1) / kTile, tilesX - 1));
    box.y0 = uint16_t(std::min(int(y0) / kTile, tilesY - 1));
    box.y1 = uint16_t(std::min(int(y1) / kTile, tilesY - 1));
    density_[k] = float(e);
    weight_[k] = float(e * area);
    const int tiles = (box.x1 - box.x0 + 1) * (box.y1 - box.y0 + 1);
    const float share = float(opacity * area / tiles);
    for (int ty = box.y0; ty <= box.y1; ++ty)
      for (int tx = box.x0; tx <= box.x1; ++tx) tileOpacity_[size_t(ty) * size_t(tilesX) + size_t(tx)] += share;
  }
  // Pass 2: a cell's error reaches the image through what lies in front of
  // it. Where the cells over a tile hold more opacity than its pixels
  // (their sum of opacity times area over the tile's area, above 1), the
  // image's share of each cell's error is about the reciprocal: the
  // pixel's colour is sum_i T_i a_i c_i with sum_i T_i a_i <= 1.
  const float tilePixels = float(kTile * kTile);
  double total = 0;
  for (size_t k = 0; k < count; ++k) {
    const Box& box = boxes_[k];
    float reach = 0;
    for (int ty = box.y0; ty <= box.y1; ++ty)
      for (int tx = box.x0; tx <= box.x1; ++tx)
        reach += 1.0f / std::max(1.0f, tileOpacity_[size_t(ty) * size_t(tilesX) + size_t(tx)] / tilePixels);
    weight_[k] *= reach / float((box.x1 - box.x0 + 1) * (box.y1 - box.y0 + 1));
    total += weight_[k];
  }
  const double pixels = double(width) * double(height);
  // The cells with the largest e go to pixel-exact until the rest fit.
  const int keep = maxError <= 0 ? -1 : budgetKeepBin(density_, weight_, maxError * pixels);
  double kept = 0;
  uint64_t exactCells = 0;
  for (size_t k = 0; k < count; ++k) {
    if (budgetBin(density_[k]) > keep) {
      (*exact)[k] = 1;
      ++exactCells;
    } else {
      kept += weight_[k];
    }
  }
  choice->exactCells = exactCells;
  choice->thickCells = count - exactCells;
  choice->thickEstimate = pixels > 0 ? total / pixels : 0;
  choice->estimate = pixels > 0 ? kept / pixels : 0;
}

}  // namespace cellproj
