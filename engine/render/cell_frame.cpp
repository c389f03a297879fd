#include "engine/render/cell_frame.h"

#include <cmath>

#include "engine/core/timer.h"

namespace cellproj {

static_assert(sizeof(glsl::FrameConstants) == 40, "FrameConstants is 40 bytes in std430");
static_assert(sizeof(glsl::CellRecord) == 48, "CellRecord is 48 bytes in std430");

CellFrameBuilder::CellFrameBuilder(const Mesh& mesh, std::vector<double> scalar)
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
    uint32_t quadBits = 0, diagonalBits = 0;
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
      // Both halves of every quad, in decodeCellFaces' order: the frame
      // decides per view whether the quad takes part whole or split.
      const uint32_t v3 = ids[face.vertices[3]];
      quadBits |= 1u << f;
      if ((mask >> quad) & 1u) {
        diagonalBits |= 1u << f;
        addPlane(v1, v2, v3);
        addPlane(v1, v3, v0);
      } else {
        addPlane(v0, v1, v2);
        addPlane(v0, v2, v3);
      }
      ++quad;
    }
    staticInfo_[cellIndex] = glsl::uvec4(zt.vertexCount, quadBits, diagonalBits, 0u);
    planeOffsets_[cellIndex + 1] = uint32_t(planes_.size());
  }
}

namespace {

// Is the projection of the quad (a, b, c, d) convex? Decided on the quad
// in a canonical vertex order (from its lowest id, towards the lower of
// that vertex's neighbours), so that both cells of the face compute the
// same products and agree.
bool projectedQuadConvex(const std::vector<glsl::vec4>& camera, bool ortho, std::array<uint32_t, 4> ids) {
  int start = 0;
  for (int k = 1; k < 4; ++k)
    if (ids[k] < ids[start]) start = k;
  const bool forward = ids[(start + 1) % 4] < ids[(start + 3) % 4];
  glm::vec2 q[4];
  for (int k = 0; k < 4; ++k) {
    const glsl::vec4& p = camera[ids[forward ? (start + k) % 4 : (start + 4 - k) % 4]];
    q[k] = ortho ? glm::vec2(p.x, p.y) : glm::vec2(p.x / p.z, p.y / p.z);
  }
  int positive = 0, negative = 0;
  for (int k = 0; k < 4; ++k) {
    const glm::vec2 e0 = q[(k + 1) % 4] - q[k], e1 = q[(k + 2) % 4] - q[(k + 1) % 4];
    const float cross = e0.x * e1.y - e0.y * e1.x;
    positive += cross > 0;
    negative += cross < 0;
  }
  return positive == 4 || negative == 4;
}

}  // namespace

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
  splitBits_.resize(cellCount);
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
    // Arrows: the eye outside a (sub)face's plane makes it a front face. A
    // quad takes part whole when its halves agree and its projection is
    // convex, else as its two triangles (DESIGN.md §2 step 4).
    auto front = [&](uint32_t plane) {
      const glm::dvec4& p = planes_[plane];
      const Vec3 normal{p.x, p.y, p.z};
      return camera.ortho ? glm::dot(normal, axes.forward) < 0 : glm::dot(normal, eye) - p.w > 0;
    };
    const glsl::uvec4& info = staticInfo_[cellIndex];
    const ZooType& zt = zoo(cellTypes_[cellIndex]);
    uint32_t bits = 0, bit = 0, splitBits = 0;
    uint32_t plane = planeOffsets_[cellIndex];
    for (int f = 0; f < zt.faceCount; ++f) {
      if (!((info.y >> f) & 1u)) {
        bits |= uint32_t(front(plane++)) << bit++;
        continue;
      }
      const bool first = front(plane), second = front(plane + 1);
      plane += 2;
      const ZooFace& face = zt.faces[f];
      const auto& ids = cellPoints_[cellIndex];
      const bool whole = first == second &&
                         projectedQuadConvex(frame->points, camera.ortho,
                                             {ids[face.vertices[0]], ids[face.vertices[1]], ids[face.vertices[2]],
                                              ids[face.vertices[3]]});
      if (whole) {
        bits |= uint32_t(first) << bit++;
      } else {
        splitBits |= 1u << f;
        bits |= uint32_t(first) << bit++;
        bits |= uint32_t(second) << bit++;
      }
    }
    splitBits_[cellIndex] = splitBits;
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
    record.info.y = splitBits_[cellIndex];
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
  c.ndcPerPixelX = float(2.0 / camera.width);
  c.ndcPerPixelY = float(2.0 / camera.height);
}

}  // namespace cellproj
