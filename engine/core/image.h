// An image as renderers produce it: linear float RGBA, premultiplied,
// A = opacity, row 0 at the top (DESIGN.md §5).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

namespace cellproj {

struct Image {
  int width = 0, height = 0;
  std::vector<glm::vec4> pixels;  // width * height, row-major from the top

  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), glm::vec4(0.0f)) {}
  glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const glm::vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// A pixel's error: its largest absolute channel difference (RGBA).
inline double pixelError(const glm::vec4& a, const glm::vec4& b) {
  double largest = 0;
  for (int c = 0; c < 4; ++c) largest = std::max(largest, std::abs(double(a[c]) - double(b[c])));
  return largest;
}

// How far image a is from image b (same size): absolute differences over
// all four channels.
struct ImageErrors {
  double mean = 0, max = 0;  // mean and largest absolute channel difference
  int maxX = 0, maxY = 0;    // the pixel of the largest
  double fractionOver = 0;   // pixels with any channel off by more than 1/255
};

inline ImageErrors compareImages(const Image& a, const Image& b) {
  ImageErrors e;
  size_t over = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    for (int c = 0; c < 4; ++c) e.mean += std::abs(double(a.pixels[k][c]) - double(b.pixels[k][c]));
    const double pixelMax = pixelError(a.pixels[k], b.pixels[k]);
    if (pixelMax > e.max) {
      e.max = pixelMax;
      e.maxX = int(k % size_t(a.width));
      e.maxY = int(k / size_t(a.width));
    }
    over += pixelMax > 1.0 / 255.0;
  }
  if (!a.pixels.empty()) {
    e.mean /= double(a.pixels.size() * 4);
    e.fractionOver = double(over) / double(a.pixels.size());
  }
  return e;
}

// Where two images differ: per pixel the largest absolute channel
// difference times `scale` (so 1/255 shows as scale/255), in grey, opaque.
inline Image differenceImage(const Image& a, const Image& b, double scale) {
  Image out(a.width, a.height);
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    const float grey = float(std::min(1.0, pixelError(a.pixels[k], b.pixels[k]) * scale));
    out.pixels[k] = {grey, grey, grey, 1.0f};
  }
  return out;
}

}  // namespace cellproj
