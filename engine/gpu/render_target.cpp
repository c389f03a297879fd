#include "engine/gpu/render_target.h"

#include <stdexcept>
#include <utility>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/memory.h"

namespace cellproj::gpu {

UniqueImageView makeColorView(VkDevice device, VkImage image, VkFormat format) {
  auto viewInfo = vkStruct<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
  viewInfo.image = image;
  viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
  viewInfo.format = format;
  viewInfo.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateImageView(device, &viewInfo, nullptr, &view));
  return UniqueImageView(device, view);
}

RenderTarget::RenderTarget(Context& context, uint32_t width, uint32_t height, std::string debugName)
    : width_(width), height_(height) {
  const uint32_t limit = context.limits().maxImageDimension2D;
  if (width == 0 || height == 0 || width > limit || height > limit)
    throw std::invalid_argument(concat("gpu::RenderTarget: ", width, " x ", height, " pixels; each side must be 1 to ",
                                       limit));
  VkDevice device = context.device();

  auto info = vkStruct<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = kFormat;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateImage(device, &info, nullptr, &image));
  image_ = UniqueImage(device, image);

  VkMemoryRequirements requirements{};
  vkGetImageMemoryRequirements(device, image, &requirements);
  memory_ = allocateMemory(context, requirements, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT).memory;
  CELLPROJ_VK(vkBindImageMemory(device, image, memory_.get(), 0));

  view_ = makeColorView(device, image, kFormat);
  VkImageView view = view_.get();

  if (!debugName.empty()) {
    context.setDebugName(VK_OBJECT_TYPE_IMAGE, uint64_t(image), debugName);
    context.setDebugName(VK_OBJECT_TYPE_IMAGE_VIEW, uint64_t(view), debugName);
  }
}

RenderTarget& RenderTarget::operator=(RenderTarget&& other) noexcept {
  if (this != &other) {
    view_.reset();  // view, then image, then memory
    image_.reset();
    memory_ = std::move(other.memory_);
    image_ = std::move(other.image_);
    view_ = std::move(other.view_);
    width_ = other.width_;
    height_ = other.height_;
  }
  return *this;
}

VkViewport RenderTarget::viewport() const {
  // Negative height: y_ndc = +1 lands on framebuffer y = 0 (row 0, the top).
  return VkViewport{0.0f, float(height_), float(width_), -float(height_), 0.0f, 1.0f};
}

VkRect2D RenderTarget::scissor() const { return VkRect2D{{0, 0}, {width_, height_}}; }

}  // namespace cellproj::gpu
