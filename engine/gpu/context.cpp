#include "engine/gpu/context.h"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "engine/core/error.h"
#include "engine/gpu/error.h"
#include "engine/gpu/handle.h"

namespace cellproj::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr VkFormat kTargetFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

std::string lowercase(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string versionText(uint32_t version) {
  return concat(VK_API_VERSION_MAJOR(version), ".", VK_API_VERSION_MINOR(version), ".", VK_API_VERSION_PATCH(version));
}

// Environment variable, or "" when unset.
std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? std::string(value) : std::string();
}

DeviceType toDeviceType(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceType::Discrete;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceType::Integrated;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceType::Virtual;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceType::Cpu;
    default:
      return DeviceType::Other;
  }
}

// Lower is preferred: discrete, integrated, virtual, CPU, other.
int preferenceRank(DeviceType type) {
  switch (type) {
    case DeviceType::Discrete:
      return 0;
    case DeviceType::Integrated:
      return 1;
    case DeviceType::Virtual:
      return 2;
    case DeviceType::Cpu:
      return 3;
    case DeviceType::Other:
      return 4;
  }
  return 4;
}

bool hasLayer(const char* name) {
  uint32_t count = 0;
  CELLPROJ_VK(vkEnumerateInstanceLayerProperties(&count, nullptr));
  std::vector<VkLayerProperties> layers(count);
  CELLPROJ_VK(vkEnumerateInstanceLayerProperties(&count, layers.data()), VK_INCOMPLETE);
  return std::any_of(layers.begin(), layers.begin() + count,
                     [&](const VkLayerProperties& layer) { return std::strcmp(layer.layerName, name) == 0; });
}

// Instance extensions of the loader and implicit layers (layer == nullptr) or of one layer.
bool hasInstanceExtension(const char* layer, const char* name) {
  uint32_t count = 0;
  CELLPROJ_VK(vkEnumerateInstanceExtensionProperties(layer, &count, nullptr));
  std::vector<VkExtensionProperties> extensions(count);
  CELLPROJ_VK(vkEnumerateInstanceExtensionProperties(layer, &count, extensions.data()), VK_INCOMPLETE);
  return std::any_of(extensions.begin(), extensions.begin() + count,
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

// Under AddressSanitizer only. The Vulkan loader unloads drivers and layers
// in vkDestroyInstance; the leaks they made (lavapipe's, at exit) then show
// as "<unknown module>", which no LeakSanitizer suppression can name.
// Marking every loaded libvulkan_* driver and libVkLayer_* layer
// RTLD_NODELETE keeps them mapped, so that the tests' suppression files
// (tests/gpu/lsan.supp, tests/cmd/lsan.supp) can name them.
void pinVulkanLibrariesForLeakReports() {
#if defined(__SANITIZE_ADDRESS__)
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("libvulkan_") != std::string::npos || name.find("libVkLayer_") != std::string::npos)
          static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  // NOLOAD: only what is loaded already; the handles are never closed.
  for (const std::string& name : names) dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
#endif
}

bool hasDeviceExtension(VkPhysicalDevice device, const char* name) {
  uint32_t count = 0;
  if (vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> extensions(count);
  if (vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data()) != VK_SUCCESS) return false;
  return std::any_of(extensions.begin(), extensions.begin() + count,
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT types,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  std::string text = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT) text += " (performance)";
  if (data && data->pMessageIdName) text += concat(" [", data->pMessageIdName, "]");
  text += concat(" ", data && data->pMessage ? data->pMessage : "(no text)");
  static_cast<Context*>(user)->recordMessage(std::move(text));
  return VK_FALSE;  // never abort the call that raised it
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(Context* context) {
  auto info = vkStruct<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = onDebugMessage;
  info.pUserData = context;
  return info;
}

// What device selection needs to know beyond DeviceInfo.
struct Candidate {
  VkPhysicalDevice handle = VK_NULL_HANDLE;
  DeviceInfo info;
  uint32_t queueFamily = 0;
  uint32_t timestampValidBits = 0;
};

Candidate inspect(VkPhysicalDevice device) {
  Candidate candidate;
  candidate.handle = device;
  auto driver = vkStruct<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
  auto properties = vkStruct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver);
  vkGetPhysicalDeviceProperties2(device, &properties);
  DeviceInfo& info = candidate.info;
  info.name = properties.properties.deviceName;
  info.type = toDeviceType(properties.properties.deviceType);
  info.apiVersion = properties.properties.apiVersion;
  info.driverInfo = driver.driverInfo;

  if (info.apiVersion < VK_API_VERSION_1_3) {
    info.unusableReason = "no Vulkan 1.3";
    return candidate;
  }
  auto features13 = vkStruct<VkPhysicalDeviceVulkan13Features>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES);
  auto features = vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &features13);
  vkGetPhysicalDeviceFeatures2(device, &features);
  if (!features13.dynamicRendering || !features13.synchronization2 || !features13.maintenance4) {
    info.unusableReason = "no dynamicRendering, synchronization2 or maintenance4";
    return candidate;
  }
  uint32_t familyCount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &familyCount, nullptr);
  std::vector<VkQueueFamilyProperties> families(familyCount);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &familyCount, families.data());
  const VkQueueFlags wanted = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
  auto family = std::find_if(families.begin(), families.end(), [&](const VkQueueFamilyProperties& f) {
    return (f.queueFlags & wanted) == wanted && f.queueCount > 0;
  });
  if (family == families.end()) {
    info.unusableReason = "no queue family with graphics and compute";
    return candidate;
  }
  candidate.queueFamily = uint32_t(family - families.begin());
  candidate.timestampValidBits = family->timestampValidBits;
  VkFormatProperties format{};
  vkGetPhysicalDeviceFormatProperties(device, kTargetFormat, &format);
  const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT |
                                      VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT |
                                      VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  if ((format.optimalTilingFeatures & needed) != needed) {
    info.unusableReason = "no blendable R32G32B32A32_SFLOAT colour attachment";
    return candidate;
  }
  return candidate;
}

std::string listDevices(const std::vector<DeviceInfo>& devices) {
  if (devices.empty()) return "the Vulkan loader lists no device";
  std::string list = "devices:";
  for (size_t index = 0; index < devices.size(); ++index) {
    list += concat(index ? "; " : " ", devices[index].describe());
    if (!devices[index].unusableReason.empty()) list += concat(" (unusable: ", devices[index].unusableReason, ")");
  }
  return list;
}

}  // namespace

std::string_view deviceTypeName(DeviceType type) {
  switch (type) {
    case DeviceType::Discrete:
      return "discrete GPU";
    case DeviceType::Integrated:
      return "integrated GPU";
    case DeviceType::Virtual:
      return "virtual GPU";
    case DeviceType::Cpu:
      return "CPU";
    case DeviceType::Other:
      return "other";
  }
  return "other";
}

std::string DeviceInfo::describe() const {
  std::string text = concat(name, " [", deviceTypeName(type), ", Vulkan ", versionText(apiVersion));
  if (!driverInfo.empty()) text += concat(", ", driverInfo);
  return text + "]";
}

Context::Context(const ContextOptions& options) {
  const std::string forced = environment("CELLPROJ_VALIDATION");
  validation_ = options.validation || (!forced.empty() && forced != "0");
  std::string wanted = options.deviceName;
  const char* wantedSource = "--device";
  if (wanted.empty()) {
    wanted = environment("CELLPROJ_DEVICE");
    wantedSource = "CELLPROJ_DEVICE";
  }
  try {
    createInstance(options.synchronizationValidation, options.instanceExtensions);
    if (options.createSurface) surface_ = options.createSurface(instance_);
    selectDevice(wanted, wantedSource);
    createDevice();
    pinVulkanLibrariesForLeakReports();
  } catch (...) {
    // Also when no device is chosen (bad input): the loader has the
    // drivers loaded by now and unloads them in destroy().
    pinVulkanLibrariesForLeakReports();
    destroy();
    throw;
  }
}

Context::~Context() { destroy(); }

void Context::destroy() noexcept {
  {
    std::lock_guard lock(messageMutex_);
    destroying_ = true;
  }
  if (device_ != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device_);  // a failure here (device lost) changes nothing: destroy anyway
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (surface_ != VK_NULL_HANDLE) {
    vkDestroySurfaceKHR(instance_, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
  }
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroyMessenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroyMessenger) destroyMessenger(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_ != VK_NULL_HANDLE) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

void Context::recordMessage(std::string message) {
  std::lock_guard lock(messageMutex_);
  if (destroying_) {
    std::fprintf(stderr, "cellproj gpu: validation while destroying the context: %s\n", message.c_str());
    return;
  }
  messages_.push_back(std::move(message));
}

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard lock(messageMutex_);
  return messages_;
}

void Context::clearValidationMessages() {
  std::lock_guard lock(messageMutex_);
  messages_.clear();
}

void Context::createInstance(bool synchronizationValidation, const std::vector<std::string>& windowExtensions) {
  uint32_t loaderVersion = 0;
  CELLPROJ_VK(vkEnumerateInstanceVersion(&loaderVersion));
  if (loaderVersion < VK_API_VERSION_1_3)
    throw GpuError("vkEnumerateInstanceVersion", VK_ERROR_INCOMPATIBLE_DRIVER,
                   concat("the Vulkan loader offers ", versionText(loaderVersion), "; cellproj needs 1.3"));

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  for (const std::string& name : windowExtensions) {
    if (!hasInstanceExtension(nullptr, name.c_str()))
      throw GpuError("vkCreateInstance", VK_ERROR_EXTENSION_NOT_PRESENT,
                     concat("the window system needs ", name, ", which the Vulkan loader does not offer"));
    extensions.push_back(name.c_str());
  }
  bool validationFeatures = false;
  if (validation_) {
    if (!hasLayer(kValidationLayer))
      throw GpuError("validation", VK_ERROR_LAYER_NOT_PRESENT,
                     concat("validation was requested but ", kValidationLayer,
                            " is not installed (Debian: vulkan-validationlayers)"));
    layers.push_back(kValidationLayer);
    if (!hasInstanceExtension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) &&
        !hasInstanceExtension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
      throw GpuError("validation", VK_ERROR_EXTENSION_NOT_PRESENT,
                     "validation was requested but VK_EXT_debug_utils is not available");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    validationFeatures =
        synchronizationValidation && hasInstanceExtension(kValidationLayer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    if (validationFeatures) extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }

  auto application = vkStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  application.pApplicationName = "cellproj";
  application.pEngineName = "cellproj";
  application.apiVersion = VK_API_VERSION_1_3;

  // Chained into the instance info, the messenger also hears
  // vkCreateInstance and vkDestroyInstance.
  VkDebugUtilsMessengerCreateInfoEXT messenger = messengerInfo(this);
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  auto features = vkStruct<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  if (validationFeatures) messenger.pNext = &features;

  auto info = vkStruct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  info.pNext = validation_ ? &messenger : nullptr;
  info.pApplicationInfo = &application;
  info.enabledLayerCount = uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  CELLPROJ_VK(vkCreateInstance(&info, nullptr, &instance_));

  if (validation_) {
    auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!createMessenger)
      throw GpuError("vkGetInstanceProcAddr", VK_ERROR_EXTENSION_NOT_PRESENT,
                     "vkCreateDebugUtilsMessengerEXT is missing although VK_EXT_debug_utils is enabled");
    VkDebugUtilsMessengerCreateInfoEXT standalone = messengerInfo(this);
    CELLPROJ_VK(createMessenger(instance_, &standalone, nullptr, &messenger_));
    setObjectName_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
  }
}

void Context::selectDevice(const std::string& wanted, const char* wantedSource) {
  uint32_t count = 0;
  CELLPROJ_VK(vkEnumeratePhysicalDevices(instance_, &count, nullptr));
  std::vector<VkPhysicalDevice> handles(count);
  CELLPROJ_VK(vkEnumeratePhysicalDevices(instance_, &count, handles.data()), VK_INCOMPLETE);
  handles.resize(count);

  std::vector<Candidate> candidates;
  for (VkPhysicalDevice handle : handles) {
    Candidate candidate = inspect(handle);
    if (surface_ != VK_NULL_HANDLE && candidate.info.unusableReason.empty()) {
      VkBool32 supported = VK_FALSE;
      const VkResult result =
          vkGetPhysicalDeviceSurfaceSupportKHR(handle, candidate.queueFamily, surface_, &supported);
      if (result != VK_SUCCESS || !supported)
        candidate.info.unusableReason = "its queue cannot present to the window";
      else if (!hasDeviceExtension(handle, VK_KHR_SWAPCHAIN_EXTENSION_NAME))
        candidate.info.unusableReason = "no VK_KHR_swapchain";
    }
    candidates.push_back(candidate);
  }
  for (const Candidate& candidate : candidates) devices_.push_back(candidate.info);

  const std::string needle = lowercase(wanted);
  const Candidate* best = nullptr;
  for (const Candidate& candidate : candidates) {
    if (!candidate.info.unusableReason.empty()) continue;
    if (!needle.empty() && lowercase(candidate.info.name).find(needle) == std::string::npos) continue;
    if (!best || preferenceRank(candidate.info.type) < preferenceRank(best->info.type)) best = &candidate;
  }
  if (!best) {
    if (!needle.empty())
      throw InputError("cellproj", wantedSource,
                       concat("no usable Vulkan device matches \"", wanted, "\"; ", listDevices(devices_)));
    throw GpuError("device selection", VK_ERROR_INCOMPATIBLE_DRIVER,
                   concat("no usable Vulkan device; ", listDevices(devices_)));
  }
  physicalDevice_ = best->handle;
  chosen_ = best->info;
  queueFamily_ = best->queueFamily;
  timestampValidBits_ = best->timestampValidBits;
  vkGetPhysicalDeviceProperties(physicalDevice_, &properties_);
  vkGetPhysicalDeviceMemoryProperties(physicalDevice_, &memoryProperties_);
}

void Context::createDevice() {
  VkPhysicalDeviceFeatures available{};
  vkGetPhysicalDeviceFeatures(physicalDevice_, &available);
  optionalFeatures_.multiDrawIndirect = available.multiDrawIndirect;
  optionalFeatures_.vertexPipelineStoresAndAtomics = available.vertexPipelineStoresAndAtomics;
  optionalFeatures_.fragmentStoresAndAtomics = available.fragmentStoresAndAtomics;

  auto features13 = vkStruct<VkPhysicalDeviceVulkan13Features>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES);
  features13.dynamicRendering = VK_TRUE;
  features13.synchronization2 = VK_TRUE;
  features13.maintenance4 = VK_TRUE;  // glslang's SPIR-V 1.6 (--target-env vulkan1.3) uses LocalSizeId
  auto features = vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &features13);
  features.features.multiDrawIndirect = available.multiDrawIndirect;
  features.features.vertexPipelineStoresAndAtomics = available.vertexPipelineStoresAndAtomics;
  features.features.fragmentStoresAndAtomics = available.fragmentStoresAndAtomics;

  const float priority = 1.0f;
  auto queueInfo = vkStruct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  queueInfo.queueFamilyIndex = queueFamily_;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;

  auto info = vkStruct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  info.pNext = &features;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queueInfo;
  const char* swapchainExtension = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  if (surface_ != VK_NULL_HANDLE) {
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = &swapchainExtension;
  }
  CELLPROJ_VK(vkCreateDevice(physicalDevice_, &info, nullptr, &device_));
  vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);
}

void Context::setDebugName(VkObjectType type, uint64_t handle, const std::string& name) const {
  if (!setObjectName_ || name.empty()) return;
  auto info = vkStruct<VkDebugUtilsObjectNameInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT);
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name.c_str();
  CELLPROJ_VK(setObjectName_(device_, &info));
}

void Context::submit(const VkSubmitInfo2& submitInfo, VkFence fence) {
  std::lock_guard lock(queueMutex_);
  CELLPROJ_VK(vkQueueSubmit2(queue_, 1, &submitInfo, fence));
}

VkResult Context::present(const VkPresentInfoKHR& presentInfo) {
  std::lock_guard lock(queueMutex_);
  return vkQueuePresentKHR(queue_, &presentInfo);
}

void Context::waitIdle() {
  std::lock_guard lock(queueMutex_);
  CELLPROJ_VK(vkDeviceWaitIdle(device_));
}

}  // namespace cellproj::gpu
