#include "engine/gpu/timestamps.h"

#include <algorithm>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"

namespace cellproj::gpu {

TimestampPool::TimestampPool(Context& context, uint32_t maxSpans)
    : maxSpans_(maxSpans), validBits_(context.timestampValidBits()), periodNs_(context.timestampPeriodNs()) {
  if (maxSpans == 0) throw std::invalid_argument("gpu::TimestampPool: maxSpans must be >= 1");
  if (validBits_ == 0) return;  // unsupported: no pool
  auto info = vkStruct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2 * maxSpans;
  VkQueryPool pool = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateQueryPool(context.device(), &info, nullptr, &pool));
  pool_ = UniqueQueryPool(context.device(), pool);
}

void TimestampPool::reset(CommandBuffer& commands) {
  spans_.clear();
  if (!supported()) return;
  vkCmdResetQueryPool(commands.handle(), pool_.get(), 0, 2 * maxSpans_);
}

void TimestampPool::begin(CommandBuffer& commands, std::string_view name) {
  if (std::any_of(spans_.begin(), spans_.end(), [&](const Span& span) { return span.name == name; }))
    throw std::logic_error(concat("gpu::TimestampPool: span \"", name, "\" begun twice since reset()"));
  if (spans_.size() >= maxSpans_)
    throw std::logic_error(concat("gpu::TimestampPool: more than ", maxSpans_, " spans (\"", name, "\")"));
  spans_.push_back({std::string(name), false});
  if (!supported()) return;
  vkCmdWriteTimestamp2(commands.handle(), VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool_.get(),
                       uint32_t(2 * (spans_.size() - 1)));
}

void TimestampPool::end(CommandBuffer& commands, std::string_view name) {
  auto span = std::find_if(spans_.begin(), spans_.end(), [&](const Span& s) { return s.name == name; });
  if (span == spans_.end() || span->ended)
    throw std::logic_error(concat("gpu::TimestampPool: end(\"", name, "\") without begin()"));
  span->ended = true;
  if (!supported()) return;
  vkCmdWriteTimestamp2(commands.handle(), VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool_.get(),
                       uint32_t(2 * (span - spans_.begin()) + 1));
}

std::vector<TimestampSpan> TimestampPool::read() const {
  std::vector<TimestampSpan> result;
  if (!supported()) return result;
  const uint64_t mask = validBits_ >= 64 ? ~uint64_t(0) : (uint64_t(1) << validBits_) - 1;
  for (size_t index = 0; index < spans_.size(); ++index) {
    if (!spans_[index].ended) continue;
    uint64_t ticks[2] = {0, 0};
    CELLPROJ_VK(vkGetQueryPoolResults(pool_.device(), pool_.get(), uint32_t(2 * index), 2, sizeof(ticks), ticks,
                                      sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    // Differences modulo 2^validBits: a counter that wrapped still gives the span.
    const uint64_t elapsed = ((ticks[1] & mask) - (ticks[0] & mask)) & mask;
    result.push_back({spans_[index].name, double(elapsed) * periodNs_ * 1e-6});
  }
  return result;
}

std::optional<double> TimestampPool::milliseconds(std::string_view name) const {
  for (const TimestampSpan& span : read())
    if (span.name == name) return span.milliseconds;
  return std::nullopt;
}

}  // namespace cellproj::gpu
