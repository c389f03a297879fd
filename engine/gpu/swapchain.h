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
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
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
  bool present(const RenderTarget& source, uint32_t framebufferWidth, uint32_t framebufferHeight);

  VkFormat format() const { return format_; }
  VkExtent2D extent() const { return extent_; }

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
  UniqueSemaphore acquired_;
  CommandBuffer commands_;
  Fence fence_;
};

}  // namespace cellproj::gpu
