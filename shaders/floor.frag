// `bench --floor`: the same triangles, the same blend, no per-pixel work.
#version 450

layout(location = 0) noperspective in vec2 depths;
layout(location = 1) noperspective in vec4 color;
layout(location = 0) out vec4 result;

void main() { result = vec4(0.01, 0.01, 0.01, 0.01); }
