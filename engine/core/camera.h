// The camera convention every renderer and test shares (DESIGN.md §5):
// forward = normalize(look_at - eye), right = normalize(cross(forward, up)),
// true_up = cross(right, forward). Image row 0 is the top; pixel (x, y)
// samples u = 2 (x + 0.5) / width - 1, v = 1 - 2 (y + 0.5) / height.
// Perspective rays start at the eye with direction
// forward + u tan(fov_y/2) (width/height) right + v tan(fov_y/2) true_up,
// normalised (so ray parameters are world lengths); orthographic rays start
// at eye + u (ortho_height/2)(width/height) right + v (ortho_height/2) true_up
// and run along forward.
#pragma once

#include <algorithm>
#include <cmath>

#include "engine/core/math.h"

namespace cellproj {

struct Camera {
  Vec3 eye{4.0, -6.0, 3.0};
  Vec3 lookAt{0.0};
  Vec3 up{0.0, 0.0, 1.0};
  bool ortho = false;
  double fovYDeg = 30.0;     // full vertical angle, perspective
  double orthoHeight = 2.0;  // world units, ortho
  int width = 641, height = 465;
  // Depth (world units along forward) where rays start, for both truths
  // and the GPU path, which clips cells there (DESIGN.md §5 camera.near).
  double nearDepth = 1e-3;
};

struct Ray {
  Vec3 origin;
  Vec3 direction;  // unit length
  double tMin = 0;  // where the ray starts: the near plane (camera.near)
};

struct CameraFrame {
  Vec3 forward, right, trueUp;
};

inline CameraFrame cameraFrame(const Camera& camera) {
  CameraFrame frame;
  frame.forward = glm::normalize(camera.lookAt - camera.eye);
  frame.right = glm::normalize(glm::cross(frame.forward, camera.up));
  frame.trueUp = glm::cross(frame.right, frame.forward);
  return frame;
}

// The camera moved on a sphere about look_at: azimuthDeg about the up axis
// (positive: counter-clockwise seen from above), then elevationDeg towards
// up about the camera's right axis, stopping 1 degree short of the up axis
// either way so the view never turns over. Distance, up and the rest stay.
inline Camera orbitCamera(const Camera& camera, double azimuthDeg, double elevationDeg = 0.0) {
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  // Rodrigues' rotation of v about the unit axis.
  auto rotate = [](const Vec3& v, const Vec3& axis, double angle) {
    return v * std::cos(angle) + glm::cross(axis, v) * std::sin(angle) + axis * glm::dot(axis, v) * (1 - std::cos(angle));
  };
  const Vec3 up = glm::normalize(camera.up);
  Vec3 offset = rotate(camera.eye - camera.lookAt, up, azimuthDeg * kDegree);
  if (elevationDeg != 0.0) {
    const double distance = glm::length(offset);
    const double polar = std::acos(std::clamp(glm::dot(offset, up) / distance, -1.0, 1.0));  // from up
    const double target = std::clamp(polar - elevationDeg * kDegree, kDegree, 179.0 * kDegree);
    // About up x offset a positive angle moves the eye away from up.
    const Vec3 axis = glm::cross(up, offset);
    if (glm::length(axis) > 0) offset = rotate(offset, glm::normalize(axis), target - polar);
  }
  Camera moved = camera;
  moved.eye = camera.lookAt + offset;
  return moved;
}

// The ray of pixel (x, y); x, y may be fractional (x + 0.5 is the centre).
inline Ray cameraRay(const Camera& camera, const CameraFrame& frame, double pixelX, double pixelY) {
  const double u = 2.0 * pixelX / camera.width - 1.0;
  const double v = 1.0 - 2.0 * pixelY / camera.height;
  const double aspect = double(camera.width) / double(camera.height);
  if (camera.ortho) {
    const double half = camera.orthoHeight / 2.0;
    return {camera.eye + u * half * aspect * frame.right + v * half * frame.trueUp, frame.forward, camera.nearDepth};
  }
  const double tanHalf = std::tan(camera.fovYDeg * 3.14159265358979323846 / 360.0);
  const Vec3 direction = glm::normalize(frame.forward + u * tanHalf * aspect * frame.right + v * tanHalf * frame.trueUp);
  // The near plane is at depth nearDepth: t = depth / cos(angle to forward).
  return {camera.eye, direction, camera.nearDepth / glm::dot(direction, frame.forward)};
}

}  // namespace cellproj
