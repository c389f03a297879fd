// The raster pass (DESIGN.md §2 step 5) of the per-vertex colour methods
// (average, pixel-exp, thick-exact) and of `bench --floor`: the compute
// stage's triangles in submission (back-to-front) order, drawn indexed (a
// fan's shared vertex is shaded once). Screen-linear (noperspective)
// interpolation: cell_projection.h stores the depths so that it is exact.
//
// The per-pixel methods have walk.vert. The two are kept apart because
// every output costs: lavapipe sets up each declared attribute of every
// triangle, read or not, and the walk's 30 flat vectors made thick-exact's
// raster 1.5-1.65 times slower (shell tets 369 -> 224 ms, none 165 -> 107).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"
#include "raster_bindings.h"

layout(std430, binding = kRasterVertices) readonly buffer Vertices { RasterVertex vertices[]; };

layout(location = 0) noperspective out vec2 depths;
layout(location = 1) noperspective out vec4 color;

void main() {
  RasterVertex v = vertices[gl_VertexIndex];
  // Our ndc has y up; the render target's viewport (engine/gpu, negative
  // height) maps y = +1 to row 0, the top.
  gl_Position = vec4(v.geometry.x, v.geometry.y, 0.5, 1.0);
  depths = v.geometry.zw;
  color = v.color;
}
