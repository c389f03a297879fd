#include "engine/gpu/command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/core/error.h"
#include "engine/gpu/buffer.h"
#include "engine/gpu/context.h"
#include "engine/gpu/descriptor.h"
#include "engine/gpu/error.h"
#include "engine/gpu/pipeline.h"

namespace cellproj::gpu {

namespace {

// What a target layout means for a barrier: the image layout, the stages
// that use it, the accesses that write in it (the first scope needs only
// those) and every access it allows (the second scope).
struct LayoutUse {
  VkImageLayout layout;
  VkPipelineStageFlags2 stages;
  VkAccessFlags2 writes;
  VkAccessFlags2 accesses;
};

LayoutUse layoutUse(TargetLayout layout) {
  switch (layout) {
    case TargetLayout::Undefined:
      return {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_ACCESS_2_NONE};
    case TargetLayout::TransferDst:
      return {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
              VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
    case TargetLayout::ColorAttachment:
      return {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
              VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
              VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT};
    case TargetLayout::TransferSrc:
      return {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE,
              VK_ACCESS_2_TRANSFER_READ_BIT};
  }
  return {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_ACCESS_2_NONE};
}

VkMemoryBarrier2 toBarrier(const MemoryDependency& dependency) {
  auto barrier = vkStruct<VkMemoryBarrier2>(VK_STRUCTURE_TYPE_MEMORY_BARRIER_2);
  barrier.srcStageMask = dependency.srcStages;
  barrier.srcAccessMask = dependency.srcAccess;
  barrier.dstStageMask = dependency.dstStages;
  barrier.dstAccessMask = dependency.dstAccess;
  return barrier;
}

}  // namespace

CommandBuffer::CommandBuffer(Context& context, std::string debugName) {
  auto poolInfo = vkStruct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  poolInfo.queueFamilyIndex = context.queueFamilyIndex();
  VkCommandPool pool = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateCommandPool(context.device(), &poolInfo, nullptr, &pool));
  pool_ = UniqueCommandPool(context.device(), pool);

  auto info = vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  info.commandPool = pool;
  info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  info.commandBufferCount = 1;
  CELLPROJ_VK(vkAllocateCommandBuffers(context.device(), &info, &buffer_));
  if (!debugName.empty()) context.setDebugName(VK_OBJECT_TYPE_COMMAND_BUFFER, uint64_t(buffer_), debugName);
}

void CommandBuffer::requireRecording(const char* what) const {
  if (!recording_) throw std::logic_error(concat("gpu::CommandBuffer::", what, " outside begin() .. end()"));
}

void CommandBuffer::begin() {
  if (recording_) throw std::logic_error("gpu::CommandBuffer::begin while recording");
  CELLPROJ_VK(vkResetCommandPool(pool_.device(), pool_.get(), 0));
  auto info = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CELLPROJ_VK(vkBeginCommandBuffer(buffer_, &info));
  recording_ = true;
}

void CommandBuffer::end() {
  requireRecording("end");
  recording_ = false;
  CELLPROJ_VK(vkEndCommandBuffer(buffer_));
}

void CommandBuffer::bindPipeline(const Pipeline& pipeline) {
  requireRecording("bindPipeline");
  vkCmdBindPipeline(buffer_, pipeline.bindPoint(), pipeline.handle());
}

void CommandBuffer::bindDescriptorSet(const Pipeline& pipeline, const DescriptorSet& set) {
  requireRecording("bindDescriptorSet");
  VkDescriptorSet handle = set.handle();
  vkCmdBindDescriptorSets(buffer_, pipeline.bindPoint(), pipeline.layout(), 0, 1, &handle, 0, nullptr);
}

void CommandBuffer::pushConstants(const Pipeline& pipeline, std::span<const std::byte> bytes, uint32_t offsetBytes) {
  requireRecording("pushConstants");
  if (offsetBytes > pipeline.pushConstantBytes() || bytes.size() > pipeline.pushConstantBytes() - offsetBytes)
    throw std::out_of_range(concat("gpu::CommandBuffer::pushConstants: bytes [", offsetBytes, ", ",
                                   offsetBytes + bytes.size(), ") of a range of ", pipeline.pushConstantBytes()));
  if (bytes.empty()) return;
  vkCmdPushConstants(buffer_, pipeline.layout(), pipeline.stages(), offsetBytes, uint32_t(bytes.size()),
                     bytes.data());
}

void CommandBuffer::dispatch(uint32_t groupsX, uint32_t groupsY, uint32_t groupsZ) {
  requireRecording("dispatch");
  vkCmdDispatch(buffer_, groupsX, groupsY, groupsZ);
}

void CommandBuffer::beginRendering(const RenderTarget& target, std::optional<Rgba> clearColor) {
  requireRecording("beginRendering");
  auto attachment = vkStruct<VkRenderingAttachmentInfo>(VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO);
  attachment.imageView = target.view();
  attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  attachment.loadOp = clearColor ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD;
  attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  if (clearColor)
    for (int channel = 0; channel < 4; ++channel) attachment.clearValue.color.float32[channel] = (*clearColor)[channel];
  auto info = vkStruct<VkRenderingInfo>(VK_STRUCTURE_TYPE_RENDERING_INFO);
  info.renderArea = target.scissor();
  info.layerCount = 1;
  info.colorAttachmentCount = 1;
  info.pColorAttachments = &attachment;
  vkCmdBeginRendering(buffer_, &info);
  setViewportAndScissor(target);
}

void CommandBuffer::endRendering() {
  requireRecording("endRendering");
  vkCmdEndRendering(buffer_);
}

void CommandBuffer::setViewportAndScissor(const RenderTarget& target) {
  requireRecording("setViewportAndScissor");
  const VkViewport viewport = target.viewport();
  const VkRect2D scissor = target.scissor();
  vkCmdSetViewport(buffer_, 0, 1, &viewport);
  vkCmdSetScissor(buffer_, 0, 1, &scissor);
}

void CommandBuffer::draw(uint32_t vertexCount, uint32_t firstVertex) {
  requireRecording("draw");
  vkCmdDraw(buffer_, vertexCount, 1, firstVertex, 0);
}

void CommandBuffer::drawIndirect(const Buffer& buffer, VkDeviceSize offsetBytes, uint32_t drawCount) {
  requireRecording("drawIndirect");
  vkCmdDrawIndirect(buffer_, buffer.handle(), offsetBytes, drawCount, uint32_t(sizeof(VkDrawIndirectCommand)));
}

void CommandBuffer::bindIndexBuffer(const Buffer& buffer, VkDeviceSize offsetBytes) {
  requireRecording("bindIndexBuffer");
  vkCmdBindIndexBuffer(buffer_, buffer.handle(), offsetBytes, VK_INDEX_TYPE_UINT32);
}

void CommandBuffer::drawIndexed(uint32_t indexCount, uint32_t firstIndex) {
  requireRecording("drawIndexed");
  vkCmdDrawIndexed(buffer_, indexCount, 1, firstIndex, 0, 0);
}

void CommandBuffer::drawIndexedIndirect(const Buffer& buffer, VkDeviceSize offsetBytes) {
  requireRecording("drawIndexedIndirect");
  vkCmdDrawIndexedIndirect(buffer_, buffer.handle(), offsetBytes, 1, uint32_t(sizeof(VkDrawIndexedIndirectCommand)));
}

void CommandBuffer::copyBuffer(const Buffer& source, const Buffer& destination, VkDeviceSize bytes,
                               VkDeviceSize sourceOffset, VkDeviceSize destinationOffset) {
  requireRecording("copyBuffer");
  const VkBufferCopy region{sourceOffset, destinationOffset, bytes};
  vkCmdCopyBuffer(buffer_, source.handle(), destination.handle(), 1, &region);
}

void CommandBuffer::fillBuffer(const Buffer& buffer, uint32_t value, VkDeviceSize offsetBytes, VkDeviceSize bytes) {
  requireRecording("fillBuffer");
  vkCmdFillBuffer(buffer_, buffer.handle(), offsetBytes, bytes, value);
}

void CommandBuffer::clearTarget(const RenderTarget& target, const Rgba& color) {
  requireRecording("clearTarget");
  VkClearColorValue value{};
  for (int channel = 0; channel < 4; ++channel) value.float32[channel] = color[channel];
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(buffer_, target.image(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &value, 1, &range);
}

void CommandBuffer::copyTargetToBuffer(const RenderTarget& target, const Buffer& destination,
                                       VkDeviceSize offsetBytes) {
  requireRecording("copyTargetToBuffer");
  VkBufferImageCopy region{};
  region.bufferOffset = offsetBytes;
  region.bufferRowLength = 0;  // tightly packed
  region.bufferImageHeight = 0;
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {target.width(), target.height(), 1};
  vkCmdCopyImageToBuffer(buffer_, target.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, destination.handle(), 1,
                         &region);
}

void CommandBuffer::barrier(const MemoryDependency& dependency) {
  barrier(std::initializer_list<MemoryDependency>{dependency});
}

void CommandBuffer::barrier(std::initializer_list<MemoryDependency> dependencies) {
  requireRecording("barrier");
  std::vector<VkMemoryBarrier2> barriers;
  for (const MemoryDependency& dependency : dependencies) barriers.push_back(toBarrier(dependency));
  auto info = vkStruct<VkDependencyInfo>(VK_STRUCTURE_TYPE_DEPENDENCY_INFO);
  info.memoryBarrierCount = uint32_t(barriers.size());
  info.pMemoryBarriers = barriers.data();
  vkCmdPipelineBarrier2(buffer_, &info);
}

void CommandBuffer::targetBarrier(const RenderTarget& target, TargetLayout from, TargetLayout to) {
  requireRecording("targetBarrier");
  if (to == TargetLayout::Undefined) throw std::invalid_argument("gpu::CommandBuffer::targetBarrier to Undefined");
  const LayoutUse before = layoutUse(from);
  const LayoutUse after = layoutUse(to);
  imageBarrier(target.image(), before.layout, after.layout, before.stages, before.writes, after.stages, after.accesses);
}

void CommandBuffer::imageBarrier(VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 srcStages,
                                 VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess) {
  requireRecording("imageBarrier");
  auto barrier = vkStruct<VkImageMemoryBarrier2>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2);
  barrier.srcStageMask = srcStages;
  barrier.srcAccessMask = srcAccess;
  barrier.dstStageMask = dstStages;
  barrier.dstAccessMask = dstAccess;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  auto info = vkStruct<VkDependencyInfo>(VK_STRUCTURE_TYPE_DEPENDENCY_INFO);
  info.imageMemoryBarrierCount = 1;
  info.pImageMemoryBarriers = &barrier;
  vkCmdPipelineBarrier2(buffer_, &info);
}

Fence::Fence(Context& context, bool signaled) {
  auto info = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  if (signaled) info.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  VkFence fence = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateFence(context.device(), &info, nullptr, &fence));
  fence_ = UniqueFence(context.device(), fence);
}

namespace {

// How long a fence that dies pending is waited for.
constexpr uint64_t kSettleTimeoutNs = 10'000'000'000;

// Before a fence that may be pending is destroyed: waits for it, and when it
// does not signal in time (a GPU hang, a timeout being unwound) leaks it
// rather than destroy it in use. Never throws.
void settle(UniqueFence& fence, bool submitted) noexcept {
  if (!fence || !submitted) return;
  VkFence handle = fence.get();
  if (vkWaitForFences(fence.device(), 1, &handle, VK_TRUE, kSettleTimeoutNs) != VK_SUCCESS) {
    std::fprintf(stderr, "cellproj gpu: a pending fence did not signal within %llu s; leaking it\n",
                 static_cast<unsigned long long>(kSettleTimeoutNs / 1'000'000'000));
    fence.release();
  }
}

}  // namespace

Fence::~Fence() { settle(fence_, submitted_); }

Fence::Fence(Fence&& other) noexcept
    : fence_(std::move(other.fence_)), submitted_(std::exchange(other.submitted_, false)) {}

Fence& Fence::operator=(Fence&& other) noexcept {
  if (this != &other) {
    settle(fence_, submitted_);
    fence_ = std::move(other.fence_);
    submitted_ = std::exchange(other.submitted_, false);
  }
  return *this;
}

bool Fence::signaled() const {
  const VkResult result = CELLPROJ_VK(vkGetFenceStatus(fence_.device(), fence_.get()), VK_NOT_READY);
  if (result == VK_SUCCESS) submitted_ = false;
  return result == VK_SUCCESS;
}

void Fence::wait(std::chrono::nanoseconds timeout) const {
  VkFence handle = fence_.get();
  const uint64_t nanoseconds = timeout.count() < 0 ? 0 : uint64_t(timeout.count());
  CELLPROJ_VK(vkWaitForFences(fence_.device(), 1, &handle, VK_TRUE, nanoseconds));
  submitted_ = false;
}

void Fence::wait() const {
  VkFence handle = fence_.get();
  constexpr uint64_t kSliceNs = 1'000'000'000;
  const auto start = std::chrono::steady_clock::now();
  const bool terminal = isatty(fileno(stderr)) != 0;
  bool reported = false;
  for (;;) {
    const VkResult result = vkWaitForFences(fence_.device(), 1, &handle, VK_TRUE, kSliceNs);
    if (result == VK_SUCCESS) break;
    if (result == VK_ERROR_DEVICE_LOST)
      throw GpuError("vkWaitForFences", result,
                     "the GPU device was lost (VK_ERROR_DEVICE_LOST) while its work ran; nothing it was doing "
                     "can finish (a driver reset or a crash; the system log may say which)");
    if (result != VK_TIMEOUT) CELLPROJ_VK(result);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (terminal && seconds >= 2.0) {
      std::fprintf(stderr, "\rcellproj: waiting for the GPU, %.0f s", seconds);
      reported = true;
    }
  }
  if (reported) std::fputc('\n', stderr);
  submitted_ = false;
}

void Fence::reset() {
  VkFence handle = fence_.get();
  CELLPROJ_VK(vkResetFences(fence_.device(), 1, &handle));
}

Fence submit(Context& context, const CommandBuffer& commands) {
  Fence fence(context);
  submit(context, commands, fence);
  return fence;
}

void submit(Context& context, const CommandBuffer& commands, Fence& fence) {
  if (commands.recording()) throw std::logic_error("gpu::submit of a command buffer still recording (call end())");
  fence.reset();
  auto bufferInfo = vkStruct<VkCommandBufferSubmitInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO);
  bufferInfo.commandBuffer = commands.handle();
  auto info = vkStruct<VkSubmitInfo2>(VK_STRUCTURE_TYPE_SUBMIT_INFO_2);
  info.commandBufferInfoCount = 1;
  info.pCommandBufferInfos = &bufferInfo;
  context.submit(info, fence.handle());
  fence.markSubmitted();
}

void submitAndWait(Context& context, const CommandBuffer& commands) {
  Fence fence = submit(context, commands);
  fence.wait();
}

}  // namespace cellproj::gpu
