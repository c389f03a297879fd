#include "engine/sort/sxmpvo.h"

#include <algorithm>
#include <cmath>

namespace cellproj {

namespace {

// Snapped coordinates stay within 2^21 pixels of the origin, so that edge
// functions (differences up to 2^30 sub-pixel units, products up to 2^60)
// fit int64. A face reaching farther (a point almost in the eye plane) is
// left out.
constexpr float kGuardPixels = float(1 << 21);

struct Edge {
  int64_t dx, dy, ax, ay;
  int64_t bias;  // 0 on a top-left edge (its points belong to the triangle), -1 otherwise
  int64_t at(int64_t px, int64_t py) const { return dx * (py - ay) - dy * (px - ax); }
};

Edge makeEdge(int64_t ax, int64_t ay, int64_t bx, int64_t by) {
  Edge e{bx - ax, by - ay, ax, ay, 0};
  // Framebuffer y grows downwards; with the interior on the positive side,
  // a left edge runs upwards and a top edge (horizontal) runs to +x.
  const bool topLeft = e.dy < 0 || (e.dy == 0 && e.dx > 0);
  e.bias = topLeft ? 0 : -1;
  return e;
}

}  // namespace

GapStats GapEdgeBuilder::build(std::span<const glm::vec4> points, std::span<const ExteriorFace> faces,
                               const GapSampling& s, std::vector<uint64_t>* gaps) {
  GapStats stats;
  gaps->clear();
  fragments_.clear();
  const int64_t scale = int64_t(1) << s.subPixelBits;
  const int64_t halfPixel = scale / 2;
  const float fw = float(s.width), fh = float(s.height);
  for (uint32_t fi = 0; fi < faces.size(); ++fi) {
    int64_t X[3], Y[3];
    double z[3];
    bool keep = true;
    for (int k = 0; k < 3 && keep; ++k) {
      const glm::vec4& p = points[faces[fi].points[k]];
      if (!(p.z > s.nearZ)) keep = false;
      // cell_projection.h projectToNdc, then the viewport (negative
      // height: ndc y = +1 is row 0), in float as the shaders and the
      // device compute them.
      const float nx = s.ortho ? p.x / s.halfX : p.x / (p.z * s.tanHalfX);
      const float ny = s.ortho ? p.y / s.halfY : p.y / (p.z * s.tanHalfY);
      const float xf = fw * 0.5f * nx + fw * 0.5f, yf = -fh * 0.5f * ny + fh * 0.5f;
      if (!(std::fabs(xf) < kGuardPixels && std::fabs(yf) < kGuardPixels)) keep = false;
      if (!keep) break;
      X[k] = std::llround(double(xf) * double(scale));
      Y[k] = std::llround(double(yf) * double(scale));
      z[k] = double(p.z);
    }
    if (!keep) continue;
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (area == 0) continue;
    if (area < 0) {
      std::swap(X[1], X[2]);
      std::swap(Y[1], Y[2]);
      std::swap(z[1], z[2]);
      area = -area;
    }
    const int64_t minX = std::min({X[0], X[1], X[2]}), maxX = std::max({X[0], X[1], X[2]});
    const int64_t minY = std::min({Y[0], Y[1], Y[2]}), maxY = std::max({Y[0], Y[1], Y[2]});
    // Pixel centres (x + 1/2, y + 1/2) inside the bounding box and the image.
    auto firstCentre = [&](int64_t low) {
      const int64_t n = low - halfPixel;
      return n >= 0 ? (n + scale - 1) / scale : -((-n) / scale);
    };
    auto lastCentre = [&](int64_t high) {
      const int64_t n = high - halfPixel;
      return n >= 0 ? n / scale : -((-n + scale - 1) / scale);
    };
    const int64_t x0 = std::max<int64_t>(0, firstCentre(minX)), x1 = std::min<int64_t>(s.width - 1, lastCentre(maxX));
    const int64_t y0 = std::max<int64_t>(0, firstCentre(minY)), y1 = std::min<int64_t>(s.height - 1, lastCentre(maxY));
    if (x0 > x1 || y0 > y1) continue;
    // e[k] is the edge opposite vertex k: its value over the area is
    // vertex k's barycentric weight.
    const Edge e[3] = {makeEdge(X[1], Y[1], X[2], Y[2]), makeEdge(X[2], Y[2], X[0], Y[0]),
                       makeEdge(X[0], Y[0], X[1], Y[1])};
    const double inverseArea = 1.0 / double(area);
    const double w[3] = {s.ortho ? z[0] : 1.0 / z[0], s.ortho ? z[1] : 1.0 / z[1], s.ortho ? z[2] : 1.0 / z[2]};
    for (int64_t y = y0; y <= y1; ++y) {
      const int64_t py = y * scale + halfPixel, px0 = x0 * scale + halfPixel;
      int64_t v[3] = {e[0].at(px0, py), e[1].at(px0, py), e[2].at(px0, py)};
      for (int64_t x = x0; x <= x1; ++x) {
        if (v[0] + e[0].bias >= 0 && v[1] + e[1].bias >= 0 && v[2] + e[2].bias >= 0) {
          // Perspective: 1/z is affine in screen space; orthographic: z.
          const double interpolated = (double(v[0]) * w[0] + double(v[1]) * w[1] + double(v[2]) * w[2]) * inverseArea;
          const double depth = s.ortho ? interpolated : 1.0 / interpolated;
          fragments_.push_back({uint32_t(y * s.width + x), float(depth), fi});
        }
        for (int k = 0; k < 3; ++k) v[k] -= e[k].dy * scale;
      }
    }
  }
  stats.fragments = fragments_.size();

  // Per pixel, by a counting sort; then each pixel's list by depth.
  const size_t pixels = size_t(s.width) * size_t(s.height);
  pixelStart_.assign(pixels + 1, 0);
  for (const Fragment& f : fragments_) ++pixelStart_[f.pixel + 1];
  for (size_t p = 0; p < pixels; ++p) pixelStart_[p + 1] += pixelStart_[p];
  sorted_.resize(fragments_.size());
  for (const Fragment& f : fragments_) sorted_[pixelStart_[f.pixel]++] = f;
  // pixelStart_[p] is now the end of pixel p's list, the start of p + 1's.
  uint32_t begin = 0;
  uint64_t last = UINT64_MAX;
  for (size_t p = 0; p < pixels; ++p) {
    const uint32_t end = pixelStart_[p];
    if (end - begin >= 2) {
      // Nearest first; at equal depth an entering face first, so that a
      // silhouette (a ray entering and leaving at the same point) is no gap.
      auto before = [&](const Fragment& a, const Fragment& b) {
        if (a.depth != b.depth) return a.depth < b.depth;
        return faces[a.face].entering > faces[b.face].entering;
      };
      for (uint32_t i = begin + 1; i < end; ++i) {
        const Fragment f = sorted_[i];
        uint32_t j = i;
        for (; j > begin && before(f, sorted_[j - 1]); --j) sorted_[j] = sorted_[j - 1];
        sorted_[j] = f;
      }
      for (uint32_t i = begin; i + 1 < end; ++i) {
        const ExteriorFace &leave = faces[sorted_[i].face], &enter = faces[sorted_[i + 1].face];
        if (leave.entering || !enter.entering || leave.node == enter.node) continue;
        const uint64_t edge = uint64_t(enter.node) << 32 | leave.node;
        if (edge != last) gaps->push_back(edge);
        last = edge;
      }
    }
    begin = end;
  }
  std::sort(gaps->begin(), gaps->end());
  gaps->erase(std::unique(gaps->begin(), gaps->end()), gaps->end());
  stats.gapEdges = gaps->size();
  return stats;
}

}  // namespace cellproj
