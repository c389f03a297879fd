// Procedural meshes selected by `generator` in a scene's [mesh] section.
// All go through MeshAssembler like a file, with one point field "s".
#pragma once

#include <array>
#include <vector>
#include <string>

#include "engine/io/readers.h"

namespace cellproj {

// The paper's Figure 3 shape: a half-cylindrical shell twisted so its quads
// are non-planar. Parameters u (angle), t (height), p (thickness) in [0,1]:
//   theta = pi u + twist t,  r = r0 + (r1 - r0) p + a sin(4 pi u) sin(pi t),
//   z = height t + b (r1 - r0)(p - 1/2) sin(6 pi u),  x = r cos theta, y = r sin theta,
//   s = 0.5 + 0.5 sin(2x) cos(2y) sin(1.6 z + 0.5).
// Hexahedra in VTK order with (u, t, p) as (i, j, k), right-handed.
struct TwistedShellParams {
  std::array<int64_t, 3> cells{38, 25, 20};  // along u, t, p: 19,000 hexahedra
  double r0 = 1.0, r1 = 1.5, height = 3.0;
  double twistDeg = 180.0;                   // Phi, in degrees
  double a = 0.08, b = 0.3;
};

// An axis-aligned box [0, size] of cells[0] x cells[1] x cells[2] hexahedra,
// optionally twisted about its vertical centre line (the top turned by
// twist_deg, linearly in z) and optionally split into tetrahedra with the
// consistent split table. Field s = offset + gradient . p (linear).
struct BoxParams {
  std::array<int64_t, 3> cells{1, 1, 1};
  std::array<double, 3> size{1.0, 1.0, 1.0};
  // Where the box's first corner lies (world units); the field is the
  // unmoved box's, so that a box far from the origin (float precision)
  // renders the same picture.
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  double twistDeg = 0.0;
  bool tets = false;
  std::array<double, 3> gradient{1.0, 0.0, 0.0};
  double offset = 0.0;
  // Blocks of cells left out, each {i0, j0, k0, i1, j1, k1}: the cells
  // (i, j, k) with i0 <= i < i1, j0 <= j < j1, k0 <= k < k1. Non-convex
  // test meshes: a cavity, a U-shape.
  std::vector<std::array<int64_t, 6>> holes;
};

// One cell of a zoo type ("tetra", "pyramid", "wedge", "hexahedron") in its
// reference shape scaled by `size`, or all four side by side ("all").
struct CellParams {
  std::string type = "hexahedron";
  double size = 1.0;
  std::array<double, 3> gradient{1.0, 0.0, 0.0};
  double offset = 0.0;
};

// What is wrong with one of BoxParams::holes in a box of `cells`, or ""
// when it is a non-empty block inside the box.
std::string boxHoleProblem(const std::array<int64_t, 6>& hole, const std::array<int64_t, 3>& cells);

LoadedMesh makeTwistedShell(const TwistedShellParams& params);
LoadedMesh makeBox(const BoxParams& params);
LoadedMesh makeCells(const CellParams& params);

}  // namespace cellproj
