#include "engine/gpu/buffer.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/memory.h"

namespace cellproj::gpu {

namespace {

VkBufferUsageFlags usageFor(BufferIntent intent) {
  switch (intent) {
    case BufferIntent::DeviceLocal:
      return VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
             VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
             VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    case BufferIntent::Upload:
      return VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    case BufferIntent::Readback:
      return VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  }
  return 0;
}

}  // namespace

Buffer::Buffer(Context& context, BufferIntent intent, VkDeviceSize sizeBytes, std::string debugName)
    : context_(&context), intent_(intent), size_(sizeBytes), debugName_(std::move(debugName)) {
  if (sizeBytes == 0) throw std::invalid_argument("gpu::Buffer: size must be > 0 bytes");
  create();
}

Buffer::Buffer(Buffer&& other) noexcept
    : context_(other.context_),
      intent_(other.intent_),
      size_(other.size_),
      debugName_(std::move(other.debugName_)),
      memory_(std::move(other.memory_)),
      buffer_(std::move(other.buffer_)),
      mapped_(std::exchange(other.mapped_, nullptr)),
      coherent_(other.coherent_) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    buffer_.reset();  // the buffer before its memory
    memory_ = std::move(other.memory_);
    buffer_ = std::move(other.buffer_);
    context_ = other.context_;
    intent_ = other.intent_;
    size_ = other.size_;
    debugName_ = std::move(other.debugName_);
    mapped_ = std::exchange(other.mapped_, nullptr);
    coherent_ = other.coherent_;
  }
  return *this;
}

void Buffer::create() {
  buffer_.reset();
  memory_.reset();
  mapped_ = nullptr;

  auto info = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = size_;
  info.usage = usageFor(intent_);
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer handle = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateBuffer(context_->device(), &info, nullptr, &handle));
  buffer_ = UniqueBuffer(context_->device(), handle);

  VkMemoryRequirements requirements{};
  vkGetBufferMemoryRequirements(context_->device(), handle, &requirements);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (intent_) {
    case BufferIntent::DeviceLocal:
      preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case BufferIntent::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case BufferIntent::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  Allocation allocation = allocateMemory(*context_, requirements, required, preferred);
  memory_ = std::move(allocation.memory);
  coherent_ = (allocation.properties & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  CELLPROJ_VK(vkBindBufferMemory(context_->device(), handle, memory_.get(), 0));
  if (intent_ != BufferIntent::DeviceLocal) {
    void* pointer = nullptr;
    CELLPROJ_VK(vkMapMemory(context_->device(), memory_.get(), 0, VK_WHOLE_SIZE, 0, &pointer));
    mapped_ = static_cast<std::byte*>(pointer);
  }
  if (!debugName_.empty()) context_->setDebugName(VK_OBJECT_TYPE_BUFFER, uint64_t(handle), debugName_);
}

bool Buffer::ensureSize(VkDeviceSize minimumBytes) {
  if (minimumBytes <= size_) return false;
  size_ = std::max(minimumBytes + minimumBytes / 4, size_ + size_ / 2);
  create();
  return true;
}

void Buffer::checkHostRange(VkDeviceSize offsetBytes, size_t bytes) const {
  if (!mapped_) throw std::logic_error("gpu::Buffer: host access to a DeviceLocal buffer");
  if (offsetBytes > size_ || bytes > size_ - offsetBytes)
    throw std::out_of_range(concat("gpu::Buffer: host access to bytes [", offsetBytes, ", ", offsetBytes + bytes,
                                   ") of a buffer of ", size_));
}

void Buffer::write(std::span<const std::byte> bytes, VkDeviceSize offsetBytes) {
  checkHostRange(offsetBytes, bytes.size());
  if (!bytes.empty()) std::memcpy(mapped_ + offsetBytes, bytes.data(), bytes.size());
  if (!coherent_) {
    auto range = vkStruct<VkMappedMemoryRange>(VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE);
    range.memory = memory_.get();
    range.size = VK_WHOLE_SIZE;
    CELLPROJ_VK(vkFlushMappedMemoryRanges(context_->device(), 1, &range));
  }
}

void Buffer::read(std::span<std::byte> bytes, VkDeviceSize offsetBytes) const {
  checkHostRange(offsetBytes, bytes.size());
  if (!coherent_) {
    auto range = vkStruct<VkMappedMemoryRange>(VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE);
    range.memory = memory_.get();
    range.size = VK_WHOLE_SIZE;
    CELLPROJ_VK(vkInvalidateMappedMemoryRanges(context_->device(), 1, &range));
  }
  if (!bytes.empty()) std::memcpy(bytes.data(), mapped_ + offsetBytes, bytes.size());
}

}  // namespace cellproj::gpu
