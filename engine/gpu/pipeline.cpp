#include "engine/gpu/pipeline.h"

#include <stdexcept>
#include <vector>

#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/render_target.h"

namespace cellproj::gpu {

namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;

UniqueShaderModule makeShaderModule(Context& context, std::span<const uint32_t> spirv, const char* stage) {
  if (spirv.empty() || spirv[0] != kSpirvMagic)
    throw std::invalid_argument(concat("gpu pipeline: the ", stage, " shader is not SPIR-V (", spirv.size(),
                                       " words, no magic number)"));
  auto info = vkStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  info.codeSize = spirv.size_bytes();
  info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateShaderModule(context.device(), &info, nullptr, &module));
  return UniqueShaderModule(context.device(), module);
}

VkPipelineShaderStageCreateInfo stageInfo(VkShaderStageFlagBits stage, const UniqueShaderModule& module) {
  auto info = vkStruct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
  info.stage = stage;
  info.module = module.get();
  info.pName = "main";
  return info;
}

// Specialization constant_id i = constants[i] (32 bits each); entries
// must outlive the returned info, which is empty for no constants.
VkSpecializationInfo specializationInfo(std::span<const int32_t> constants,
                                        std::vector<VkSpecializationMapEntry>& entries) {
  entries.clear();
  for (uint32_t k = 0; k < constants.size(); ++k)
    entries.push_back({k, uint32_t(k * sizeof(int32_t)), sizeof(int32_t)});
  VkSpecializationInfo specialization{};
  specialization.mapEntryCount = uint32_t(entries.size());
  specialization.pMapEntries = entries.data();
  specialization.dataSize = constants.size_bytes();
  specialization.pData = constants.data();
  return specialization;
}

}  // namespace

Pipeline::Pipeline(Context& context, uint32_t storageBufferCount, uint32_t pushConstantBytes,
                   VkShaderStageFlags stages, VkPipelineBindPoint bindPoint)
    : bindPoint_(bindPoint),
      stages_(stages),
      pushConstantBytes_(pushConstantBytes),
      setLayout_(context, storageBufferCount, stages) {
  const uint32_t limit = context.limits().maxPushConstantsSize;
  if (pushConstantBytes % 4 != 0 || pushConstantBytes > limit)
    throw std::invalid_argument(concat("gpu pipeline: ", pushConstantBytes,
                                       " push-constant bytes; must be a multiple of 4 and at most ", limit));
  VkPushConstantRange range{stages, 0, pushConstantBytes};
  VkDescriptorSetLayout setLayout = setLayout_.handle();
  auto info = vkStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  info.setLayoutCount = 1;
  info.pSetLayouts = &setLayout;
  info.pushConstantRangeCount = pushConstantBytes > 0 ? 1 : 0;
  info.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreatePipelineLayout(context.device(), &info, nullptr, &layout));
  layout_ = UniquePipelineLayout(context.device(), layout);
}

ComputePipeline::ComputePipeline(Context& context, const ComputePipelineDesc& desc)
    : Pipeline(context, desc.storageBufferCount, desc.pushConstantBytes, VK_SHADER_STAGE_COMPUTE_BIT,
               VK_PIPELINE_BIND_POINT_COMPUTE) {
  UniqueShaderModule module = makeShaderModule(context, desc.spirv, "compute");
  auto info = vkStruct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
  info.stage = stageInfo(VK_SHADER_STAGE_COMPUTE_BIT, module);
  std::vector<VkSpecializationMapEntry> entries;
  const VkSpecializationInfo specialization = specializationInfo(desc.constants, entries);
  if (!entries.empty()) info.stage.pSpecializationInfo = &specialization;
  info.layout = layout();
  VkPipeline pipeline = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateComputePipelines(context.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  setPipeline(UniquePipeline(context.device(), pipeline));
  if (!desc.debugName.empty()) context.setDebugName(VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline), desc.debugName);
}

GraphicsPipeline::GraphicsPipeline(Context& context, const GraphicsPipelineDesc& desc)
    : Pipeline(context, desc.storageBufferCount, desc.pushConstantBytes,
               VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, VK_PIPELINE_BIND_POINT_GRAPHICS),
      blend_(desc.blend) {
  UniqueShaderModule vertex = makeShaderModule(context, desc.vertexSpirv, "vertex");
  UniqueShaderModule fragment = makeShaderModule(context, desc.fragmentSpirv, "fragment");
  VkPipelineShaderStageCreateInfo stages[] = {stageInfo(VK_SHADER_STAGE_VERTEX_BIT, vertex),
                                              stageInfo(VK_SHADER_STAGE_FRAGMENT_BIT, fragment)};
  std::vector<VkSpecializationMapEntry> entries;
  const VkSpecializationInfo specialization = specializationInfo(desc.constants, entries);
  if (!entries.empty()) {
    stages[0].pSpecializationInfo = &specialization;
    stages[1].pSpecializationInfo = &specialization;
  }

  auto vertexInput = vkStruct<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
  auto assembly = vkStruct<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
  assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  auto viewport = vkStruct<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
  viewport.viewportCount = 1;  // dynamic
  viewport.scissorCount = 1;   // dynamic
  auto raster = vkStruct<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  auto multisample = vkStruct<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  auto depth = vkStruct<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
  depth.depthTestEnable = VK_FALSE;
  depth.depthWriteEnable = VK_FALSE;

  VkPipelineColorBlendAttachmentState attachment{};
  attachment.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (desc.blend == Blend::PremultipliedOver) {
    attachment.blendEnable = VK_TRUE;
    attachment.srcColorBlendFactor = VK_BLEND_FACTOR_ONE;
    attachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.colorBlendOp = VK_BLEND_OP_ADD;
    attachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    attachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  auto blend = vkStruct<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
  blend.attachmentCount = 1;
  blend.pAttachments = &attachment;

  const VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  auto dynamic = vkStruct<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamicStates;

  const VkFormat colorFormat = RenderTarget::kFormat;
  auto rendering = vkStruct<VkPipelineRenderingCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO);
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachmentFormats = &colorFormat;

  auto info = vkStruct<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
  info.pNext = &rendering;
  info.stageCount = 2;
  info.pStages = stages;
  info.pVertexInputState = &vertexInput;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = layout();
  VkPipeline pipeline = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateGraphicsPipelines(context.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  setPipeline(UniquePipeline(context.device(), pipeline));
  if (!desc.debugName.empty()) context.setDebugName(VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline), desc.debugName);
}

}  // namespace cellproj::gpu
