#version 460
// engine/gpu self-test: the flat (per-triangle) premultiplied colour.
layout(location = 0) flat in vec4 color;
layout(location = 0) out vec4 outColor;

void main() { outColor = color; }
