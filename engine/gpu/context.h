// The Vulkan context: instance, optional validation, the chosen physical
// device, the logical device and its one queue (DESIGN.md §4: engine/gpu
// offers nouns and knows nothing of volume rendering).
//
// Ownership and lifetime. A Context is neither copyable nor movable: every
// other engine/gpu object is made from a Context, keeps its device (or the
// Context itself) and must be destroyed before it (validation reports any
// that are not; see ~Context). Thread safety: submissions (CommandBuffer submit, in
// command.h) are serialized by a mutex inside the Context; the validation
// message list has its own mutex (the layer may call back from any thread);
// nothing else is thread-safe.
//
// Requirements of a usable device: Vulkan 1.3, one queue family with both
// graphics and compute, the 1.3 core features dynamicRendering and
// synchronization2 (cellproj uses both; lavapipe of Mesa 22.3 has both, so
// there is no classic render-pass path) and maintenance4 (glslang's
// --target-env vulkan1.3 output declares workgroup sizes with LocalSizeId,
// which needs it), and VK_FORMAT_R32G32B32A32_SFLOAT colour attachments
// with blending (render_target.h).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace cellproj::gpu {

enum class DeviceType { Discrete, Integrated, Virtual, Cpu, Other };

// "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other".
std::string_view deviceTypeName(DeviceType type);

// One physical device as the loader lists it.
struct DeviceInfo {
  std::string name;        // VkPhysicalDeviceProperties::deviceName
  DeviceType type = DeviceType::Other;
  uint32_t apiVersion = 0;  // VK_MAKE_API_VERSION
  std::string driverInfo;  // VkPhysicalDeviceDriverProperties::driverInfo, e.g. "Mesa 22.3.6 (LLVM 15.0.6)"
  // Empty when cellproj can use the device, else why not ("no Vulkan 1.3").
  std::string unusableReason;
  // "llvmpipe (LLVM 15.0.6, 256 bits) [CPU, Vulkan 1.3.230, Mesa 22.3.6 (LLVM 15.0.6)]"
  std::string describe() const;
};

struct ContextOptions {
  // A case-insensitive substring of the wanted device's name (from a
  // `--device NAME` option). Empty: the environment variable CELLPROJ_DEVICE
  // if it is set and not empty, else the automatic choice: the first
  // discrete GPU, else integrated, else virtual, else the CPU device
  // (lavapipe), else any other usable device. A name that matches several
  // usable devices picks the best of them by the same order.
  std::string deviceName;
  // VK_LAYER_KHRONOS_validation with a VK_EXT_debug_utils messenger that
  // records every warning and error (validationMessages()). The environment
  // variable CELLPROJ_VALIDATION, set to anything but "" or "0", forces it on.
  // Requested but not installed is an error (Debian: vulkan-validationlayers).
  bool validation = false;
  // With validation: also the layer's synchronization validation (missing
  // or wrong barriers), where the layer offers VK_EXT_validation_features.
  bool synchronizationValidation = true;
  // Presentation (a window; engine/gpu knows no window system): the
  // instance extensions the window system needs (GLFW's
  // glfwGetRequiredInstanceExtensions) and a function that makes the
  // window's surface from the instance (it throws on failure). With it, a
  // device is usable only if its queue family can present to that surface
  // and it has VK_KHR_swapchain, which is then enabled; the Context owns
  // the surface and destroys it before the instance.
  std::vector<std::string> instanceExtensions;
  std::function<VkSurfaceKHR(VkInstance)> createSurface;
};

// Optional device features, enabled when the device has them.
struct OptionalFeatures {
  bool multiDrawIndirect = false;               // drawIndirect with drawCount > 1
  bool vertexPipelineStoresAndAtomics = false;  // vertex shaders writing storage buffers (status words)
  bool fragmentStoresAndAtomics = false;        // fragment shaders writing storage buffers (status words)
};

class Context {
 public:
  // Creates the instance (Vulkan 1.3), the validation messenger when asked,
  // selects the device (see ContextOptions::deviceName) and creates the
  // logical device with one graphics+compute queue.
  // Throws cellproj::InputError (file "cellproj", place "--device" or
  // "CELLPROJ_DEVICE") when a device name matches no usable device: the
  // message lists every device and why an unusable one is unusable. Throws
  // GpuError when Vulkan fails, when validation is requested and absent, or
  // when no device at all is usable (listing them too).
  explicit Context(const ContextOptions& options = {});
  // Waits for the device to be idle, then destroys device, messenger and
  // instance. Validation messages raised while destroying (objects still
  // alive, for instance) are printed to stderr, since nobody can read them.
  ~Context();

  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  Context(Context&&) = delete;
  Context& operator=(Context&&) = delete;

  // The chosen device; the caller prints it once (describeDevice()).
  const std::string& deviceName() const { return chosen_.name; }
  DeviceType deviceType() const { return chosen_.type; }
  std::string describeDevice() const { return chosen_.describe(); }
  // Every device the loader listed, in its order, usable or not.
  const std::vector<DeviceInfo>& devices() const { return devices_; }

  bool validationEnabled() const { return validation_; }
  // Every warning and error the validation layer (or loader) reported, in
  // order, one line each: "error [VUID-...] text" / "warning [...] text".
  // Tests assert that it is empty.
  std::vector<std::string> validationMessages() const;
  void clearValidationMessages();

  VkInstance instance() const { return instance_; }
  // VK_NULL_HANDLE without ContextOptions::createSurface.
  VkSurfaceKHR surface() const { return surface_; }
  VkPhysicalDevice physicalDevice() const { return physicalDevice_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamilyIndex() const { return queueFamily_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceLimits& limits() const { return properties_.limits; }
  const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memoryProperties_; }
  const OptionalFeatures& optionalFeatures() const { return optionalFeatures_; }
  // Valid bits of timestamps on the queue; 0 means timestamps are unsupported.
  uint32_t timestampValidBits() const { return timestampValidBits_; }
  // Nanoseconds per timestamp tick.
  float timestampPeriodNs() const { return properties_.limits.timestampPeriod; }

  // Names an object in validation messages (VK_EXT_debug_utils); does
  // nothing without validation.
  void setDebugName(VkObjectType type, uint64_t handle, const std::string& name) const;

  // vkQueueSubmit2 under the queue mutex (command.h wraps it).
  void submit(const VkSubmitInfo2& submitInfo, VkFence fence);
  // vkQueuePresentKHR (under the queue mutex); returns its result, which
  // the swapchain interprets (VK_ERROR_OUT_OF_DATE_KHR, VK_SUBOPTIMAL_KHR).
  VkResult present(const VkPresentInfoKHR& presentInfo);
  // vkDeviceWaitIdle (under the queue mutex).
  void waitIdle();

  // The messenger's entry point (public only for the C callback).
  void recordMessage(std::string message);

 private:
  void destroy() noexcept;
  void createInstance(bool synchronizationValidation, const std::vector<std::string>& windowExtensions);
  void selectDevice(const std::string& wanted, const char* wantedSource);
  void createDevice();

  bool validation_ = false;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  PFN_vkSetDebugUtilsObjectNameEXT setObjectName_ = nullptr;
  VkPhysicalDevice physicalDevice_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  uint32_t timestampValidBits_ = 0;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memoryProperties_{};
  OptionalFeatures optionalFeatures_;
  std::vector<DeviceInfo> devices_;
  DeviceInfo chosen_;

  std::mutex queueMutex_;
  mutable std::mutex messageMutex_;
  std::vector<std::string> messages_;
  bool destroying_ = false;  // under messageMutex_: messages go to stderr
};

}  // namespace cellproj::gpu
