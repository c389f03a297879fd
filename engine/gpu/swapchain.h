// Presenting a render target in a window (DESIGN.md §2 step 6): the
// swapchain of the Context's surface (ContextOptions::createSurface; the
// window system itself is the caller's, cmd/view.cpp uses GLFW).
//
// Each present() acquires an image, blits the RGBA32F target into it
// (scaled to the window, linear filtering where the device filters 32-bit
// floats, converted to the swapchain's format: an sRGB format where the
// surface offers one, so the blit encodes linear colour to sRGB), presents
// it and waits for the blit: one frame in flight, as the renderer's own
// frame is synchronous. Synchronization: the acquire semaphore is waited by
// the blit's submission, whose fence present() waits for before returning,
// so one acquire semaphore suffices; the semaphore the presentation waits
// for is one per swapchain image, reused only when that image is acquired
// again.
//
// An overlay (cmd/view.cpp's panel) may draw over the blitted picture: a
// render pass over the swapchain image (loadOp LOAD, ending in
// PRESENT_SRC), which present() begins after the blit and in which the
// overlay records its draws. A render pass rather than dynamic rendering,
// because Dear ImGui 1.86's Vulkan backend (Debian 12's) takes one.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/gpu/command.h"
#include "engine/gpu/handle.h"
#include "engine/gpu/render_target.h"

namespace cellproj::gpu {

class Context;

class Swapchain {
 public:
  // framebufferWidth x framebufferHeight: the window's size in pixels now
  // (used where the surface leaves the extent to the application).
  // Throws GpuError when the surface offers no usable format or the device
  // cannot blit the target into it.
  Swapchain(Context& context, uint32_t framebufferWidth, uint32_t framebufferHeight);
  ~Swapchain();

  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  // Shows `source`, which is in TargetLayout::ColorAttachment with no work
  // pending on it, and leaves it in TargetLayout::TransferSrc. Returns false
  // when nothing was shown because the swapchain no longer matched the
  // surface (a resized or minimised window): it has been made again at the
  // given size, and the caller simply goes on.
  // `overlay`, when given, records draws into the overlay pass (subpass 0)
  // over the blitted image.
  using Overlay = std::function<void(VkCommandBuffer)>;
  bool present(const RenderTarget& source, uint32_t framebufferWidth, uint32_t framebufferHeight,
               const Overlay& overlay = {});

  VkFormat format() const { return format_; }
  VkExtent2D extent() const { return extent_; }
  // The overlay's render pass: one colour attachment of format(), for the
  // life of the swapchain.
  VkRenderPass overlayPass() const { return overlayPass_.get(); }
  // Images of the swapchain now, and the fewest the surface allows (what
  // an overlay's own per-image resources need to know).
  uint32_t imageCount() const { return uint32_t(images_.size()); }
  uint32_t minImageCount() const { return minImageCount_; }

 private:
  void create(uint32_t width, uint32_t height);

  Context& context_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkColorSpaceKHR colorSpace_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  VkFilter filter_ = VK_FILTER_NEAREST;
  VkExtent2D extent_{0, 0};
  UniqueSwapchain swapchain_;
  std::vector<VkImage> images_;           // owned by the swapchain
  std::vector<UniqueSemaphore> blitted_;  // per image: the blit is done, present may read it
  std::vector<UniqueImageView> views_;    // per image, for its framebuffer
  std::vector<UniqueFramebuffer> framebuffers_;  // per image: the overlay pass over it
  UniqueRenderPass overlayPass_;
  uint32_t minImageCount_ = 2;
  UniqueSemaphore acquired_;
  CommandBuffer commands_;
  Fence fence_;
};

}  // namespace cellproj::gpu
