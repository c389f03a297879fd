#include "engine/render/cell_frame.h"

#include <cmath>

#include "engine/core/timer.h"
#include "engine/geom/geom.h"

namespace cellproj {

static_assert(sizeof(glsl::FrameConstants) == 32, "FrameConstants is 32 bytes in std430");
static_assert(sizeof(glsl::CellRecord) == 48, "CellRecord is 48 bytes in std430");

CellFrameBuilder::CellFrameBuilder(const Mesh& mesh, std::vector<double> scalar, double planarTolerance)
    : points_(mesh.points), scalar_(std::move(scalar)), cellTypes_(mesh.cellTypes) {
  const size_t cellCount = mesh.cellCount();
  cellPoints_.resize(cellCount);
  staticInfo_.resize(cellCount);
  planeOffsets_.resize(cellCount + 1);
  planeOffsets_[0] = 0;
  for (size_t cellIndex = 0; cellIndex < cellCount; ++cellIndex) {
    const CellType type = mesh.cellTypes[cellIndex];
    const ZooType& zt = zoo(type);
    auto ids = mesh.cellVertices(cellIndex);
    std::array<uint32_t, 8> local{};
    for (int k = 0; k < zt.vertexCount; ++k) local[k] = ids[k];
    cellPoints_[cellIndex] = local;
    const uint32_t mask = diagonalMask(type, ids);
    uint32_t splitBits = 0, diagonalBits = 0;
    int quad = 0;
    auto addPlane = [&](uint32_t a, uint32_t b, uint32_t c) {
      const Vec3 pa = points_[a], pb = points_[b], pc = points_[c];
      const Vec3 n = glm::cross(pb - pa, pc - pa);
      planes_.push_back({n.x, n.y, n.z, glm::dot(n, pa)});
    };
    for (int f = 0; f < zt.faceCount; ++f) {
      const ZooFace& face = zt.faces[f];
      const uint32_t v0 = ids[face.vertices[0]], v1 = ids[face.vertices[1]], v2 = ids[face.vertices[2]];
      if (face.vertexCount == 3) {
        addPlane(v0, v1, v2);
        continue;
      }
      const uint32_t v3 = ids[face.vertices[3]];
      const bool oneThree = (mask >> quad) & 1u;
      ++quad;
      if (quadWarp(points_[v0], points_[v1], points_[v2], points_[v3]) <= planarTolerance) {
        addPlane(v0, v1, v2);
        continue;
      }
      splitBits |= 1u << f;
      ++splitQuads_;
      if (oneThree) {
        diagonalBits |= 1u << f;
        addPlane(v1, v2, v3);
        addPlane(v1, v3, v0);
      } else {
        addPlane(v0, v1, v2);
        addPlane(v0, v2, v3);
      }
    }
    staticInfo_[cellIndex] = glsl::uvec4(zt.vertexCount, splitBits, diagonalBits, 0u);
    planeOffsets_[cellIndex + 1] = uint32_t(planes_.size());
  }
}

void CellFrameBuilder::build(const Camera& camera, int colorMethod, CellFrame* frame) {
  Timer timer;
  const CameraFrame axes = cameraFrame(camera);
  const Vec3 eye = camera.eye;
  frame->points.resize(points_.size());
  for (size_t pointIndex = 0; pointIndex < points_.size(); ++pointIndex) {
    const Vec3 d = points_[pointIndex] - eye;
    frame->points[pointIndex] = glsl::vec4(float(glm::dot(d, axes.right)), float(glm::dot(d, axes.trueUp)),
                                           float(glm::dot(d, axes.forward)), float(scalar_[pointIndex]));
  }
  // Near plane: 1e-3 world units in front of the eye (perspective); the
  // eye plane itself in orthographic, where rays start there.
  const float nearZ = camera.ortho ? 0.0f : 1e-3f;
  const size_t cellCount = cellTypes_.size();
  depths_.resize(cellCount);
  frontBits_.resize(cellCount);
  frame->skippedNearPlane = 0;
  for (size_t cellIndex = 0; cellIndex < cellCount; ++cellIndex) {
    const int n = int(staticInfo_[cellIndex].x);
    bool behind = false;
    glsl::vec3 centroid(0.0f);
    for (int k = 0; k < n; ++k) {
      const glsl::vec4& p = frame->points[cellPoints_[cellIndex][k]];
      behind |= !(p.z > nearZ);
      centroid += glsl::vec3(p);
    }
    centroid /= float(n);
    if (behind) {
      depths_[cellIndex] = std::nanf("");  // sorts last; not drawn
      ++frame->skippedNearPlane;
      continue;
    }
    // Perspective: distance to the eye (squared: the same order);
    // orthographic: depth along the view axis.
    depths_[cellIndex] = camera.ortho ? centroid.z : glm::dot(centroid, centroid);
    uint32_t bits = 0;
    for (uint32_t plane = planeOffsets_[cellIndex], bit = 0; plane < planeOffsets_[cellIndex + 1]; ++plane, ++bit) {
      const glm::dvec4& p = planes_[plane];
      const Vec3 normal{p.x, p.y, p.z};
      const bool front = camera.ortho ? glm::dot(normal, axes.forward) < 0 : glm::dot(normal, eye) - p.w > 0;
      bits |= uint32_t(front) << bit;
    }
    frontBits_[cellIndex] = bits;
  }
  frame->viewMs = timer.elapsedMs();
  timer.restart();
  sorter_.sortBackToFront(depths_, &order_);
  const size_t drawn = cellCount - frame->skippedNearPlane;
  frame->cells.resize(drawn);
  for (size_t k = 0; k < drawn; ++k) {
    const uint32_t cellIndex = order_[k];
    const auto& ids = cellPoints_[cellIndex];
    glsl::CellRecord& record = frame->cells[k];
    record.pointsLow = glsl::uvec4(ids[0], ids[1], ids[2], ids[3]);
    record.pointsHigh = glsl::uvec4(ids[4], ids[5], ids[6], ids[7]);
    record.info = staticInfo_[cellIndex];
    record.info.w = frontBits_[cellIndex];
  }
  frame->sortMs = timer.elapsedMs();
  const double aspect = double(camera.width) / double(camera.height);
  const double tanHalf = std::tan(camera.fovYDeg * 3.14159265358979323846 / 360.0);
  glsl::FrameConstants& c = frame->constants;
  c.tanHalfX = float(tanHalf * aspect);
  c.tanHalfY = float(tanHalf);
  c.halfX = float(camera.orthoHeight / 2 * aspect);
  c.halfY = float(camera.orthoHeight / 2);
  c.ortho = camera.ortho ? 1 : 0;
  c.colorMethod = colorMethod;
  c.cellCount = uint32_t(drawn);
  c.pass = 0;
}

}  // namespace cellproj
