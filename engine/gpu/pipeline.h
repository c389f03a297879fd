// Pipelines from SPIR-V words (compiled at build time: cmake/Shaders.cmake).
//
// Every pipeline has (set 0) a descriptor set layout of N storage buffers,
// binding i = buffer i (descriptor.h), and at most one push-constant range
// of pushConstantBytes bytes at offset 0 (a multiple of 4, at most
// maxPushConstantsSize: 128 on lavapipe, 128 is the Vulkan minimum),
// visible to every stage of the pipeline. Shader entry points are "main".
// Pipelines are immutable once made; destroy them only when no pending
// submission uses them.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "engine/gpu/descriptor.h"
#include "engine/gpu/handle.h"

namespace cellproj::gpu {

class Context;

// What a pipeline has in common: layout, descriptor set layout, push constants.
class Pipeline {
 public:
  VkPipeline handle() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkPipelineBindPoint bindPoint() const { return bindPoint_; }
  // Compute; or vertex | fragment.
  VkShaderStageFlags stages() const { return stages_; }
  uint32_t pushConstantBytes() const { return pushConstantBytes_; }
  // Make DescriptorSets for this pipeline from it.
  const DescriptorSetLayout& descriptorSetLayout() const { return setLayout_; }

 protected:
  Pipeline(Context& context, uint32_t storageBufferCount, uint32_t pushConstantBytes, VkShaderStageFlags stages,
           VkPipelineBindPoint bindPoint);
  Pipeline(Pipeline&&) noexcept = default;
  Pipeline& operator=(Pipeline&&) noexcept = default;
  ~Pipeline() = default;
  void setPipeline(UniquePipeline pipeline) { pipeline_ = std::move(pipeline); }

 private:
  VkPipelineBindPoint bindPoint_;
  VkShaderStageFlags stages_;
  uint32_t pushConstantBytes_;
  DescriptorSetLayout setLayout_;
  UniquePipelineLayout layout_;
  UniquePipeline pipeline_;  // last: destroyed first
};

struct ComputePipelineDesc {
  std::span<const uint32_t> spirv{};  // a compute shader
  uint32_t storageBufferCount = 0;
  uint32_t pushConstantBytes = 0;
  std::string debugName{};  // names the pipeline in validation messages
  // Specialization constants as GraphicsPipelineDesc's.
  std::span<const int32_t> constants{};
};

class ComputePipeline : public Pipeline {
 public:
  // Throws std::invalid_argument for SPIR-V that is empty or lacks the magic
  // number, or a bad push-constant size; GpuError when Vulkan refuses.
  ComputePipeline(Context& context, const ComputePipelineDesc& desc);
};

// Colour blending of the one attachment.
enum class Blend {
  // Premultiplied back-to-front "over" (DESIGN.md §1, the paper's
  // equation (1)): colour = src * 1 + dst * (1 - src.a), and alpha likewise.
  // Draw back to front: Vulkan blends primitives in submission order.
  PremultipliedOver,
  // The fragment's output replaces the pixel.
  Off,
};

struct GraphicsPipelineDesc {
  // No vertex input: the vertex shader reads a storage buffer by
  // gl_VertexIndex. Triangle list, no culling, no depth test, one
  // RenderTarget::kFormat colour attachment (dynamic rendering), dynamic
  // viewport and scissor.
  std::span<const uint32_t> vertexSpirv{};
  std::span<const uint32_t> fragmentSpirv{};
  uint32_t storageBufferCount = 0;  // visible to the vertex and fragment stages
  uint32_t pushConstantBytes = 0;   // visible to the vertex and fragment stages
  Blend blend = Blend::PremultipliedOver;
  // Both stages' specialization constants: constant_id i = word i (a
  // 32-bit int, or a float's bits), so that a pipeline holds only the code
  // its constants select. A stage ignores the ids it does not declare.
  std::span<const int32_t> constants{};
  std::string debugName{};
};

class GraphicsPipeline : public Pipeline {
 public:
  // Throws as ComputePipeline does.
  GraphicsPipeline(Context& context, const GraphicsPipelineDesc& desc);
  Blend blend() const { return blend_; }

 private:
  Blend blend_;
};

}  // namespace cellproj::gpu
