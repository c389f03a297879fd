// A bounding-volume hierarchy over boxes, queried with whole lines: both
// truths of the reference find a ray's entries and re-entries (on either
// side of the eye) through it. Median splits along the longest axis of the
// centres, leaves of at most 4 items; built once per mesh.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/core/math.h"

namespace cellproj {

struct Box {
  Vec3 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
  void grow(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
};

// Does the whole line o + t d (any t) meet the box? inverseDirection = 1/d
// per component (infinite where d is 0).
inline bool lineHitsBox(const Box& box, const Vec3& origin, const Vec3& inverseDirection) {
  double tNear = -std::numeric_limits<double>::infinity(), tFar = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    double t0 = (box.lo[axis] - origin[axis]) * inverseDirection[axis];
    double t1 = (box.hi[axis] - origin[axis]) * inverseDirection[axis];
    if (std::isnan(t0) || std::isnan(t1)) {
      // Direction component 0 and the origin on a slab plane: inside iff within.
      if (origin[axis] < box.lo[axis] || origin[axis] > box.hi[axis]) return false;
      continue;
    }
    if (t0 > t1) std::swap(t0, t1);
    tNear = std::max(tNear, t0);
    tFar = std::min(tFar, t1);
  }
  return tNear <= tFar;
}

class LineBvh {
 public:
  // Items are the indices of `boxes`.
  void build(const std::vector<Box>& boxes) {
    const size_t n = boxes.size();
    std::vector<Vec3> centres(n);
    for (size_t k = 0; k < n; ++k) centres[k] = (boxes[k].lo + boxes[k].hi) * 0.5;
    order_.resize(n);
    for (size_t k = 0; k < n; ++k) order_[k] = uint32_t(k);
    nodes_.clear();
    if (n == 0) return;
    nodes_.reserve(2 * n + 1);
    struct Task {
      uint32_t node, begin, end;
    };
    std::vector<Task> stack;
    nodes_.push_back({});
    stack.push_back({0, 0, uint32_t(n)});
    while (!stack.empty()) {
      const Task task = stack.back();
      stack.pop_back();
      Box box, centreBox;
      for (uint32_t k = task.begin; k < task.end; ++k) {
        box.grow(boxes[order_[k]]);
        centreBox.grow(centres[order_[k]]);
      }
      nodes_[task.node].box = box;
      if (task.end - task.begin <= 4) {
        nodes_[task.node].first = task.begin;
        nodes_[task.node].count = task.end - task.begin;
        continue;
      }
      const Vec3 extent = centreBox.hi - centreBox.lo;
      const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
      const uint32_t mid = (task.begin + task.end) / 2;
      std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end,
                       [&](uint32_t a, uint32_t b) { return centres[a][axis] < centres[b][axis]; });
      // Children are stored next to each other: left, then right.
      const uint32_t left = uint32_t(nodes_.size());
      nodes_.push_back({});
      nodes_.push_back({});
      nodes_[task.node].first = left + 1;
      nodes_[task.node].count = 0;
      stack.push_back({left + 1, mid, task.end});
      stack.push_back({left, task.begin, mid});
    }
  }

  // Calls visit(item) for every item in a leaf whose box the line meets
  // (a superset of the items the line meets; no order).
  template <typename Visit>
  void visitLine(const Vec3& origin, const Vec3& direction, Visit&& visit) const {
    if (nodes_.empty()) return;
    const Vec3 inverse{1.0 / direction.x, 1.0 / direction.y, 1.0 / direction.z};
    // Median splits of at most 2^32 items are at most 32 deep: two entries a level.
    uint32_t stack[80];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (!lineHitsBox(node.box, origin, inverse)) continue;
      if (node.count == 0) {
        stack[top++] = node.first;      // right
        stack[top++] = node.first - 1;  // left
        continue;
      }
      for (uint32_t k = node.first; k < node.first + node.count; ++k) visit(order_[k]);
    }
  }

 private:
  struct Node {
    Box box;
    uint32_t first = 0;  // leaf: first item in order_; inner: right child (the left child is right - 1)
    uint32_t count = 0;  // 0 for inner nodes
  };
  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;
};

}  // namespace cellproj
