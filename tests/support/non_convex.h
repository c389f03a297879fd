// The non-convex test meshes of issue 6 (sorts), with their views: the
// order checker (tests/render/order_test) and the image error per sort
// (tests/render/gpu_frame_test) use the same cases.
#pragma once

#include "engine/io/generators.h"
#include "support/meshes.h"
#include "support/reference_optics.h"

namespace cellproj::testing {

// The non-convex meshes of issue 6, each with a view whose rays cross a gap.
struct NonConvexCase {
  const char* name;
  Mesh mesh;
  Camera camera;
  double orthoHeight = 0;  // also seen orthographically (world units), where > 0
};

inline Mesh boxWithHoles(std::array<int64_t, 3> cells, std::vector<std::array<int64_t, 6>> holes) {
  BoxParams params;
  params.cells = cells;
  params.size = {double(cells[0]), double(cells[1]), double(cells[2])};
  params.holes = std::move(holes);
  return makeBox(params).mesh;
}

inline Camera perspective(Vec3 eye, Vec3 lookAt, double fov = 40) {
  Camera camera = obliqueBoxCamera(80, 60);
  camera.eye = eye;
  camera.lookAt = lookAt;
  camera.fovYDeg = fov;
  return camera;
}

inline std::vector<NonConvexCase> nonConvexCases() {
  std::vector<NonConvexCase> cases;
  // A 4^3 box without its 2^3 middle: rays cross the front wall, the
  // cavity and the back wall.
  cases.push_back({"cavity", boxWithHoles({4, 4, 4}, {{1, 1, 1, 3, 3, 3}}), perspective({9, -6, 7}, {2, 2, 2}), 8});
  // A U: two arms on a base, seen from the side so that one arm hides
  // part of the other.
  cases.push_back({"u-shape", boxWithHoles({5, 2, 4}, {{1, 0, 1, 4, 2, 4}}), perspective({-4, -5, 6}, {3, 1, 1.5}), 8});
  BoxParams params;
  params.cells = {2, 2, 2};
  {
    Camera camera = perspective({0.9, -3.5, 1.4}, {0.6, 1.4, 0.5});
    cases.push_back({"two blocks", twoDisjointBoxes(params, Vec3(0.3, 1.6, 0.0)), camera, 4});
  }
  // A long slab falling away from the eye over a small block below its
  // near end: the slab's centroid is farther than the block's, but the
  // block lies behind it. Centroid order and MPVONC's centroid-ordered visits draw the block
  // last; only an edge across the gap orders them.
  {
    BoxParams slabParams;
    slabParams.size = {6.0, 2.0, 0.3};
    Mesh slab = makeBox(slabParams).mesh;
    for (Vec3& p : slab.points) p.z -= p.x;  // falls 6 over its length
    BoxParams blockParams;
    blockParams.size = {0.8, 0.8, 0.8};
    const Mesh block = makeBox(blockParams).mesh;
    cases.push_back({"slab over a block", joinMeshes(slab, block, Vec3(0.6, 0.6, -2.5)),
                     perspective({1.0, 1.0, 9.0}, {2.0, 1.0, 0.0}, 60), 10});
  }
  // The eye inside the convex hull: a comb of three teeth, the eye in the
  // first notch looking through the middle tooth across the second notch.
  cases.push_back({"comb, eye in the hull", boxWithHoles({7, 2, 4}, {{1, 0, 1, 3, 2, 4}, {4, 0, 1, 6, 2, 4}}),
                   perspective({1.5, 1.0, 3.2}, {6.5, 1.2, 1.2}, 70)});
  // The twisted shell seen through its concave side. (A coarser 10 x 4 x 2
  // shell's tetrahedra hold visibility cycles in the orthographic view:
  // MPVO broke 18, SXMPVO 40; no order is exact there.)
  {
    TwistedShellParams shell;
    shell.cells = {20, 6, 2};
    Camera camera = perspective({-3.2, -2.6, 0.5}, {1.0, 0.6, 0.5}, 50);
    cases.push_back({"shell, concave side", makeTwistedShell(shell).mesh, camera, 5});
  }
  return cases;
}

}  // namespace cellproj::testing
