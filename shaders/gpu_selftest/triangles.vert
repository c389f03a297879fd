#version 460
// engine/gpu self-test (tests/gpu/graphics_test.cpp): no vertex input; the
// vertices come from a storage buffer by gl_VertexIndex. position is in
// normalized device coordinates (x right, y up after the viewport flip).
struct Vertex {
  vec4 position;
  vec4 color;  // premultiplied
};

layout(std430, set = 0, binding = 0) readonly buffer Vertices { Vertex vertices[]; };

layout(push_constant) uniform Push {
  vec4 offset;  // added to every position
} push;

layout(location = 0) flat out vec4 color;

void main() {
  Vertex vertex = vertices[gl_VertexIndex];
  gl_Position = vertex.position + push.offset;
  color = vertex.color;
}
