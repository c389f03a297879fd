#include "engine/gpu/error.h"

#include <algorithm>
#include <cstring>
#include <utility>

namespace cellproj::gpu {

GpuError::GpuError(std::string call, VkResult result, const std::string& message)
    : std::runtime_error(message), call_(std::move(call)), result_(result) {}

std::string vkResultName(VkResult result) {
  switch (result) {
#define CELLPROJ_RESULT_NAME(name) \
  case name:                       \
    return #name;
    CELLPROJ_RESULT_NAME(VK_SUCCESS)
    CELLPROJ_RESULT_NAME(VK_NOT_READY)
    CELLPROJ_RESULT_NAME(VK_TIMEOUT)
    CELLPROJ_RESULT_NAME(VK_EVENT_SET)
    CELLPROJ_RESULT_NAME(VK_EVENT_RESET)
    CELLPROJ_RESULT_NAME(VK_INCOMPLETE)
    CELLPROJ_RESULT_NAME(VK_ERROR_OUT_OF_HOST_MEMORY)
    CELLPROJ_RESULT_NAME(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    CELLPROJ_RESULT_NAME(VK_ERROR_INITIALIZATION_FAILED)
    CELLPROJ_RESULT_NAME(VK_ERROR_DEVICE_LOST)
    CELLPROJ_RESULT_NAME(VK_ERROR_MEMORY_MAP_FAILED)
    CELLPROJ_RESULT_NAME(VK_ERROR_LAYER_NOT_PRESENT)
    CELLPROJ_RESULT_NAME(VK_ERROR_EXTENSION_NOT_PRESENT)
    CELLPROJ_RESULT_NAME(VK_ERROR_FEATURE_NOT_PRESENT)
    CELLPROJ_RESULT_NAME(VK_ERROR_INCOMPATIBLE_DRIVER)
    CELLPROJ_RESULT_NAME(VK_ERROR_TOO_MANY_OBJECTS)
    CELLPROJ_RESULT_NAME(VK_ERROR_FORMAT_NOT_SUPPORTED)
    CELLPROJ_RESULT_NAME(VK_ERROR_FRAGMENTED_POOL)
    CELLPROJ_RESULT_NAME(VK_ERROR_UNKNOWN)
    CELLPROJ_RESULT_NAME(VK_ERROR_OUT_OF_POOL_MEMORY)
    CELLPROJ_RESULT_NAME(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    CELLPROJ_RESULT_NAME(VK_ERROR_FRAGMENTATION)
    CELLPROJ_RESULT_NAME(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    CELLPROJ_RESULT_NAME(VK_PIPELINE_COMPILE_REQUIRED)
    CELLPROJ_RESULT_NAME(VK_ERROR_SURFACE_LOST_KHR)
    CELLPROJ_RESULT_NAME(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    CELLPROJ_RESULT_NAME(VK_SUBOPTIMAL_KHR)
    CELLPROJ_RESULT_NAME(VK_ERROR_OUT_OF_DATE_KHR)
    CELLPROJ_RESULT_NAME(VK_ERROR_VALIDATION_FAILED_EXT)
#undef CELLPROJ_RESULT_NAME
    default:
      return "VkResult(" + std::to_string(int(result)) + ")";
  }
}

namespace {

// The source path from its engine/ folder on (the build may use absolute paths).
const char* shortSourcePath(const char* file) {
  const char* engine = std::strstr(file, "engine/");
  return engine ? engine : file;
}

}  // namespace

VkResult checkVkResult(VkResult result, const char* expression, const char* file, int line,
                       std::initializer_list<VkResult> expected) {
  if (result == VK_SUCCESS || std::find(expected.begin(), expected.end(), result) != expected.end()) return result;
  std::string call(expression);
  call = call.substr(0, call.find('('));
  throw GpuError(call, result,
                 call + " failed: " + vkResultName(result) + " (" + shortSourcePath(file) + ":" +
                     std::to_string(line) + ")");
}

}  // namespace cellproj::gpu
