#include "engine/render/cpu_twin.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "cell_overlay.h"
#include "cell_walk.h"
#include "walk_gather.h"
#include "zoo_faces.h"

namespace cellproj {

namespace g = cellproj::glsl;

namespace {

// r: the record's index (a whole cell's triangles carry it, cell_walk.h).
g::CellProjection projectRecord(const CellFrame& frame, uint32_t r) {
  const g::CellRecord& record = frame.records[r];
  g::CellGeometry geometry{};
  const uint32_t ids[8] = {record.pointsLow.x,  record.pointsLow.y,  record.pointsLow.z,  record.pointsLow.w,
                           record.pointsHigh.x, record.pointsHigh.y, record.pointsHigh.z, record.pointsHigh.w};
  for (uint32_t k = 0; k < record.info.x; ++k) {
    const g::vec4& p = frame.points[ids[k]];
    geometry.points[k] = g::vec3(p);
    geometry.scalars[k] = p.w;
  }
  const g::ProjectionParams params = g::frameProjection(frame.constants);
  if (g::colorPerPixel(frame.constants.colorMethod))
    return g::projectFrontFacesOnCpu(params, geometry, g::decodeCellFaces(record.info), r);
  if (record.info.x == 4u) return g::projectTetraOnCpu(params, geometry, record.info.w, r);
  // The GPU's classes (cell_frame.h ProjectClass).
  const int corner = g::hexTripodCorner(record.info);
  if (corner >= 0) return g::projectHexTripodOnCpu(params, geometry, g::decodeCellFaces(record.info), corner, r);
  const g::ivec2 lone = g::hexLoneFace(record.info);
  if (lone.x >= 0) return g::projectHexLoneFaceOnCpu(params, geometry, record.info, lone, r);
  return g::projectCellOnCpu(params, geometry, g::decodeCellFaces(record.info), r);
}

}  // namespace

std::vector<uint32_t> countTrianglesOnCpu(const CellFrame& frame) {
  std::vector<uint32_t> counts;
  counts.reserve(frame.drawn.size());
  for (uint32_t r : frame.drawn)
    counts.push_back(uint32_t(std::min(projectRecord(frame, r).triangleCount, g::kMaxCellTriangles)));
  return counts;
}

std::vector<g::RasterVertex> projectFrameOnCpu(const CellFrame& frame, const g::TransferTable& table,
                                               std::vector<g::uvec2>* records) {
  const g::ProjectionParams params = g::frameProjection(frame.constants);
  std::vector<g::RasterVertex> out;
  if (records) records->clear();
  for (uint32_t k = 0; k < uint32_t(frame.drawn.size()); ++k) {
    const g::CellProjection projected = projectRecord(frame, frame.drawn[k]);
    const int triangles = std::min(projected.triangleCount, g::kMaxCellTriangles);
    if (records) records->insert(records->end(), projected.records.begin(), projected.records.begin() + triangles);
    for (int t = 0; t < 3 * triangles; ++t) {
      g::ProjectedVertex v = projected.vertices[t];
      if (g::colorPerPixel(frame.constants.colorMethod)) {
        v.color = g::perPixelVertexColor(projected.records[size_t(t / 3)].x, projected.records[size_t(t / 3)].y, k);
      } else {
        const g::PixelSegment segment = g::pixelSegment(params, v.surfaces, g::vec2(v.position));
        v.color = g::vertexColor(table, frame.constants.colorMethod, segment.sFront, segment.sBack, segment.thickness);
      }
      out.push_back(g::rasterVertex(v));
    }
  }
  return out;
}

Image rasterizeOnCpu(const CellFrame& frame, const std::vector<g::RasterVertex>& vertices,
                     const g::TransferTable& table, int width, int height, const std::vector<g::uvec2>& records,
                     const PreintegrationTwin* preintegration) {
  const g::FrameConstants& constants = frame.constants;
  const g::ProjectionParams params = g::frameProjection(constants);
  const g::TransferScope scope(table);
  const std::vector<uint32_t> splitWords = splitTableWords();
  const g::CellWalkSource walk{frame.points, frame.records, splitWords};
  const g::CellWalkScope walkScope(walk);
  CELLPROJ_CHECK(preintegration || constants.colorMethod != g::kColorPreintegrated,
                 "the preintegrated twin needs its table");
  const bool perPixel = g::colorPerPixel(constants.colorMethod);
  CELLPROJ_CHECK(!perPixel || records.size() * 3 >= vertices.size(),
                 "the per-pixel twin needs every triangle's record");
  // Only the preintegrated method reads the table (its scope may stay empty).
  const std::vector<g::vec4> none;
  const g::PreintegrationScope tableScope(preintegration ? preintegration->entries : none);
  const g::PreintegrationAxes axes = preintegration ? preintegration->axes : g::preintegrationAxes(0.0f, 1.0f, 1.0f);
  const bool tetraOnly = frame.otherCells == 0;  // as GpuRenderer's pipeline choice
  Image image(width, height);
  // Pixel coordinates with y down (row 0 at the top), as the framebuffer.
  auto toPixel = [&](const g::vec4& geometry) {
    const g::vec2 ndc(geometry);
    return glm::dvec2((ndc.x + 1.0) * 0.5 * width, (1.0 - ndc.y) * 0.5 * height);
  };
  for (size_t t = 0; t + 2 < vertices.size(); t += 3) {
    const glm::dvec2 p0 = toPixel(vertices[t].geometry), p1 = toPixel(vertices[t + 1].geometry),
                     p2 = toPixel(vertices[t + 2].geometry);
    const double area = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
    if (area == 0.0) continue;
    const int x0 = std::max(0, int(std::floor(std::min({p0.x, p1.x, p2.x}))));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({p0.x, p1.x, p2.x}))));
    const int y0 = std::max(0, int(std::floor(std::min({p0.y, p1.y, p2.y}))));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({p0.y, p1.y, p2.y}))));
    // Edge function of a->b at c, oriented so that inside is positive; the
    // top-left rule keeps a pixel centre on a shared edge in exactly one
    // of the two triangles.
    const double sign = area > 0 ? 1.0 : -1.0;
    auto edge = [&](const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
      return sign * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    };
    auto owns = [&](const glm::dvec2& a, const glm::dvec2& b, double value) {
      if (value != 0.0) return value > 0.0;
      const glm::dvec2 d = (b - a) * sign;
      return (d.y == 0.0 && d.x > 0.0) || d.y < 0.0;  // top or left edge (y down)
    };
    // What walk.vert gathers for the triangle's vertices.
    const g::WalkInputs walkInputs =
        perPixel ? g::walkInputs(params, tetraOnly, records[t / 3].x, records[t / 3].y) : g::noWalkInputs();
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        const double w0 = edge(p1, p2, c), w1 = edge(p2, p0, c), w2 = edge(p0, p1, c);
        if (!owns(p1, p2, w0) || !owns(p2, p0, w1) || !owns(p0, p1, w2)) continue;
        const double sum = w0 + w1 + w2;
        const float b0 = float(w0 / sum), b1 = float(w1 / sum), b2 = float(w2 / sum);
        const g::vec4 geometry = b0 * vertices[t].geometry + b1 * vertices[t + 1].geometry + b2 * vertices[t + 2].geometry;
        // The per-pixel methods' colour is bits, not a colour (perPixelVertexColor).
        const g::vec4 color = perPixel ? g::vec4(0.0f)
                                       : b0 * vertices[t].color + b1 * vertices[t + 1].color + b2 * vertices[t + 2].color;
        const g::vec2 ndc(float(2.0 * c.x / width - 1.0), float(1.0 - 2.0 * c.y / height));
        const g::vec4 src = g::fragmentColor(constants.colorMethod, tetraOnly, params, g::vec2(geometry.z, geometry.w),
                                             color, ndc, walkInputs, axes);
        glm::vec4& dst = image.at(x, y);
        dst = src + (1.0f - src.a) * dst;
      }
  }
  return image;
}

}  // namespace cellproj
