// Host failures of the Vulkan layer (STYLE.md point 6, second tier).
//
// Every VkResult goes through CELLPROJ_VK: a result that is not VK_SUCCESS
// (nor one of the results the caller lists as expected) throws GpuError,
// whose message names the call, the result and the source place:
//   "vkCreateDevice failed: VK_ERROR_OUT_OF_HOST_MEMORY (engine/gpu/context.cpp:301)"
// Failures found by cellproj rather than returned by a call throw GpuError
// too, with call() naming the step and the closest VkResult:
//   "validation"            VK_ERROR_LAYER_NOT_PRESENT / _EXTENSION_NOT_PRESENT
//   "device selection"      VK_ERROR_INCOMPATIBLE_DRIVER (no usable device)
//   "memory type selection" VK_ERROR_FEATURE_NOT_PRESENT
// A bad --device NAME is the user's input and throws cellproj::InputError
// instead (engine/gpu/context.h). Misuse of the API by the calling code
// (a zero size, a binding out of range) is std::invalid_argument,
// std::out_of_range or std::logic_error, as each header says.
// Destructors never throw: the results they get (vkDeviceWaitIdle,
// vkWaitForFences) are handled in place (command.h: Fence).
#pragma once

#include <vulkan/vulkan.h>

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace cellproj::gpu {

class GpuError : public std::runtime_error {
 public:
  // call: the Vulkan function (or the step) that failed; message: the whole text.
  GpuError(std::string call, VkResult result, const std::string& message);
  const std::string& call() const { return call_; }
  VkResult result() const { return result_; }

 private:
  std::string call_;
  VkResult result_;
};

// "VK_ERROR_DEVICE_LOST", or "VkResult(-1000)" for a value this header does not know.
std::string vkResultName(VkResult result);

// The macro's body: returns `result` when it is VK_SUCCESS or in `expected`,
// throws GpuError otherwise. `expression` is the call's text; its function
// name (the text before the first '(') is what the error names.
VkResult checkVkResult(VkResult result, const char* expression, const char* file, int line,
                       std::initializer_list<VkResult> expected = {});

}  // namespace cellproj::gpu

// CELLPROJ_VK(vkCall(...)) throws GpuError unless the call returns VK_SUCCESS;
// CELLPROJ_VK(vkCall(...), VK_TIMEOUT, VK_NOT_READY) also accepts the listed
// results. Either way it yields the VkResult.
#define CELLPROJ_VK(call, ...) ::cellproj::gpu::checkVkResult((call), #call, __FILE__, __LINE__, {__VA_ARGS__})
