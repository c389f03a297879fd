// Exclusive prefix sum of the per-cell triangle counts (one workgroup: its
// invocations each sum a contiguous chunk, the chunk sums are scanned in
// shared memory, then each chunk is written with its base). Writes the
// indexed indirect draw command for the raster pass: 3 indices per
// triangle.
#version 450

layout(local_size_x = 256) in;

layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 1) buffer Offsets { uint offsets[]; };
struct DrawCommand {  // VkDrawIndexedIndirectCommand
  uint indexCount;
  uint instanceCount;
  uint firstIndex;
  int vertexOffset;
  uint firstInstance;
};
layout(std430, binding = 2) writeonly buffer Indirect { DrawCommand commands[]; };
layout(std430, binding = 3) buffer Status { uint overflowCells; uint capacityTriangles; uint droppedTriangles; uint totalTriangles; };
// The first drawn cell of each run (the first run's is 0), increasing.
layout(std430, binding = 4) readonly buffer RunStarts { uint runStarts[]; };

layout(push_constant) uniform Push { uint cellCount; uint runCount; };

shared uint chunkSums[256];

void main() {
  uint lane = gl_LocalInvocationID.x;
  uint chunk = (cellCount + 255u) / 256u;
  uint begin = min(lane * chunk, cellCount);
  uint end = min(begin + chunk, cellCount);
  uint sum = 0u;
  for (uint k = begin; k < end; ++k) sum += counts[k];
  chunkSums[lane] = sum;
  barrier();
  // Hillis–Steele inclusive scan of the 256 chunk sums.
  for (uint stride = 1u; stride < 256u; stride *= 2u) {
    uint add = lane >= stride ? chunkSums[lane - stride] : 0u;
    barrier();
    chunkSums[lane] += add;
    barrier();
  }
  uint running = chunkSums[lane] - sum;  // exclusive base of this chunk
  for (uint k = begin; k < end; ++k) {
    offsets[k] = running;
    running += counts[k];
  }
  uint total = chunkSums[255];
  if (lane == 255u) totalTriangles = total;
  // Every lane's offsets are written before any run reads them.
  memoryBarrierBuffer();
  barrier();
  for (uint run = lane; run < runCount; run += 256u) {
    uint first = min(offsets[runStarts[run]], capacityTriangles);
    uint end = min(run + 1u < runCount ? offsets[runStarts[run + 1u]] : total, capacityTriangles);
    commands[run] = DrawCommand(3u * (end - first), 1u, 3u * first, 0, 0u);
  }
}
