#include "engine/gpu/readback.h"

#include <stdexcept>

#include "engine/core/error.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"

namespace cellproj::gpu {

namespace {

// Everything earlier on the queue -> host reads.
constexpr MemoryDependency kAllCommandsToHostRead{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                                  VK_ACCESS_2_MEMORY_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                                                  VK_ACCESS_2_HOST_READ_BIT};

void checkRange(const Buffer& buffer, VkDeviceSize offsetBytes, size_t bytes, const char* what) {
  if (offsetBytes > buffer.size() || bytes > buffer.size() - offsetBytes)
    throw std::out_of_range(concat("gpu::", what, ": bytes [", offsetBytes, ", ", offsetBytes + bytes,
                                   ") of a buffer of ", buffer.size()));
}

}  // namespace

TargetReadback::TargetReadback(Context& context, uint32_t width, uint32_t height)
    : width_(width),
      height_(height),
      buffer_(context, BufferIntent::Readback, VkDeviceSize(width) * height * RenderTarget::kBytesPerPixel,
              "target readback") {}

void TargetReadback::record(CommandBuffer& commands, const RenderTarget& target) const {
  if (target.width() != width_ || target.height() != height_)
    throw std::invalid_argument(concat("gpu::TargetReadback of ", width_, " x ", height_, " given a target of ",
                                       target.width(), " x ", target.height()));
  commands.copyTargetToBuffer(target, buffer_);
  commands.barrier(kTransferWriteToHostRead);
}

std::vector<float> TargetReadback::pixels() const {
  return buffer_.readValues<float>(size_t(width_) * height_ * 4);
}

std::vector<float> readRenderTarget(Context& context, const RenderTarget& target, TargetLayout current) {
  if (current == TargetLayout::Undefined)
    throw std::invalid_argument("gpu::readRenderTarget of a target in layout Undefined (its contents are undefined)");
  TargetReadback readback(context, target.width(), target.height());
  CommandBuffer commands(context, "readRenderTarget");
  commands.begin();
  if (current != TargetLayout::TransferSrc) commands.targetBarrier(target, current, TargetLayout::TransferSrc);
  readback.record(commands, target);
  if (current != TargetLayout::TransferSrc) commands.targetBarrier(target, TargetLayout::TransferSrc, current);
  commands.end();
  submitAndWait(context, commands);
  return readback.pixels();
}

void uploadBuffer(Context& context, Buffer& destination, std::span<const std::byte> bytes,
                  VkDeviceSize offsetBytes) {
  checkRange(destination, offsetBytes, bytes.size(), "uploadBuffer");
  if (bytes.empty()) return;
  if (destination.hostVisible()) {
    // The queue must be done with the buffer before the host overwrites it.
    context.waitIdle();
    destination.write(bytes, offsetBytes);
    return;
  }
  Buffer staging(context, BufferIntent::Upload, bytes.size(), "uploadBuffer staging");
  staging.write(bytes);
  CommandBuffer commands(context, "uploadBuffer");
  commands.begin();
  commands.barrier(kAllCommands);  // earlier uses of the destination come first
  commands.copyBuffer(staging, destination, bytes.size(), 0, offsetBytes);
  commands.barrier(kAllCommands);  // and later ones see the copy
  commands.end();
  submitAndWait(context, commands);
}

void readBufferBytes(Context& context, const Buffer& source, std::span<std::byte> bytes, VkDeviceSize offsetBytes) {
  checkRange(source, offsetBytes, bytes.size(), "readBufferBytes");
  if (bytes.empty()) return;
  CommandBuffer commands(context, "readBufferBytes");
  commands.begin();
  if (source.hostVisible()) {
    commands.barrier(kAllCommandsToHostRead);
    commands.end();
    submitAndWait(context, commands);
    source.read(bytes, offsetBytes);
    return;
  }
  Buffer staging(context, BufferIntent::Readback, bytes.size(), "readBufferBytes staging");
  commands.barrier(kAllCommands);
  commands.copyBuffer(source, staging, bytes.size(), offsetBytes, 0);
  commands.barrier(kTransferWriteToHostRead);
  commands.end();
  submitAndWait(context, commands);
  staging.read(bytes);
}

}  // namespace cellproj::gpu
