// An image as renderers produce it: linear float RGBA, premultiplied,
// A = opacity, row 0 at the top (DESIGN.md §5).
#pragma once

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

}  // namespace cellproj
