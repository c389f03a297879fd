#include "engine/gpu/swapchain.h"

#include <algorithm>
#include <chrono>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"

namespace cellproj::gpu {

namespace {

constexpr std::chrono::seconds kWait{10};

bool isSrgb(VkFormat format) { return format == VK_FORMAT_B8G8R8A8_SRGB || format == VK_FORMAT_R8G8B8A8_SRGB; }

UniqueSemaphore makeSemaphore(VkDevice device) {
  auto info = vkStruct<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
  VkSemaphore semaphore = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateSemaphore(device, &info, nullptr, &semaphore));
  return UniqueSemaphore(device, semaphore);
}

}  // namespace

Swapchain::Swapchain(Context& context, uint32_t framebufferWidth, uint32_t framebufferHeight)
    : context_(context), commands_(context, "present"), fence_(context) {
  if (context.surface() == VK_NULL_HANDLE)
    throw GpuError("Swapchain", VK_ERROR_SURFACE_LOST_KHR, "the context was made without a surface");
  VkPhysicalDevice physical = context.physicalDevice();
  uint32_t count = 0;
  CELLPROJ_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, context.surface(), &count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(count);
  CELLPROJ_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, context.surface(), &count, formats.data()), VK_INCOMPLETE);
  formats.resize(count);
  auto blittable = [&](VkFormat format) {
    VkFormatProperties properties{};
    vkGetPhysicalDeviceFormatProperties(physical, format, &properties);
    return (properties.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT) != 0;
  };
  // An sRGB format first (the blit then encodes), else any the device can blit into.
  const VkSurfaceFormatKHR* chosen = nullptr;
  for (const VkSurfaceFormatKHR& f : formats)
    if (isSrgb(f.format) && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR && blittable(f.format)) chosen = &f;
  for (const VkSurfaceFormatKHR& f : formats)
    if (!chosen && blittable(f.format)) chosen = &f;
  if (!chosen)
    throw GpuError("vkGetPhysicalDeviceSurfaceFormatsKHR", VK_ERROR_FORMAT_NOT_SUPPORTED,
                   "the window offers no format the device can blit into");
  format_ = chosen->format;
  colorSpace_ = chosen->colorSpace;
  VkFormatProperties source{};
  vkGetPhysicalDeviceFormatProperties(physical, RenderTarget::kFormat, &source);
  if (!(source.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT))
    throw GpuError("vkGetPhysicalDeviceFormatProperties", VK_ERROR_FORMAT_NOT_SUPPORTED,
                   "the device cannot blit from an R32G32B32A32_SFLOAT target");
  filter_ = (source.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) ? VK_FILTER_LINEAR
                                                                                             : VK_FILTER_NEAREST;
  acquired_ = makeSemaphore(context.device());
  // The overlay pass: the blitted picture kept (LOAD), drawn over, left for
  // presentation. Its dependency orders the blit's write before the
  // overlay's colour reads and writes.
  VkAttachmentDescription attachment{};
  attachment.format = format_;
  attachment.samples = VK_SAMPLE_COUNT_1_BIT;
  attachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachment.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  attachment.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  VkAttachmentReference colour{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &colour;
  VkSubpassDependency dependency{};
  dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
  dependency.dstSubpass = 0;
  dependency.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependency.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependency.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependency.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  auto passInfo = vkStruct<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
  passInfo.attachmentCount = 1;
  passInfo.pAttachments = &attachment;
  passInfo.subpassCount = 1;
  passInfo.pSubpasses = &subpass;
  passInfo.dependencyCount = 1;
  passInfo.pDependencies = &dependency;
  VkRenderPass pass = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateRenderPass(context.device(), &passInfo, nullptr, &pass));
  overlayPass_ = UniqueRenderPass(context.device(), pass);
  create(framebufferWidth, framebufferHeight);
}

Swapchain::~Swapchain() {
  // The presentation engine may still read the last image.
  vkDeviceWaitIdle(context_.device());
}

void Swapchain::create(uint32_t width, uint32_t height) {
  VkDevice device = context_.device();
  vkDeviceWaitIdle(device);
  VkSurfaceCapabilitiesKHR caps{};
  CELLPROJ_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice(), context_.surface(), &caps));
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    throw GpuError("vkGetPhysicalDeviceSurfaceCapabilitiesKHR", VK_ERROR_FEATURE_NOT_PRESENT,
                   "the window's images cannot be blitted into (no TRANSFER_DST usage)");
  if (caps.currentExtent.width != UINT32_MAX) {
    extent_ = caps.currentExtent;
  } else {
    extent_.width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  UniqueSwapchain old = std::move(swapchain_);
  framebuffers_.clear();
  views_.clear();
  images_.clear();
  blitted_.clear();
  if (extent_.width == 0 || extent_.height == 0) return;  // minimised: made again when it has a size
  minImageCount_ = std::max(caps.minImageCount, 2u);
  uint32_t imageCount = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) imageCount = std::min(imageCount, caps.maxImageCount);
  VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & alpha))
    alpha = VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);  // lowest bit
  auto info = vkStruct<VkSwapchainCreateInfoKHR>(VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR);
  info.surface = context_.surface();
  info.minImageCount = imageCount;
  info.imageFormat = format_;
  info.imageColorSpace = colorSpace_;
  info.imageExtent = extent_;
  info.imageArrayLayers = 1;
  // Colour attachment too where the surface allows it: the overlay's pass.
  info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | (caps.supportedUsageFlags & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = alpha;
  info.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available
  info.clipped = VK_TRUE;
  info.oldSwapchain = old.get();
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateSwapchainKHR(device, &info, nullptr, &handle));
  swapchain_ = UniqueSwapchain(device, handle);
  old.reset();
  uint32_t count = 0;
  CELLPROJ_VK(vkGetSwapchainImagesKHR(device, handle, &count, nullptr));
  images_.resize(count);
  CELLPROJ_VK(vkGetSwapchainImagesKHR(device, handle, &count, images_.data()), VK_INCOMPLETE);
  images_.resize(count);
  for (uint32_t k = 0; k < count; ++k) blitted_.push_back(makeSemaphore(device));
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT)) return;  // no overlay
  for (VkImage image : images_) {
    views_.push_back(makeColorView(device, image, format_));
    VkImageView view = views_.back().get();
    auto fbInfo = vkStruct<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
    fbInfo.renderPass = overlayPass_.get();
    fbInfo.attachmentCount = 1;
    fbInfo.pAttachments = &view;
    fbInfo.width = extent_.width;
    fbInfo.height = extent_.height;
    fbInfo.layers = 1;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    CELLPROJ_VK(vkCreateFramebuffer(device, &fbInfo, nullptr, &framebuffer));
    framebuffers_.emplace_back(device, framebuffer);
  }
}

bool Swapchain::present(const RenderTarget& source, uint32_t framebufferWidth, uint32_t framebufferHeight,
                        const Overlay& overlay) {
  if (!swapchain_) {
    create(framebufferWidth, framebufferHeight);
    return false;
  }
  VkDevice device = context_.device();
  uint32_t index = 0;
  const VkResult acquired = vkAcquireNextImageKHR(device, swapchain_.get(), uint64_t(std::chrono::nanoseconds(kWait).count()),
                                                  acquired_.get(), VK_NULL_HANDLE, &index);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    create(framebufferWidth, framebufferHeight);
    return false;
  }
  CELLPROJ_VK(acquired, VK_SUBOPTIMAL_KHR);

  commands_.begin();
  commands_.targetBarrier(source, TargetLayout::ColorAttachment, TargetLayout::TransferSrc);
  VkImage image = images_[index];
  // The acquire semaphore's wait (at the blit stage) orders the layout
  // change after the presentation engine has let go of the image.
  commands_.imageBarrier(image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_BLIT_BIT,
                         VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkImageBlit region{};
  region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.srcOffsets[1] = {int32_t(source.width()), int32_t(source.height()), 1};
  region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.dstOffsets[1] = {int32_t(extent_.width), int32_t(extent_.height), 1};
  vkCmdBlitImage(commands_.handle(), source.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region, filter_);
  if (overlay && !framebuffers_.empty()) {
    commands_.imageBarrier(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                           VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                           VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                           VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    auto begin = vkStruct<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
    begin.renderPass = overlayPass_.get();
    begin.framebuffer = framebuffers_[index].get();
    begin.renderArea.extent = extent_;
    vkCmdBeginRenderPass(commands_.handle(), &begin, VK_SUBPASS_CONTENTS_INLINE);
    overlay(commands_.handle());
    vkCmdEndRenderPass(commands_.handle());  // leaves the image in PRESENT_SRC
  } else {
    // Presentation needs no destination stage: the semaphore orders it.
    commands_.imageBarrier(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                           VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE,
                           VK_ACCESS_2_NONE);
  }
  commands_.end();

  auto wait = vkStruct<VkSemaphoreSubmitInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO);
  wait.semaphore = acquired_.get();
  wait.stageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
  auto signal = vkStruct<VkSemaphoreSubmitInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO);
  signal.semaphore = blitted_[index].get();
  signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  auto bufferInfo = vkStruct<VkCommandBufferSubmitInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO);
  bufferInfo.commandBuffer = commands_.handle();
  auto submit = vkStruct<VkSubmitInfo2>(VK_STRUCTURE_TYPE_SUBMIT_INFO_2);
  submit.waitSemaphoreInfoCount = 1;
  submit.pWaitSemaphoreInfos = &wait;
  submit.commandBufferInfoCount = 1;
  submit.pCommandBufferInfos = &bufferInfo;
  submit.signalSemaphoreInfoCount = 1;
  submit.pSignalSemaphoreInfos = &signal;
  fence_.reset();
  context_.submit(submit, fence_.handle());
  fence_.markSubmitted();
  fence_.wait(kWait);

  VkSemaphore blitted = blitted_[index].get();
  VkSwapchainKHR swapchain = swapchain_.get();
  auto presentInfo = vkStruct<VkPresentInfoKHR>(VK_STRUCTURE_TYPE_PRESENT_INFO_KHR);
  presentInfo.waitSemaphoreCount = 1;
  presentInfo.pWaitSemaphores = &blitted;
  presentInfo.swapchainCount = 1;
  presentInfo.pSwapchains = &swapchain;
  presentInfo.pImageIndices = &index;
  const VkResult presented = context_.present(presentInfo);
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || acquired == VK_SUBOPTIMAL_KHR) {
    create(framebufferWidth, framebufferHeight);
    return presented != VK_ERROR_OUT_OF_DATE_KHR;
  }
  CELLPROJ_VK(presented);
  return true;
}

}  // namespace cellproj::gpu
