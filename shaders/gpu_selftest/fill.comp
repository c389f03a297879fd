#version 460
// engine/gpu self-test (tests/gpu/compute_test.cpp): two storage buffers,
// binding i = buffer i, and push constants. output[i] = input[i] * scale + i.
layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer Input { float inputValues[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Output { float outputValues[]; };

layout(push_constant) uniform Push {
  uint count;
  float scale;
} push;

void main() {
  uint index = gl_GlobalInvocationID.x;
  if (index >= push.count) return;
  outputValues[index] = inputValues[index] * push.scale + float(index);
}
