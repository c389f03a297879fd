#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/descriptor.h"
#include "engine/gpu/pipeline.h"
#include "engine/gpu/readback.h"
#include "gpu/gpu_test_support.h"
#include "spirv/gpu_selftest/fill.comp.h"

namespace cellproj {
namespace {

class GpuCompute : public testing::GpuTest {};

struct FillPush {
  uint32_t count;
  float scale;
};

// fill.comp: output[i] = input[i] * scale + i, for a count that is not a
// multiple of the workgroup size (the shader's bounds check). Every value
// is exact in float, so the check is equality. (Tests are few and do much:
// each runs in its own process, and a Vulkan context under AddressSanitizer
// costs about half a second to make.)
TEST_F(GpuCompute, WritesAFunctionOfTheIndex) {
  constexpr uint32_t kCount = 1000;
  constexpr uint32_t kGroupSize = 64;  // fill.comp's local_size_x
  std::vector<float> input(kCount);
  for (uint32_t index = 0; index < kCount; ++index) input[index] = float(index % 7) - 3.0f;

  gpu::Buffer inputBuffer(context(), gpu::BufferIntent::DeviceLocal, kCount * sizeof(float), "input");
  gpu::Buffer outputBuffer(context(), gpu::BufferIntent::DeviceLocal, (kCount + kGroupSize) * sizeof(float), "output");
  gpu::uploadValues(context(), inputBuffer, std::span<const float>(input));

  gpu::ComputePipeline pipeline(context(), {.spirv = spirv_gpu_selftest_fill_comp,
                                            .storageBufferCount = 2,
                                            .pushConstantBytes = sizeof(FillPush),
                                            .debugName = "fill"});
  gpu::DescriptorSet set(context(), pipeline.descriptorSetLayout());
  set.bindStorageBuffers({&inputBuffer, &outputBuffer});

  gpu::CommandBuffer commands(context());
  commands.begin();
  // A sentinel after the last value: the invocations past kCount must not write.
  commands.fillBuffer(outputBuffer, 0xFFFFFFFFu);
  commands.barrier(gpu::kTransferWriteToComputeRead);
  commands.bindPipeline(pipeline);
  commands.bindDescriptorSet(pipeline, set);
  commands.pushConstants(pipeline, FillPush{kCount, 0.5f});
  commands.dispatch((kCount + kGroupSize - 1) / kGroupSize);
  commands.end();
  gpu::submitAndWait(context(), commands);

  const std::vector<float> output = gpu::readBuffer<float>(context(), outputBuffer, kCount);
  for (uint32_t index = 0; index < kCount; ++index)
    ASSERT_EQ(output[index], input[index] * 0.5f + float(index)) << "index " << index;
  const std::vector<uint32_t> tail = gpu::readBuffer<uint32_t>(context(), outputBuffer, kGroupSize, kCount * sizeof(float));
  for (uint32_t word : tail) ASSERT_EQ(word, 0xFFFFFFFFu);

  // What is not SPIR-V, and a push-constant size that is not a multiple of 4.
  const uint32_t notSpirv[] = {1, 2, 3};
  EXPECT_THROW(gpu::ComputePipeline(context(), {.spirv = notSpirv}), std::invalid_argument);
  EXPECT_THROW(gpu::ComputePipeline(context(), {.spirv = spirv_gpu_selftest_fill_comp, .storageBufferCount = 2,
                                                .pushConstantBytes = 6}),
               std::invalid_argument);
}

}  // namespace
}  // namespace cellproj
