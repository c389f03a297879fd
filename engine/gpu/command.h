// Command recording, submission and fences.
//
// Synchronization is stated by the code that knows why (STYLE.md point 5):
// CommandBuffer records exactly what it is told, and inserts no barrier of
// its own. Between commands that touch the same memory the caller records
// barrier(...) with one of the named dependencies below (or its own), and
// targetBarrier(...) for render-target layouts. Host writes to mapped
// buffers before a submission need nothing (vkQueueSubmit makes them
// visible); host reads after the fence need a dependency to HOST_READ
// recorded at the end of the command buffer (kTransferWriteToHostRead,
// kComputeWriteToHostRead).
//
// Lifetime: a submitted command buffer, and every buffer, target, pipeline
// and descriptor set it uses, must stay alive and unchanged until its fence
// has signaled; begin() on a command buffer whose last submission is still
// pending is an error the validation layer reports.
#pragma once

#include <vulkan/vulkan.h>

#include <chrono>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <type_traits>

#include "engine/gpu/handle.h"
#include "engine/gpu/render_target.h"

namespace cellproj::gpu {

class Buffer;
class Context;
class DescriptorSet;
class Pipeline;

// A global memory dependency (one VkMemoryBarrier2): everything the first
// scope wrote is visible to what the second scope reads or writes.
struct MemoryDependency {
  VkPipelineStageFlags2 srcStages;
  VkAccessFlags2 srcAccess;
  VkPipelineStageFlags2 dstStages;
  VkAccessFlags2 dstAccess;
};

// Compute shader storage writes -> vertex and fragment shader storage reads
// (compute stage output drawn by the raster pass).
inline constexpr MemoryDependency kComputeWriteToShaderRead{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
    VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT};
// Compute shader storage writes -> the draw-indirect command read.
inline constexpr MemoryDependency kComputeWriteToIndirectRead{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
    VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT, VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT};
// Compute shader storage writes -> the index fetch of a draw (indices
// written by a compute stage).
inline constexpr MemoryDependency kComputeWriteToIndexRead{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
    VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT};
// Compute writes -> a later dispatch's reads and writes (count, scan, write).
inline constexpr MemoryDependency kComputeWriteToComputeReadWrite{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT};
// Copies and fills -> compute shader storage reads and writes (uploaded
// input, cleared counters).
inline constexpr MemoryDependency kTransferWriteToComputeRead{
    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT};
// Copies and fills -> vertex and fragment shader storage reads.
inline constexpr MemoryDependency kTransferWriteToShaderRead{
    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
    VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT};
// Copies and fills -> later copies reading the same memory.
inline constexpr MemoryDependency kTransferWriteToTransferRead{
    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
    VK_ACCESS_2_TRANSFER_READ_BIT};
// Compute writes -> copies reading them (readback through a copy).
inline constexpr MemoryDependency kComputeWriteToTransferRead{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
// Copies -> host reads after the fence (Readback buffers).
inline constexpr MemoryDependency kTransferWriteToHostRead{
    VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
    VK_ACCESS_2_HOST_READ_BIT};
// Compute writes -> host reads after the fence (a shader writing a
// Readback buffer, status words).
inline constexpr MemoryDependency kComputeWriteToHostRead{
    VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
    VK_ACCESS_2_HOST_READ_BIT};
// Everything before -> everything after (setup code, one-shot transfers;
// too coarse for a frame).
inline constexpr MemoryDependency kAllCommands{
    VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_WRITE_BIT, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
    VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT};

// One primary command buffer with its own command pool. Not thread-safe.
// Recording calls outside begin() .. end() throw std::logic_error.
class CommandBuffer {
 public:
  explicit CommandBuffer(Context& context, std::string debugName = {});

  CommandBuffer(CommandBuffer&&) noexcept = default;
  CommandBuffer& operator=(CommandBuffer&&) noexcept = default;

  VkCommandBuffer handle() const { return buffer_; }
  bool recording() const { return recording_; }

  // Resets the pool (the previous recording is discarded) and begins a
  // one-time-submit recording. The previous submission must have completed.
  void begin();
  void end();

  // Pipelines and their resources. The descriptor set must have been made
  // for `pipeline`'s descriptor set layout (or an identical one).
  void bindPipeline(const Pipeline& pipeline);
  void bindDescriptorSet(const Pipeline& pipeline, const DescriptorSet& set);
  // bytes.size() + offsetBytes within the pipeline's push-constant range
  // (std::out_of_range), both multiples of 4.
  void pushConstants(const Pipeline& pipeline, std::span<const std::byte> bytes, uint32_t offsetBytes = 0);
  template <typename T>
  void pushConstants(const Pipeline& pipeline, const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    pushConstants(pipeline, std::span<const std::byte>(reinterpret_cast<const std::byte*>(&value), sizeof(T)), 0);
  }

  // Compute (outside rendering).
  void dispatch(uint32_t groupsX, uint32_t groupsY = 1, uint32_t groupsZ = 1);

  // Rendering into one target, which must be in TargetLayout::ColorAttachment.
  // clearColor: cleared at the start (load op CLEAR); none: the contents are
  // kept (load op LOAD). Sets viewport and scissor to the whole target with
  // cellproj's orientation (render_target.h).
  void beginRendering(const RenderTarget& target, std::optional<Rgba> clearColor = std::nullopt);
  void endRendering();
  void setViewportAndScissor(const RenderTarget& target);
  // Draws vertexCount vertices (a multiple of 3: triangle list) with
  // gl_VertexIndex = firstVertex, firstVertex + 1, ...
  void draw(uint32_t vertexCount, uint32_t firstVertex = 0);
  // drawCount VkDrawIndirectCommand records (16 bytes each) read from
  // `buffer` at offsetBytes (a multiple of 4); drawCount > 1 needs
  // OptionalFeatures::multiDrawIndirect.
  void drawIndirect(const Buffer& buffer, VkDeviceSize offsetBytes = 0, uint32_t drawCount = 1);
  // Indexed draws read 32-bit indices from the buffer bound here (made with
  // BufferIntent::DeviceLocal); gl_VertexIndex is the index.
  void bindIndexBuffer(const Buffer& buffer, VkDeviceSize offsetBytes = 0);
  void drawIndexed(uint32_t indexCount, uint32_t firstIndex = 0);
  // One VkDrawIndexedIndirectCommand (20 bytes) read from `buffer` at
  // offsetBytes (a multiple of 4).
  void drawIndexedIndirect(const Buffer& buffer, VkDeviceSize offsetBytes = 0);

  // Transfers (outside rendering).
  void copyBuffer(const Buffer& source, const Buffer& destination, VkDeviceSize bytes, VkDeviceSize sourceOffset = 0,
                  VkDeviceSize destinationOffset = 0);
  // Fills bytes [offset, offset + bytes) with the 32-bit word `value`
  // (offset and bytes multiples of 4; VK_WHOLE_SIZE: to the end).
  void fillBuffer(const Buffer& buffer, uint32_t value, VkDeviceSize offsetBytes = 0,
                  VkDeviceSize bytes = VK_WHOLE_SIZE);
  // The target must be in TargetLayout::TransferDst.
  void clearTarget(const RenderTarget& target, const Rgba& color);
  // Tightly packed RGBA32F rows, row 0 (the top) first, into `destination`
  // at offsetBytes; the target must be in TargetLayout::TransferSrc.
  void copyTargetToBuffer(const RenderTarget& target, const Buffer& destination, VkDeviceSize offsetBytes = 0);

  // Barriers: one vkCmdPipelineBarrier2 with the given global memory dependencies.
  void barrier(const MemoryDependency& dependency);
  void barrier(std::initializer_list<MemoryDependency> dependencies);
  // A layout transition of the target with the stages and accesses of both
  // uses (from == to is a plain execution and memory dependency).
  void targetBarrier(const RenderTarget& target, TargetLayout from, TargetLayout to);
  // A layout transition of a colour image that is not a RenderTarget (a
  // swapchain image), with both scopes stated.
  void imageBarrier(VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 srcStages,
                    VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess);

 private:
  void requireRecording(const char* what) const;

  UniqueCommandPool pool_;
  VkCommandBuffer buffer_ = VK_NULL_HANDLE;  // freed with the pool
  bool recording_ = false;
};

class Fence {
 public:
  explicit Fence(Context& context, bool signaled = false);
  // A fence of a submission still pending is waited for (up to 10 s) before
  // it is destroyed; one that does not signal by then is leaked, with a line
  // on stderr, rather than destroyed in use. Never throws.
  ~Fence();
  Fence(Fence&& other) noexcept;
  Fence& operator=(Fence&& other) noexcept;

  VkFence handle() const { return fence_.get(); }
  // Non-blocking.
  bool signaled() const;
  // Blocks until signaled; throws GpuError (VK_TIMEOUT, naming
  // vkWaitForFences) when that takes longer than `timeout`: a hang
  // detector, for waits that must be short.
  void wait(std::chrono::nanoseconds timeout) const;
  // Blocks until signaled however long the work takes (a frame of a large
  // mesh on a slow device is not a hang; a fixed 30 s once failed renders
  // on a loaded machine). From 2 s on, while stderr is a terminal, a line
  // there counts the seconds. Throws GpuError when the device is lost
  // (VK_ERROR_DEVICE_LOST), with a message that says so.
  void wait() const;
  void reset();

  // Marks the fence as handed to a queue submission (submit() does it).
  void markSubmitted() { submitted_ = true; }

 private:
  UniqueFence fence_;
  mutable bool submitted_ = false;  // pending as far as the host knows
};

// Submits the ended command buffer; returns a fence that signals when it
// has completed (for double buffering: keep it, wait for it before reusing
// the command buffer and its resources).
[[nodiscard]] Fence submit(Context& context, const CommandBuffer& commands);
// The same with a fence of the caller's, which is reset first (it must not
// be pending).
void submit(Context& context, const CommandBuffer& commands, Fence& fence);
// Submits and waits as long as the work takes (Fence::wait()).
void submitAndWait(Context& context, const CommandBuffer& commands);

}  // namespace cellproj::gpu
