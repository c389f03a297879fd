// The render target: one RGBA32F colour image (VK_FORMAT_R32G32B32A32_SFLOAT,
// optimal tiling, device-local) of width x height pixels, usable as colour
// attachment (with blending), copy source (readback) and copy destination
// (clear). Colours are linear and premultiplied (DESIGN.md §5).
//
// Orientation. Image row 0 is the top of the picture (DESIGN.md §5), and
// cellproj's normalized device coordinates are DESIGN.md §5's (u, v):
//   x_ndc = -1 at the left edge, +1 at the right edge,
//   y_ndc = +1 at the top edge (row 0), -1 at the bottom edge,
// so pixel (column, row) has its centre at
//   x_ndc = 2 (column + 0.5) / width - 1,   y_ndc = 1 - 2 (row + 0.5) / height.
// This is done by the viewport viewport() returns (and CommandBuffer::
// beginRendering sets): x = 0, width = W, y = H, height = -H (a negative
// height flips y; Vulkan 1.1 core), depth range [0, 1]. Vulkan's framebuffer
// y runs down from row 0, which is also image memory row 0, so a readback
// (readback.h) needs no flip. A clip-from-world matrix therefore maps the
// camera's true_up to +y, as in OpenGL. Pipelines do not cull, so the
// winding that the flip reverses does not matter.
//
// Layout (VkImageLayout) is the caller's business, stated with
// CommandBuffer::targetBarrier(target, from, to) (command.h): no hidden
// transitions. A new target starts in TargetLayout::Undefined.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <string>

#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class Context;

// A linear, premultiplied colour: R, G, B, A.
using Rgba = std::array<float, 4>;

// The uses a render target is put to, each with its VkImageLayout.
enum class TargetLayout {
  Undefined,        // VK_IMAGE_LAYOUT_UNDEFINED: contents may be discarded
  TransferDst,      // TRANSFER_DST_OPTIMAL: CommandBuffer::clearTarget
  ColorAttachment,  // COLOR_ATTACHMENT_OPTIMAL: CommandBuffer::beginRendering
  TransferSrc,      // TRANSFER_SRC_OPTIMAL: copies to a Readback buffer
};

// A 2-D colour view of the whole of `image` (one level, one layer).
UniqueImageView makeColorView(VkDevice device, VkImage image, VkFormat format);

class RenderTarget {
 public:
  static constexpr VkFormat kFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  static constexpr uint32_t kBytesPerPixel = 16;  // 4 x float32: R, G, B, A

  // width, height >= 1 and within maxImageDimension2D (std::invalid_argument).
  RenderTarget(Context& context, uint32_t width, uint32_t height, std::string debugName = {});

  RenderTarget(RenderTarget&&) noexcept = default;
  RenderTarget& operator=(RenderTarget&& other) noexcept;

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  VkImage image() const { return image_.get(); }
  VkImageView view() const { return view_.get(); }
  // Bytes of a tightly packed copy of the whole target.
  VkDeviceSize byteSize() const { return VkDeviceSize(width_) * height_ * kBytesPerPixel; }

  // The whole target, oriented as the header comment says.
  VkViewport viewport() const;
  VkRect2D scissor() const;

 private:
  uint32_t width_, height_;
  UniqueMemory memory_;  // declared first: destroyed last
  UniqueImage image_;
  UniqueImageView view_;
};

}  // namespace cellproj::gpu
