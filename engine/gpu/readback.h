// Getting results back to the host, and one-shot uploads.
//
// TargetReadback is the frame-loop form: record() its copy into the frame's
// command buffer, and after that submission's fence, pixels(). The free
// functions are blocking one-shot transfers (each records its own command
// buffer, submits it and waits, with a full barrier against earlier
// submissions on the queue): for setup and tests, not for the frame loop.
//
// Pixels are RGBA32F, linear and premultiplied, width * height * 4 floats,
// row-major with row 0 the top of the image (render_target.h), so pixel
// (column, row) channel c is at index 4 * (row * width + column) + c.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <span>
#include <type_traits>
#include <vector>

#include "engine/gpu/buffer.h"
#include "engine/gpu/render_target.h"

namespace cellproj::gpu {

class CommandBuffer;
class Context;

class TargetReadback {
 public:
  // For targets of width x height pixels.
  TargetReadback(Context& context, uint32_t width, uint32_t height);

  // Records the copy of `target` (in TargetLayout::TransferSrc, of this
  // readback's size: std::invalid_argument otherwise) and the dependency
  // that makes it visible to the host.
  void record(CommandBuffer& commands, const RenderTarget& target) const;
  // After the fence of the submission that recorded the copy.
  std::vector<float> pixels() const;

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }

 private:
  uint32_t width_, height_;
  Buffer buffer_;
};

// The target's pixels. `current` is its layout now (not Undefined:
// std::invalid_argument); it is back in that layout afterwards.
std::vector<float> readRenderTarget(Context& context, const RenderTarget& target, TargetLayout current);

// Writes bytes into `destination` at offsetBytes: through a temporary Upload
// buffer and a copy for a DeviceLocal buffer, directly for a host-visible one.
void uploadBuffer(Context& context, Buffer& destination, std::span<const std::byte> bytes,
                  VkDeviceSize offsetBytes = 0);
template <typename T>
void uploadValues(Context& context, Buffer& destination, std::span<const T> values,
                  VkDeviceSize offsetBytes = 0) {
  static_assert(std::is_trivially_copyable_v<T>);
  uploadBuffer(context, destination, std::as_bytes(values), offsetBytes);
}

// Reads bytes.size() bytes of `source` from offsetBytes: through a
// temporary Readback buffer for a DeviceLocal buffer, directly (after a
// barrier to the host) for a host-visible one.
void readBufferBytes(Context& context, const Buffer& source, std::span<std::byte> bytes,
                     VkDeviceSize offsetBytes = 0);
template <typename T>
std::vector<T> readBuffer(Context& context, const Buffer& source, size_t count, VkDeviceSize offsetBytes = 0) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> values(count);
  readBufferBytes(context, source, std::as_writable_bytes(std::span<T>(values)), offsetBytes);
  return values;
}

}  // namespace cellproj::gpu
