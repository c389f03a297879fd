// The fixture of every engine/gpu test: a Context with validation on, and a
// verdict that fails the test when validation said anything (STYLE.md
// point 7). Each test runs in its own process under ctest.
#pragma once

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <link.h>

#include <memory>
#include <string>
#include <vector>

#include "engine/gpu/context.h"

namespace cellproj::testing {

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

inline std::string joinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// Under AddressSanitizer only. The Vulkan loader unloads drivers and layers
// in vkDestroyInstance; the leaks they made (lavapipe's, at exit) then show
// as "<unknown module>", which no LeakSanitizer suppression can name. Marking
// every loaded libvulkan_* driver and libVkLayer_* layer RTLD_NODELETE
// keeps them mapped, so that lsan.supp can name them.
inline void pinVulkanLibrariesForLeakReports() {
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

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override {
    gpu::ContextOptions options;
    options.validation = true;
    context_ = std::make_unique<gpu::Context>(options);
    pinVulkanLibrariesForLeakReports();
  }
  // The test body has destroyed its objects by now; whatever they raised
  // while being destroyed is in the list too.
  void TearDown() override {
    if (!context_) return;
    context_->waitIdle();
    const std::vector<std::string> messages = context_->validationMessages();
    EXPECT_TRUE(messages.empty()) << messages.size() << " validation message(s):\n" << joinLines(messages);
    context_.reset();
  }

  gpu::Context& context() { return *context_; }

  std::unique_ptr<gpu::Context> context_;
};

}  // namespace cellproj::testing
