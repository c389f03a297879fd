// orbitCamera: the bench's orbit and the window's mouse.
#include <gtest/gtest.h>

#include "engine/core/camera.h"

namespace cellproj {
namespace {

double polarDeg(const Camera& c) {
  const Vec3 offset = glm::normalize(c.eye - c.lookAt);
  return std::acos(glm::dot(offset, glm::normalize(c.up))) * 180.0 / 3.14159265358979323846;
}

TEST(OrbitCamera, AzimuthTurnsAboutUpKeepingDistanceAndHeight) {
  Camera camera;
  camera.eye = {3.0, 0.0, 1.0};
  camera.lookAt = {0.0, 0.0, 0.0};
  const Camera moved = orbitCamera(camera, 90.0);
  // Counter-clockwise seen from above (+z): +x goes to +y.
  EXPECT_NEAR(moved.eye.x, 0.0, 1e-12);
  EXPECT_NEAR(moved.eye.y, 3.0, 1e-12);
  EXPECT_NEAR(moved.eye.z, 1.0, 1e-12);
}

TEST(OrbitCamera, ElevationRaisesTheEyeAndStopsShortOfUp) {
  Camera camera;
  camera.eye = {3.0, 0.0, 0.0};
  camera.lookAt = {0.0, 0.0, 0.0};
  const Camera up30 = orbitCamera(camera, 0.0, 30.0);
  EXPECT_NEAR(polarDeg(up30), 60.0, 1e-9);
  EXPECT_GT(up30.eye.z, 0.0);
  EXPECT_NEAR(glm::length(up30.eye - up30.lookAt), 3.0, 1e-12);
  EXPECT_NEAR(polarDeg(orbitCamera(camera, 0.0, 200.0)), 1.0, 1e-9);
  EXPECT_NEAR(polarDeg(orbitCamera(camera, 0.0, -200.0)), 179.0, 1e-9);
}

}  // namespace
}  // namespace cellproj
