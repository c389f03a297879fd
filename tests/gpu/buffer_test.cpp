#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <numeric>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/readback.h"
#include "gpu/gpu_test_support.h"

namespace cellproj {
namespace {

class GpuBuffer : public testing::GpuTest {};

// Upload -> DeviceLocal -> Readback with explicit copies and barriers, and
// a non-blocking submit whose fence is waited for.
TEST_F(GpuBuffer, UploadCopyReadbackRoundTrip) {
  constexpr size_t kCount = 4096;
  std::vector<uint32_t> values(kCount);
  std::iota(values.begin(), values.end(), 0x12340000u);
  const VkDeviceSize bytes = kCount * sizeof(uint32_t);

  gpu::Buffer upload(context(), gpu::BufferIntent::Upload, bytes, "upload");
  gpu::Buffer device(context(), gpu::BufferIntent::DeviceLocal, bytes, "device");
  gpu::Buffer readback(context(), gpu::BufferIntent::Readback, bytes, "readback");
  EXPECT_TRUE(upload.hostVisible());
  EXPECT_FALSE(device.hostVisible());
  EXPECT_TRUE(readback.hostVisible());
  upload.writeValues(std::span<const uint32_t>(values));

  gpu::CommandBuffer commands(context(), "round trip");
  commands.begin();
  commands.copyBuffer(upload, device, bytes);
  commands.barrier(gpu::kTransferWriteToTransferRead);
  // Only the second half goes back, to a shifted place: offsets count.
  commands.copyBuffer(device, readback, bytes / 2, bytes / 2, 0);
  commands.barrier(gpu::kTransferWriteToHostRead);
  commands.end();
  gpu::Fence fence = gpu::submit(context(), commands);
  // The wait without a limit returns once the copies are done (the values
  // below are theirs).
  fence.wait();
  EXPECT_TRUE(fence.signaled());

  const std::vector<uint32_t> back = readback.readValues<uint32_t>(kCount / 2);
  for (size_t index = 0; index < kCount / 2; ++index) ASSERT_EQ(back[index], values[kCount / 2 + index]) << index;

  // The blocking helpers agree.
  std::vector<uint32_t> other(kCount);
  std::iota(other.begin(), other.end(), 7u);
  gpu::uploadValues(context(), device, std::span<const uint32_t>(other));
  EXPECT_EQ(gpu::readBuffer<uint32_t>(context(), device, kCount), other);
  EXPECT_EQ(gpu::readBuffer<uint32_t>(context(), upload, kCount), values);  // host-visible: read directly
}

// ensureSize recreates only when too small; host access is range-checked.
TEST_F(GpuBuffer, ResizeAndHostAccessAreChecked) {
  gpu::Buffer buffer(context(), gpu::BufferIntent::DeviceLocal, 1000, "growing");
  EXPECT_FALSE(buffer.ensureSize(1000));
  EXPECT_EQ(buffer.size(), 1000u);
  EXPECT_TRUE(buffer.ensureSize(1001));
  EXPECT_EQ(buffer.size(), 1500u);  // grows by half at least
  EXPECT_TRUE(buffer.ensureSize(10000));
  EXPECT_EQ(buffer.size(), 12500u);  // a quarter more than asked
  const std::vector<float> values(2500, 1.5f);
  gpu::uploadValues(context(), buffer, std::span<const float>(values));
  EXPECT_EQ(gpu::readBuffer<float>(context(), buffer, values.size()), values);

  EXPECT_THROW(gpu::Buffer(context(), gpu::BufferIntent::Upload, 0), std::invalid_argument);
  gpu::Buffer device(context(), gpu::BufferIntent::DeviceLocal, 64);
  const std::vector<std::byte> bytes(16);
  EXPECT_THROW(device.write(bytes), std::logic_error);
  gpu::Buffer upload(context(), gpu::BufferIntent::Upload, 64);
  EXPECT_THROW(upload.write(bytes, 56), std::out_of_range);
  EXPECT_NO_THROW(upload.write(bytes, 48));
  // Moving leaves an empty buffer behind.
  gpu::Buffer moved = std::move(upload);
  EXPECT_TRUE(moved.hostVisible());
  EXPECT_FALSE(upload.hostVisible());  // NOLINT(bugprone-use-after-move): the moved-from state is the contract
  EXPECT_EQ(upload.handle(), VK_NULL_HANDLE);
}

}  // namespace
}  // namespace cellproj
