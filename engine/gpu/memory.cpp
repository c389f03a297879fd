#include "engine/gpu/memory.h"

#include <optional>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"

namespace cellproj::gpu {

namespace {

std::optional<uint32_t> findMemoryType(const VkPhysicalDeviceMemoryProperties& memory, uint32_t allowedTypes,
                                       VkMemoryPropertyFlags flags) {
  for (uint32_t index = 0; index < memory.memoryTypeCount; ++index) {
    if (!(allowedTypes & (1u << index))) continue;
    if ((memory.memoryTypes[index].propertyFlags & flags) == flags) return index;
  }
  return std::nullopt;
}

}  // namespace

Allocation allocateMemory(Context& context, const VkMemoryRequirements& requirements,
                          VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  const VkPhysicalDeviceMemoryProperties& memory = context.memoryProperties();
  std::optional<uint32_t> type = findMemoryType(memory, requirements.memoryTypeBits, required | preferred);
  if (!type) type = findMemoryType(memory, requirements.memoryTypeBits, required);
  if (!type)
    throw GpuError("memory type selection", VK_ERROR_FEATURE_NOT_PRESENT,
                   concat("no memory type has property flags 0x", std::hex, required, " among types 0x",
                          requirements.memoryTypeBits));

  auto info = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  info.allocationSize = requirements.size;
  info.memoryTypeIndex = *type;
  VkDeviceMemory handle = VK_NULL_HANDLE;
  CELLPROJ_VK(vkAllocateMemory(context.device(), &info, nullptr, &handle));
  Allocation allocation;
  allocation.memory = UniqueMemory(context.device(), handle);
  allocation.properties = memory.memoryTypes[*type].propertyFlags;
  allocation.size = requirements.size;
  return allocation;
}

}  // namespace cellproj::gpu
