#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"
#include "engine/gpu/timestamps.h"
#include "gpu/gpu_test_support.h"

namespace cellproj {
namespace {

class GpuTimestamps : public testing::GpuTest {};

TEST_F(GpuTimestamps, SpansAreNonNegativeOrReportedUnsupported) {
  gpu::Buffer buffer(context(), gpu::BufferIntent::DeviceLocal, 1 << 20, "filled");
  gpu::TimestampPool timestamps(context(), 4);
  gpu::CommandBuffer commands(context());
  commands.begin();
  timestamps.reset(commands);
  timestamps.begin(commands, "fill");
  commands.fillBuffer(buffer, 7u);
  timestamps.end(commands, "fill");
  timestamps.begin(commands, "empty");
  timestamps.end(commands, "empty");
  // Misuse is a logic error and records nothing.
  EXPECT_THROW(timestamps.end(commands, "never begun"), std::logic_error);
  EXPECT_THROW(timestamps.begin(commands, "fill"), std::logic_error);  // begun twice
  timestamps.begin(commands, "third");
  timestamps.begin(commands, "fourth");
  EXPECT_THROW(timestamps.begin(commands, "fifth"), std::logic_error);  // over capacity (4)
  timestamps.end(commands, "third");
  timestamps.end(commands, "fourth");
  commands.end();
  gpu::submitAndWait(context(), commands);

  if (!timestamps.supported()) {
    EXPECT_EQ(context().timestampValidBits(), 0u);
    EXPECT_TRUE(timestamps.read().empty());
    GTEST_SKIP() << context().deviceName() << " has no timestamps (timestampValidBits 0)";
  }
  const std::vector<gpu::TimestampSpan> spans = timestamps.read();
  ASSERT_EQ(spans.size(), 4u);
  EXPECT_EQ(spans[0].name, "fill");
  EXPECT_EQ(spans[1].name, "empty");
  for (const gpu::TimestampSpan& span : spans) {
    EXPECT_GE(span.milliseconds, 0.0) << span.name;
    std::printf("timestamp span %s: %.4f ms (timestampValidBits %u, period %g ns)\n", span.name.c_str(),
                span.milliseconds, context().timestampValidBits(), double(context().timestampPeriodNs()));
  }
  EXPECT_TRUE(timestamps.milliseconds("fill").has_value());
  EXPECT_FALSE(timestamps.milliseconds("absent").has_value());
}

}  // namespace
}  // namespace cellproj
