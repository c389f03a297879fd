// GPU timestamps: named spans (begin/end points) in one query pool.
//
// Use, per command buffer: reset(cmd) before the first span (outside
// rendering), then begin(cmd, "compute") ... end(cmd, "compute") around the
// work, any number of distinct names up to the pool's capacity; after the
// submission's fence, read() gives each span in milliseconds (ticks times
// timestampPeriod). Both points are written at
// VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT: a span covers the commands between
// them, as far as a timestamp can tell (GPUs may overlap neighbouring work).
// Timestamps are for statistics and benchmarks, never for test verdicts
// (DESIGN.md §6).
//
// Where the queue has timestampValidBits == 0 the pool is unsupported():
// begin/end/reset record nothing and read() returns no spans.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class CommandBuffer;
class Context;

struct TimestampSpan {
  std::string name;
  double milliseconds = 0.0;  // >= 0
};

class TimestampPool {
 public:
  // Room for maxSpans spans (two queries each); maxSpans >= 1.
  TimestampPool(Context& context, uint32_t maxSpans);

  bool supported() const { return static_cast<bool>(pool_); }

  // Records the reset of every query and forgets the previous spans.
  void reset(CommandBuffer& commands);
  // A name begun twice since reset(), more spans than maxSpans, or end()
  // without begin() is std::logic_error.
  void begin(CommandBuffer& commands, std::string_view name);
  void end(CommandBuffer& commands, std::string_view name);

  // After the fence of the submission that recorded them: every span that
  // was ended, in the order of begin(). Blocks until the results are
  // available (they are, once the fence has signaled).
  std::vector<TimestampSpan> read() const;
  // One span of read(), or nothing when it was not recorded (or timestamps
  // are unsupported).
  std::optional<double> milliseconds(std::string_view name) const;

 private:
  struct Span {
    std::string name;
    bool ended = false;
  };

  uint32_t maxSpans_;
  uint32_t validBits_;
  double periodNs_;
  UniqueQueryPool pool_;
  std::vector<Span> spans_;  // query 2i = begin of span i, 2i+1 = its end
};

}  // namespace cellproj::gpu
