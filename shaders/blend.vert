// The raster pass (DESIGN.md §2 step 5): the compute stage's triangles in
// submission (back-to-front) order. Screen-linear (noperspective)
// interpolation: cell_projection.h stores the surfaces so that it is exact.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "cell_projection.h"

layout(std430, binding = 0) readonly buffer Vertices { ProjectedVertex vertices[]; };

layout(location = 0) noperspective out vec4 surfaces;
layout(location = 1) noperspective out vec4 color;
layout(location = 2) noperspective out vec2 ndc;

void main() {
  ProjectedVertex v = vertices[gl_VertexIndex];
  // Our ndc has y up; the render target's viewport (engine/gpu, negative
  // height) maps y = +1 to row 0, the top.
  gl_Position = vec4(v.position.x, v.position.y, 0.5, 1.0);
  surfaces = v.surfaces;
  color = v.color;
  ndc = v.position.xy;
}
