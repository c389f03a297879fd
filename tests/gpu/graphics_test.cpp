#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/descriptor.h"
#include "engine/gpu/pipeline.h"
#include "engine/gpu/readback.h"
#include "engine/gpu/render_target.h"
#include "gpu/gpu_test_support.h"
#include "spirv/gpu_selftest/indirect.comp.h"
#include "spirv/gpu_selftest/triangles.frag.h"
#include "spirv/gpu_selftest/triangles.vert.h"

namespace cellproj {
namespace {

class GpuGraphics : public testing::GpuTest {};

using gpu::Rgba;

// triangles.vert's std430 Vertex.
struct Vertex {
  std::array<float, 4> position;  // normalized device coordinates, y up
  Rgba color;                     // premultiplied
};
static_assert(sizeof(Vertex) == 32);

constexpr uint32_t kWidth = 48;
constexpr uint32_t kHeight = 32;
constexpr Rgba kClear = {0.0f, 0.0f, 0.5f, 0.5f};
constexpr Rgba kFront = {0.5f, 0.0f, 0.0f, 0.5f};   // triangle A: drawn second, in front
constexpr Rgba kBack = {0.0f, 0.25f, 0.0f, 0.25f};  // triangle B: drawn first

// A lies in the top half of the image only (y_ndc > 0); B reaches both
// halves and overlaps A.
constexpr std::array<std::array<float, 2>, 3> kFrontCorners = {{{-0.8f, 0.1f}, {0.7f, 0.15f}, {-0.2f, 0.9f}}};
constexpr std::array<std::array<float, 2>, 3> kBackCorners = {{{-0.9f, -0.85f}, {0.6f, 0.6f}, {-0.6f, 0.7f}}};

std::vector<Vertex> twoTriangles() {
  std::vector<Vertex> vertices;
  for (const auto& corner : kBackCorners) vertices.push_back({{corner[0], corner[1], 0.5f, 1.0f}, kBack});
  for (const auto& corner : kFrontCorners) vertices.push_back({{corner[0], corner[1], 0.5f, 1.0f}, kFront});
  return vertices;
}

enum class Coverage { Outside, Inside, OnEdge };

// Whether the centre of pixel (column, row) is inside the triangle, with
// render_target.h's mapping of NDC to pixels; centres within 0.01 pixel of
// an edge are OnEdge (the rasterizer's tie rules decide those).
Coverage cover(const std::array<std::array<float, 2>, 3>& corners, uint32_t column, uint32_t row) {
  double x[3], y[3];
  for (int k = 0; k < 3; ++k) {
    x[k] = (corners[k][0] + 1.0) / 2.0 * kWidth;  // pixels from the left
    y[k] = (1.0 - corners[k][1]) / 2.0 * kHeight;  // pixels from the top
  }
  const double px = column + 0.5, py = row + 0.5;
  double sign = 0.0;
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    const int next = (k + 1) % 3;
    const double ex = x[next] - x[k], ey = y[next] - y[k];
    const double distance = (ex * (py - y[k]) - ey * (px - x[k])) / std::hypot(ex, ey);
    if (std::abs(distance) < 0.01) return Coverage::OnEdge;
    if (sign == 0.0) sign = distance;
    if ((distance > 0) != (sign > 0)) inside = false;
  }
  return inside ? Coverage::Inside : Coverage::Outside;
}

Rgba over(const Rgba& source, const Rgba& destination) {
  Rgba out;
  for (int channel = 0; channel < 4; ++channel)
    out[channel] = source[channel] + destination[channel] * (1.0f - source[3]);
  return out;
}

Rgba pixelAt(const std::vector<float>& pixels, uint32_t column, uint32_t row) {
  const size_t base = 4 * (size_t(row) * kWidth + column);
  return {pixels[base], pixels[base + 1], pixels[base + 2], pixels[base + 3]};
}

// Compares every pixel not on an edge with the expected composite of
// B then A over the clear colour; counts the four regions and checks that
// A (the only red) is in the top half: row 0 is the top.
void expectTwoTriangles(const std::vector<float>& pixels, gpu::Blend blend) {
  ASSERT_EQ(pixels.size(), size_t(4) * kWidth * kHeight);
  int regions[2][2] = {{0, 0}, {0, 0}};  // [in front][in back]
  int redTop = 0, redBottom = 0;
  for (uint32_t row = 0; row < kHeight; ++row) {
    for (uint32_t column = 0; column < kWidth; ++column) {
      const Rgba actual = pixelAt(pixels, column, row);
      if (actual[0] > 0.0f) ++(row < kHeight / 2 ? redTop : redBottom);
      const Coverage front = cover(kFrontCorners, column, row);
      const Coverage back = cover(kBackCorners, column, row);
      if (front == Coverage::OnEdge || back == Coverage::OnEdge) continue;
      Rgba expected = kClear;
      if (back == Coverage::Inside) expected = blend == gpu::Blend::Off ? kBack : over(kBack, expected);
      if (front == Coverage::Inside) expected = blend == gpu::Blend::Off ? kFront : over(kFront, expected);
      ++regions[front == Coverage::Inside][back == Coverage::Inside];
      for (int channel = 0; channel < 4; ++channel)
        ASSERT_EQ(actual[channel], expected[channel])
            << "pixel (" << column << ", " << row << ") channel " << channel;
    }
  }
  EXPECT_GT(regions[0][0], 0) << "no pixel of the clear colour only";
  EXPECT_GT(regions[0][1], 0) << "no pixel of B only";
  EXPECT_GT(regions[1][0], 0) << "no pixel of A only";
  EXPECT_GT(regions[1][1], 0) << "no pixel of A over B";
  EXPECT_GT(redTop, 0);
  EXPECT_EQ(redBottom, 0) << "triangle A (y_ndc > 0) reached the bottom half: row 0 is not the top";
}

struct Scene {
  explicit Scene(gpu::Context& context, gpu::Blend blend)
      : vertices(context, gpu::BufferIntent::DeviceLocal, 6 * sizeof(Vertex), "vertices"),
        target(context, kWidth, kHeight, "target"),
        pipeline(context, {.vertexSpirv = spirv_gpu_selftest_triangles_vert,
                           .fragmentSpirv = spirv_gpu_selftest_triangles_frag,
                           .storageBufferCount = 1,
                           .pushConstantBytes = 16,
                           .blend = blend,
                           .debugName = "triangles"}),
        set(context, pipeline.descriptorSetLayout()) {
    const std::vector<Vertex> data = twoTriangles();
    gpu::uploadValues(context, vertices, std::span<const Vertex>(data));
    set.bindStorageBuffers({&vertices});
  }
  void bindForDrawing(gpu::CommandBuffer& commands) const {
    commands.bindPipeline(pipeline);
    commands.bindDescriptorSet(pipeline, set);
    commands.pushConstants(pipeline, std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.0f});
  }

  gpu::Buffer vertices;
  gpu::RenderTarget target;
  gpu::GraphicsPipeline pipeline;
  gpu::DescriptorSet set;
};

// (0, 0.25, 0, 0.25) drawn over the clear colour, then (0.5, 0, 0, 0.5)
// over that: exact "over" values, and A only in the top half. Then the same
// with blending off, where the later triangle replaces.
TEST_F(GpuGraphics, BlendsOverOrReplacesWithRowZeroAtTheTop) {
  {
    Scene scene(context(), gpu::Blend::PremultipliedOver);
    gpu::TargetReadback readback(context(), kWidth, kHeight);
    gpu::CommandBuffer commands(context(), "draw");
    commands.begin();
    commands.targetBarrier(scene.target, gpu::TargetLayout::Undefined, gpu::TargetLayout::TransferDst);
    commands.clearTarget(scene.target, kClear);
    commands.targetBarrier(scene.target, gpu::TargetLayout::TransferDst, gpu::TargetLayout::ColorAttachment);
    commands.beginRendering(scene.target);  // keeps the cleared contents
    scene.bindForDrawing(commands);
    commands.draw(6);
    commands.endRendering();
    commands.targetBarrier(scene.target, gpu::TargetLayout::ColorAttachment, gpu::TargetLayout::TransferSrc);
    readback.record(commands, scene.target);
    commands.end();
    gpu::submitAndWait(context(), commands);
    SCOPED_TRACE("blend over");
    expectTwoTriangles(readback.pixels(), gpu::Blend::PremultipliedOver);
  }
  {
    Scene scene(context(), gpu::Blend::Off);
    gpu::CommandBuffer commands(context());
    commands.begin();
    commands.targetBarrier(scene.target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
    commands.beginRendering(scene.target, kClear);  // load op CLEAR
    scene.bindForDrawing(commands);
    commands.draw(6);
    commands.endRendering();
    commands.end();
    gpu::submitAndWait(context(), commands);
    SCOPED_TRACE("blend off");
    expectTwoTriangles(gpu::readRenderTarget(context(), scene.target, gpu::TargetLayout::ColorAttachment),
                       gpu::Blend::Off);
  }
}

// A compute shader writes the VkDrawIndirectCommand; the draw reads it.
TEST_F(GpuGraphics, IndirectDrawOfACountWrittenByCompute) {
  Scene scene(context(), gpu::Blend::PremultipliedOver);
  gpu::Buffer command(context(), gpu::BufferIntent::DeviceLocal, sizeof(VkDrawIndirectCommand), "indirect");
  gpu::ComputePipeline writer(context(), {.spirv = spirv_gpu_selftest_indirect_comp,
                                          .storageBufferCount = 1,
                                          .pushConstantBytes = 4,
                                          .debugName = "indirect"});
  gpu::DescriptorSet writerSet(context(), writer.descriptorSetLayout());
  writerSet.bindStorageBuffers({&command});

  gpu::CommandBuffer commands(context());
  commands.begin();
  commands.bindPipeline(writer);
  commands.bindDescriptorSet(writer, writerSet);
  commands.pushConstants(writer, uint32_t{6});
  commands.dispatch(1);
  commands.barrier(gpu::kComputeWriteToIndirectRead);
  commands.targetBarrier(scene.target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
  commands.beginRendering(scene.target, kClear);
  scene.bindForDrawing(commands);
  commands.drawIndirect(command, 0);
  commands.endRendering();
  commands.targetBarrier(scene.target, gpu::TargetLayout::ColorAttachment, gpu::TargetLayout::TransferSrc);
  commands.end();
  gpu::submitAndWait(context(), commands);
  expectTwoTriangles(gpu::readRenderTarget(context(), scene.target, gpu::TargetLayout::TransferSrc),
                     gpu::Blend::PremultipliedOver);
}

}  // namespace
}  // namespace cellproj
