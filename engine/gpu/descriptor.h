// Descriptors: sets of storage buffers, binding i = buffer i (set 0).
//
// Every engine/gpu pipeline has one descriptor set layout of N storage
// buffers (N may be 0) visible to its stages (compute; or vertex and
// fragment), and a DescriptorSet is made for one such layout. Each
// DescriptorSet owns a small VkDescriptorPool of its own: simple, and
// nothing to reset; a frame has a handful of sets. A set must not be
// rewritten (bind*) while a submitted command buffer that uses it is
// pending: double-buffer with two sets.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>

#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class Buffer;
class Context;

class DescriptorSetLayout {
 public:
  // storageBufferCount bindings 0 .. N-1, each one VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
  // visible to `stages`.
  DescriptorSetLayout(Context& context, uint32_t storageBufferCount, VkShaderStageFlags stages);

  VkDescriptorSetLayout handle() const { return layout_.get(); }
  uint32_t storageBufferCount() const { return storageBufferCount_; }

 private:
  uint32_t storageBufferCount_;
  UniqueDescriptorSetLayout layout_;
};

class DescriptorSet {
 public:
  // The layout must stay alive while the set is written (Vulkan's rule);
  // pipelines keep theirs alive.
  DescriptorSet(Context& context, const DescriptorSetLayout& layout);

  DescriptorSet(DescriptorSet&&) noexcept = default;
  DescriptorSet& operator=(DescriptorSet&&) noexcept = default;

  VkDescriptorSet handle() const { return set_; }

  // Points binding `binding` at bytes [offset, offset + range) of `buffer`
  // (range VK_WHOLE_SIZE: to the end). offset must be a multiple of
  // minStorageBufferOffsetAlignment. A binding out of range is
  // std::out_of_range. Every binding must be written before the set is used.
  void bindStorageBuffer(uint32_t binding, const Buffer& buffer, VkDeviceSize offset = 0,
                         VkDeviceSize range = VK_WHOLE_SIZE);
  // Bindings 0, 1, ... in order, each the whole buffer.
  void bindStorageBuffers(std::initializer_list<const Buffer*> buffers);

 private:
  VkDevice device_;
  uint32_t storageBufferCount_;
  UniqueDescriptorPool pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;  // freed with the pool
};

}  // namespace cellproj::gpu
