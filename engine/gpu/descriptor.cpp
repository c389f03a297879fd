#include "engine/gpu/descriptor.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "engine/core/error.h"
#include "engine/gpu/buffer.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"

namespace cellproj::gpu {

DescriptorSetLayout::DescriptorSetLayout(Context& context, uint32_t storageBufferCount, VkShaderStageFlags stages)
    : storageBufferCount_(storageBufferCount) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(storageBufferCount);
  for (uint32_t binding = 0; binding < storageBufferCount; ++binding) {
    bindings[binding].binding = binding;
    bindings[binding].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[binding].descriptorCount = 1;
    bindings[binding].stageFlags = stages;
  }
  auto info = vkStruct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  info.bindingCount = storageBufferCount;
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateDescriptorSetLayout(context.device(), &info, nullptr, &layout));
  layout_ = UniqueDescriptorSetLayout(context.device(), layout);
}

DescriptorSet::DescriptorSet(Context& context, const DescriptorSetLayout& layout)
    : device_(context.device()), storageBufferCount_(layout.storageBufferCount()) {
  // A pool size of at least one descriptor, so that a set of no bindings
  // still has a well-formed pool.
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, std::max(1u, storageBufferCount_)};
  auto poolInfo = vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  poolInfo.maxSets = 1;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateDescriptorPool(device_, &poolInfo, nullptr, &pool));
  pool_ = UniqueDescriptorPool(device_, pool);

  VkDescriptorSetLayout layoutHandle = layout.handle();
  auto allocateInfo = vkStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  allocateInfo.descriptorPool = pool;
  allocateInfo.descriptorSetCount = 1;
  allocateInfo.pSetLayouts = &layoutHandle;
  CELLPROJ_VK(vkAllocateDescriptorSets(device_, &allocateInfo, &set_));
}

void DescriptorSet::bindStorageBuffer(uint32_t binding, const Buffer& buffer, VkDeviceSize offset,
                                      VkDeviceSize range) {
  if (binding >= storageBufferCount_)
    throw std::out_of_range(
        concat("gpu::DescriptorSet: binding ", binding, " of a set of ", storageBufferCount_, " storage buffers"));
  VkDescriptorBufferInfo bufferInfo{buffer.handle(), offset, range};
  auto write = vkStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
  write.dstSet = set_;
  write.dstBinding = binding;
  write.descriptorCount = 1;
  write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  write.pBufferInfo = &bufferInfo;
  vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void DescriptorSet::bindStorageBuffers(std::initializer_list<const Buffer*> buffers) {
  uint32_t binding = 0;
  for (const Buffer* buffer : buffers) bindStorageBuffer(binding++, *buffer);
}

}  // namespace cellproj::gpu
