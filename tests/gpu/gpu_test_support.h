// The fixture of every engine/gpu test: a Context with validation on, and a
// verdict that fails the test when validation said anything (STYLE.md
// point 7). Each test runs in its own process under ctest.
#pragma once

#include <gtest/gtest.h>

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

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override {
    gpu::ContextOptions options;
    options.validation = true;
    context_ = std::make_unique<gpu::Context>(options);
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
