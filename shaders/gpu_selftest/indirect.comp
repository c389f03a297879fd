#version 460
// engine/gpu self-test: writes one VkDrawIndirectCommand for a draw that
// reads its vertex count from the GPU.
layout(local_size_x = 1) in;

layout(std430, set = 0, binding = 0) writeonly buffer Command {
  uint vertexCount;
  uint instanceCount;
  uint firstVertex;
  uint firstInstance;
} command;

layout(push_constant) uniform Push {
  uint vertexCount;
} push;

void main() {
  command.vertexCount = push.vertexCount;
  command.instanceCount = 1u;
  command.firstVertex = 0u;
  command.firstInstance = 0u;
}
