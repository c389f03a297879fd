// color = "auto" (issue 13 item 4: model no more than a scene needs): each
// drawn cell is drawn with thick-exact (colour exact at the thick vertex,
// interpolated over the piece) or with pixel-exact (each pixel's own ray
// through the cell: the linear truth), chosen per frame on the CPU from
// data the frame already has, so that the image's estimated mean error
// stays under render.max_error.
//
// The estimate (per pixel of a cell, the largest channel's error of
// thick-exact against the truth) is made from the cell's scalar range
// [s0, s1], its depth extent l (camera z, world units: the longest ray
// segment it can hold, to a few per cent), and the transfer function over
// [s0, s1]: its largest extinction tau, the spread of its colour, and how
// far colour and extinction bend away from their chords at the breakpoints
// inside (thick-exact interpolates what is linear between breakpoints
// well, and a breakpoint inside a piece not at all):
//
//   e = k (a (bend_c + spread_c sqrt(min(1, tau l))) + (1 - exp(-bend_tau l))),
//   a = 1 - exp(-tau l).
//
// The first term bounds the colour's error weighted by the opacity the
// pixel can have: a breakpoint's bend, and the share of the colour's
// spread that attenuation along a thick segment moves its mean (the
// square root of min(1, tau l): on the three scenes named at k below it
// ranked the cells better than the first power, which left 1.1-1.4e-4
// where 1e-4 was asked). The second is the opacity's error where the
// extinction bends. A cell weighs e times its projected bounding box
// (pixels) times the share of it that reaches the image (choose(): the
// opacity in front, per 16-pixel tile); the cells with the largest e go
// to pixel-exact until the sum of the rest, over the image's pixels, is
// under max_error.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/render/cell_frame.h"
#include "transfer_table.h"

namespace cellproj {

// The cut both `auto`s make: items ranked by a key, in histogram bins of a
// quarter octave of log2(key) (key 0 in bin 0), O(n), no sort. keepBin: the
// highest bin whose items, with every bin below, weigh at most `budget`
// (-1 when even bin 0 does not fit); the items above it are treated.
int budgetBin(float key);
int budgetKeepBin(std::span<const float> keys, std::span<const float> weights, double budget);

struct AutoColorChoice {
  uint64_t exactCells = 0, thickCells = 0;
  // The estimate of the image's mean error with every cell thick-exact, and
  // with this choice (both over width x height pixels).
  double thickEstimate = 0, estimate = 0;
};

class AutoColor {
 public:
  // k: summed as choose() sums it, the formula alone with every cell
  // thick-exact came to 46, 63 and 93 times the mean error measured
  // against the linear reference on the default shell, bluntfin and
  // combustor, and the cells it ranked lowest held more than their share.
  // k = 1/25 is the largest that met max_error = 1e-3, 3e-4 and 1e-4 on all
  // three (tests/render/auto_color_test.cpp holds 1e-3 and 1e-4).
  static constexpr double kTightness = 1.0 / 25.0;

  explicit AutoColor(const glsl::TransferTable& table);

  // Per drawn cell of `frame` (drawn order) 1 where it is drawn with
  // pixel-exact, 0 with thick-exact. maxError 0: every cell pixel-exact.
  void choose(const CellFrame& frame, int width, int height, double maxError, std::vector<uint8_t>* exact,
              AutoColorChoice* choice);

  // The estimate e above for one cell (tests).
  double cellEstimate(float s0, float s1, float depth) const;

 private:
  // The transfer function at s: r, g, b, tau (clamped outside its nodes).
  glsl::vec4 at(float s) const;

  std::vector<float> scalars_;
  std::vector<glsl::vec4> nodes_;
  // choose()'s per drawn cell: e, e times the cell's box (pixels) and the
  // share of it that reaches the image, the box in tiles; per tile of
  // kTile x kTile pixels the cells' opacity times area over it.
  static constexpr int kTile = 16;
  struct Box {
    uint16_t x0, y0, x1, y1;
  };
  std::vector<float> density_, weight_;
  std::vector<Box> boxes_;
  std::vector<float> tileOpacity_;
};

}  // namespace cellproj
