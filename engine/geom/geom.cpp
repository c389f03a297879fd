#include "engine/geom/geom.h"

namespace cellproj {
Side sideOfPlane(const Vec3&, const Vec3&, const Vec3&, const Vec3&) { return Side::OnPlane; }
double quadWarp(const Vec3&, const Vec3&, const Vec3&, const Vec3&) { return 0.0; }
GeometryReport checkGeometry(const Mesh&, const FaceTopology&, const CheckOptions&) { return {}; }
}  // namespace cellproj
