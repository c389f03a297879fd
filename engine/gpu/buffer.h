// Buffers, requested by intent (STYLE.md point 5).
//
//   DeviceLocal  GPU memory: storage, vertex, index and indirect buffer,
//                copy source and destination. Not mapped; fill it with a
//                copy from an Upload buffer (readback.h: uploadBuffer) or a
//                shader.
//   Upload       host-visible, host-coherent, persistently mapped: the host
//                writes, the GPU copies from it (copy source) or reads it as
//                a storage buffer directly. Needs no flush.
//   Readback     host-visible, persistently mapped, host-cached where the
//                device has such memory: the GPU copies into it (copy
//                destination) or writes it as a storage buffer; the host
//                reads it after the fence of that submission, and after a
//                barrier to HOST_READ (command.h: transferWriteToHostRead /
//                computeWriteToHostRead). read() invalidates non-coherent
//                memory itself.
//
// Every buffer owns one VkDeviceMemory (memory.h: no sub-allocator yet).
// Sizes are in bytes and must be > 0. A buffer is resized by recreating it
// (ensureSize); its contents are then undefined, and descriptor sets that
// named it must be written again.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class Context;

enum class BufferIntent { DeviceLocal, Upload, Readback };

class Buffer {
 public:
  // Throws std::invalid_argument for size 0, GpuError when Vulkan fails.
  // debugName (optional) names the buffer in validation messages.
  Buffer(Context& context, BufferIntent intent, VkDeviceSize sizeBytes, std::string debugName = {});

  // A moved-from buffer is empty (no handle, not host-visible).
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  BufferIntent intent() const { return intent_; }
  bool hostVisible() const { return mapped_ != nullptr; }

  // Recreates the buffer when it is smaller than minimumBytes, with
  // max(1.25 * minimumBytes, 1.5 * size()) bytes, and returns true; else
  // returns false and changes nothing. The old buffer must be idle (its
  // last submission's fence waited for). The quarter over what is asked:
  // grown to exactly one frame's need, a frame buffer grew again at the
  // next frame that needed a little more, and the first writes to new
  // memory (its pages' first touch) took 116-139 ms of a 300,000-cell
  // frame's upload on lavapipe, against 5-8 ms.
  bool ensureSize(VkDeviceSize minimumBytes);

  // Host access, Upload and Readback buffers only (std::logic_error
  // otherwise); offset + bytes must lie within size() (std::out_of_range).
  // The GPU must not be using the range at the same time.
  void write(std::span<const std::byte> bytes, VkDeviceSize offsetBytes = 0);
  void read(std::span<std::byte> bytes, VkDeviceSize offsetBytes = 0) const;

  template <typename T>
  void writeValues(std::span<const T> values, VkDeviceSize offsetBytes = 0) {
    static_assert(std::is_trivially_copyable_v<T>);
    write(std::as_bytes(values), offsetBytes);
  }
  template <typename T>
  std::vector<T> readValues(size_t count, VkDeviceSize offsetBytes = 0) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<T> values(count);
    read(std::as_writable_bytes(std::span<T>(values)), offsetBytes);
    return values;
  }

 private:
  void create();
  void checkHostRange(VkDeviceSize offsetBytes, size_t bytes) const;

  Context* context_;
  BufferIntent intent_;
  VkDeviceSize size_;
  std::string debugName_;
  UniqueMemory memory_;  // declared before buffer_: the buffer dies first
  UniqueBuffer buffer_;
  std::byte* mapped_ = nullptr;  // persistent mapping of memory_ (host-visible intents)
  bool coherent_ = true;
};

}  // namespace cellproj::gpu
