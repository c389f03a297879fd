// Helpers of the tests that hold renderers against the CPU reference:
// closed-form segment optics, cameras, the reference image of a mesh, and
// image differences.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/image.h"
#include "engine/optics/transfer_function.h"
#include "engine/reference/reference.h"
#include "engine/reference/scene_reference.h"

namespace cellproj::testing {

// Constant colour (1, 1, 1) and constant extinction tau: a segment of length
// l has alpha = 1 - exp(-tau l) and premultiplied colour alpha.
inline SegmentIntegral constantOptics(double tau) {
  return [tau](double, double, double length) {
    const double alpha = -std::expm1(-tau * length);
    return SegmentColor{alpha, alpha, alpha, alpha};
  };
}

// Colour = scalar (red only), constant tau, exact for a linear scalar
// s(t) = s0 + k t: red = s0 (1 - e^{-tau l}) + k (1 - e^{-tau l} (1 + tau l)) / tau.
inline SegmentIntegral linearColorOptics(double tau) {
  return [tau](double sFront, double sBack, double length) {
    const double k = length > 0 ? (sBack - sFront) / length : 0.0;
    const double e = std::exp(-tau * length);
    const double red = sFront * (1 - e) + k * (1 - e * (1 + tau * length)) / tau;
    return SegmentColor{red, 0.0, 0.0, 1 - e};
  };
}

// The oblique perspective view of the unit box the frame tests share.
inline Camera obliqueBoxCamera(int width, int height) {
  Camera camera;
  camera.eye = {2.6, -1.9, 2.2};
  camera.lookAt = {0.5, 0.5, 0.5};
  camera.fovYDeg = 40;
  camera.width = width;
  camera.height = height;
  return camera;
}

// The eye inside a cell of the unit box (4^3 cells), looking across it;
// the near plane at 0.02 cuts the cells around the eye.
inline Camera eyeInsideBoxCamera(int width, int height) {
  Camera camera = obliqueBoxCamera(width, height);
  camera.eye = {0.3, 0.4, 0.45};
  camera.lookAt = {1.0, 1.0, 0.6};
  camera.nearDepth = 0.02;
  return camera;
}

// A 160 x 120 view of meshes.h's smallTwistedShell() from outside.
inline Camera smallShellCamera() {
  Camera camera = obliqueBoxCamera(160, 120);
  camera.eye = {5.0, -4.0, 3.0};
  camera.lookAt = {0.0, 0.0, 1.5};
  return camera;
}

inline Camera orthoCamera(Vec3 eye, Vec3 lookAt, Vec3 up, double height, int pixels) {
  Camera camera;
  camera.eye = eye;
  camera.lookAt = lookAt;
  camera.up = up;
  camera.ortho = true;
  camera.orthoHeight = height;
  camera.width = camera.height = pixels;
  return camera;
}

// The `linear` reference of a mesh through a transfer function given as
// [s, r, g, b, tau] rows.
inline Image linearReferenceImage(const Mesh& mesh, const std::vector<double>& scalar, const Camera& camera,
                                  const std::vector<std::array<double, 5>>& rows) {
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  return LinearReference(mesh, scalar).render(camera, transferIntegral(transfer), {}, nullptr);
}

using cellproj::compareImages;
using cellproj::ImageErrors;

}  // namespace cellproj::testing
