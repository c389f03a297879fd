// Device memory: one VkDeviceMemory per buffer or image, chosen by intent.
//
// There is no sub-allocator yet: every Buffer and RenderTarget owns one
// allocation. That is fine for the few dozen long-lived objects of a frame
// (maxMemoryAllocationCount is at least 4096); a pool can come later behind
// the same Buffer interface if profiles say so.
#pragma once

#include <vulkan/vulkan.h>

#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class Context;

// One allocation and the property flags of the memory type it came from.
struct Allocation {
  UniqueMemory memory;
  VkMemoryPropertyFlags properties = 0;
  VkDeviceSize size = 0;
};

// Allocates memory for `requirements` from the first memory type that has
// every `required` flag and every `preferred` flag, else from the first that
// has the `required` ones. Throws GpuError (VK_ERROR_FEATURE_NOT_PRESENT)
// when no type has the required flags, or when vkAllocateMemory fails.
Allocation allocateMemory(Context& context, const VkMemoryRequirements& requirements,
                          VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred);

}  // namespace cellproj::gpu
