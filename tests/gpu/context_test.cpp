#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "gpu/gpu_test_support.h"

namespace cellproj {
namespace {

class GpuContext : public testing::GpuTest {};

// Sets an environment variable for one scope and restores it after.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnvironment() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

bool isGpu(gpu::DeviceType type) {
  return type == gpu::DeviceType::Discrete || type == gpu::DeviceType::Integrated ||
         type == gpu::DeviceType::Virtual;
}

TEST_F(GpuContext, PicksAGpuElseTheCpuDeviceAndNamesIt) {
  // The caller prints the chosen device once.
  std::printf("gpu device: %s\n", context().describeDevice().c_str());
  EXPECT_TRUE(context().validationEnabled());
  EXPECT_FALSE(context().deviceName().empty());
  ASSERT_FALSE(context().devices().empty());
  const char* wanted = std::getenv("CELLPROJ_DEVICE");
  if (wanted && *wanted) GTEST_SKIP() << "CELLPROJ_DEVICE=" << wanted << " overrides the automatic choice";

  bool usableGpu = false, lavapipe = false;
  for (const gpu::DeviceInfo& device : context().devices()) {
    if (!device.unusableReason.empty()) continue;
    usableGpu = usableGpu || isGpu(device.type);
    lavapipe = lavapipe || device.name.find("llvmpipe") != std::string::npos;
  }
  if (usableGpu) {
    EXPECT_TRUE(isGpu(context().deviceType())) << context().describeDevice();
  } else {
    // A machine without a GPU, like the CI machine: Mesa's lavapipe.
    EXPECT_EQ(context().deviceType(), gpu::DeviceType::Cpu) << context().describeDevice();
    if (lavapipe) {
      EXPECT_PRED2(testing::contains, context().deviceName(), "llvmpipe");
    }
  }
  EXPECT_GE(context().properties().apiVersion, VK_API_VERSION_1_3);
}

// From the option or, without one, from CELLPROJ_DEVICE; matching ignores case.
TEST_F(GpuContext, UnknownDeviceNameIsAnErrorListingTheDevices) {
  gpu::ContextOptions options;
  options.deviceName = "no-such-device-xyz";
  options.validation = true;
  try {
    gpu::Context unknown(options);
    ADD_FAILURE() << "a context was made for an unknown device";
  } catch (const InputError& error) {
    EXPECT_EQ(error.place(), "--device");
    EXPECT_PRED2(testing::contains, error.what(), "\"no-such-device-xyz\"");
    for (const gpu::DeviceInfo& device : context().devices()) EXPECT_PRED2(testing::contains, error.what(), device.name);
  }

  ScopedEnvironment environment("CELLPROJ_DEVICE", "no-such-device-xyz");
  options.deviceName.clear();
  try {
    gpu::Context unknown(options);
    ADD_FAILURE() << "CELLPROJ_DEVICE was ignored";
  } catch (const InputError& error) {
    EXPECT_EQ(error.place(), "CELLPROJ_DEVICE");
  }
  // An explicit name wins over the environment.
  std::string upper = context().deviceName();
  for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
  options.deviceName = upper;
  gpu::Context named(options);
  EXPECT_EQ(named.deviceName(), context().deviceName());
  EXPECT_TRUE(named.validationMessages().empty()) << testing::joinLines(named.validationMessages());
}

// The oracle itself: a deliberate misuse is recorded.
TEST_F(GpuContext, ValidationRecordsMisuse) {
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 64;
  info.usage = 0;  // invalid: VUID-VkBufferCreateInfo-usage-requiredbitmask
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult result = vkCreateBuffer(context().device(), &info, nullptr, &buffer);
  if (result == VK_SUCCESS) vkDestroyBuffer(context().device(), buffer, nullptr);
  const std::string messages = testing::joinLines(context().validationMessages());
  EXPECT_PRED2(testing::contains, messages, "VUID-VkBufferCreateInfo-usage");
  context().clearValidationMessages();
}

}  // namespace
}  // namespace cellproj
