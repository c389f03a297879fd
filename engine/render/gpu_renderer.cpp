#include "engine/render/gpu_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"
#include "engine/gpu/descriptor.h"
#include "engine/gpu/pipeline.h"
#include "engine/gpu/render_target.h"
#include "engine/gpu/timestamps.h"
#include "cell_overlay.h"
#include "transfer_eval.h"
#include "spirv/blend.frag.h"
#include "spirv/blend.vert.h"
#include "spirv/floor.frag.h"
#include "spirv/project_cells.comp.h"
#include "spirv/project_tetra.comp.h"
#include "spirv/scan.comp.h"

namespace cellproj {

namespace g = cellproj::glsl;

namespace {

// The status words of project_cells.comp and scan.comp (binding "Status").
struct Status {
  uint32_t overflowCells;
  uint32_t capacityTriangles;
  uint32_t droppedTriangles;
  uint32_t totalTriangles;
};

constexpr uint32_t kProjectGroup = 64;  // local_size_x of project_cells.comp

}  // namespace

glsl::TransferTable makeTransferTable(const std::vector<std::array<double, 5>>& rows, const std::string& sceneFile) {
  if (rows.empty() || rows.size() > size_t(g::kMaxTransferNodes))
    throw InputError(sceneFile, "key transfer.points",
                     concat("the GPU path takes 1 to ", g::kMaxTransferNodes, " points, not ", rows.size()));
  g::TransferTable table{};
  for (size_t k = 0; k < rows.size(); ++k) {
    table.nodes[k] = g::vec4(float(rows[k][1]), float(rows[k][2]), float(rows[k][3]), float(rows[k][4]));
    table.scalars[k / 4][k % 4] = float(rows[k][0]);
  }
  table.count = g::ivec4(int(rows.size()), 0, 0, 0);
  return table;
}

struct GpuRenderer::Impl {
  gpu::Context& context;
  CellFrameBuilder builder;
  CellFrame frame;
  int width, height;
  gpu::ComputePipeline project, projectTetra, scan;
  gpu::GraphicsPipeline blend, floor;
  gpu::Buffer points, pointTransfer, cells, counts, offsets, vertices, indices, transfer, status, indirect, image;
  gpu::RenderTarget target;
  gpu::DescriptorSet projectSet, projectTetraSet, scanSet, blendSet, floorSet;
  gpu::CommandBuffer commands;
  gpu::TimestampPool timestamps;
  uint32_t capacityTriangles;
  // Which projection shaders this frame needs (its records' types).
  bool hasTetra = false, hasOther = false;
  // Per sorted cell: the tetrahedra's triangle counts (known from their
  // arrows), and for a mesh of tetrahedra only, the offsets too: such a
  // frame needs neither the count pass nor the scan.
  std::vector<uint32_t> cpuCounts, cpuOffsets;
  uint32_t cpuTotal = 0;
  uint32_t lastIndexCount = 0;
  gpu::Rgba clearColor{0.0f, 0.0f, 0.0f, 0.0f};
  g::FrameConstants lastConstants{};

  Impl(gpu::Context& ctx, const Mesh& mesh, std::vector<double> scalar, const g::TransferTable& table, int w, int h,
       SubdivideMode mode)
      : context(ctx),
        builder(mesh, scalar, mode),
        width(w),
        height(h),
        project(ctx, {spirv_project_cells_comp, 9, sizeof(g::FrameConstants), "project_cells"}),
        projectTetra(ctx, {spirv_project_tetra_comp, 9, sizeof(g::FrameConstants), "project_tetra"}),
        scan(ctx, {spirv_scan_comp, 4, sizeof(uint32_t), "scan"}),
        blend(ctx, {spirv_blend_vert, spirv_blend_frag, 1, sizeof(g::FrameConstants), gpu::Blend::PremultipliedOver,
                    "blend"}),
        floor(ctx, {spirv_blend_vert, spirv_floor_frag, 1, sizeof(g::FrameConstants), gpu::Blend::PremultipliedOver,
                    "floor"}),
        points(ctx, gpu::BufferIntent::Upload, std::max<size_t>(16, mesh.pointCount() * sizeof(g::vec4)), "points"),
        pointTransfer(ctx, gpu::BufferIntent::Upload, std::max<size_t>(16, mesh.pointCount() * sizeof(g::vec4)),
                      "pointTransfer"),
        cells(ctx, gpu::BufferIntent::Upload, std::max<size_t>(48, mesh.cellCount() * sizeof(g::CellRecord)), "cells"),
        counts(ctx, gpu::BufferIntent::Upload, std::max<size_t>(4, mesh.cellCount() * 4), "counts"),
        offsets(ctx, gpu::BufferIntent::Upload, std::max<size_t>(4, mesh.cellCount() * 4), "offsets"),
        // A first guess of 4 triangles per cell (a tetrahedron's most); it
        // grows to what a frame needs (render()).
        vertices(ctx, gpu::BufferIntent::DeviceLocal,
                 std::max<size_t>(1, mesh.cellCount() * 4) * 3 * sizeof(g::RasterVertex), "vertices"),
        indices(ctx, gpu::BufferIntent::DeviceLocal, std::max<size_t>(1, mesh.cellCount() * 4) * 3 * sizeof(uint32_t),
                "indices"),
        transfer(ctx, gpu::BufferIntent::Upload, sizeof(g::TransferTable), "transfer"),
        status(ctx, gpu::BufferIntent::Upload, sizeof(Status), "status"),
        indirect(ctx, gpu::BufferIntent::DeviceLocal, sizeof(VkDrawIndexedIndirectCommand), "indirect"),
        image(ctx, gpu::BufferIntent::Readback, VkDeviceSize(w) * VkDeviceSize(h) * 16, "image"),
        target(ctx, uint32_t(w), uint32_t(h), "target"),
        projectSet(ctx, project.descriptorSetLayout()),
        projectTetraSet(ctx, projectTetra.descriptorSetLayout()),
        scanSet(ctx, scan.descriptorSetLayout()),
        blendSet(ctx, blend.descriptorSetLayout()),
        floorSet(ctx, floor.descriptorSetLayout()),
        commands(ctx, "frame"),
        timestamps(ctx, 4) {
    capacityTriangles = uint32_t(indices.size() / (3 * sizeof(uint32_t)));
    transfer.writeValues(std::span<const g::TransferTable>(&table, 1));
    std::vector<g::vec4> transferAtPoints(scalar.size());
    for (size_t k = 0; k < scalar.size(); ++k) transferAtPoints[k] = g::evaluateTransfer(table, float(scalar[k]));
    pointTransfer.writeValues(std::span<const g::vec4>(transferAtPoints));
    bindSets();
  }

  void bindSets() {
    projectSet.bindStorageBuffers({&points, &cells, &counts, &offsets, &vertices, &transfer, &status, &indices,
                                    &pointTransfer});
    projectTetraSet.bindStorageBuffers(
        {&points, &cells, &counts, &offsets, &vertices, &transfer, &status, &indices, &pointTransfer});
    scanSet.bindStorageBuffers({&counts, &offsets, &indirect, &status});
    blendSet.bindStorageBuffers({&vertices});
    floorSet.bindStorageBuffers({&vertices});
  }

  bool tetraOnly() const { return !hasOther; }

  // The per-record buffers hold this frame's pool (whole cells plus
  // tetrahedra), which subdivision may make larger than the mesh.
  void fitRecords(size_t records) {
    bool grown = cells.ensureSize(std::max<size_t>(1, records) * sizeof(g::CellRecord));
    grown |= counts.ensureSize(std::max<size_t>(1, records) * 4);
    grown |= offsets.ensureSize(std::max<size_t>(1, records) * 4);
    if (grown) bindSets();
  }

  // The CPU's share of the layout: the tetrahedra's counts (a class-2
  // tetrahedron has 4 triangles, the others 3), and without other cells
  // the offsets and the total as well.
  void layoutTetra() {
    const uint32_t cellCount = frame.constants.cellCount;
    cpuCounts.resize(cellCount);
    cpuOffsets.resize(tetraOnly() ? cellCount : 0);
    uint32_t running = 0;
    for (uint32_t k = 0; k < cellCount; ++k) {
      const g::uvec4& info = frame.cells[k].info;
      const uint32_t count = info.x == 4u ? uint32_t(g::tetraTriangleCount(info.w)) : 0u;
      cpuCounts[k] = count;
      if (tetraOnly()) {
        cpuOffsets[k] = running;
        running += count;
      }
    }
    cpuTotal = running;
  }

  void growTo(uint32_t triangles) {
    if (triangles <= capacityTriangles) return;
    // What this frame needs, and half as much again.
    const VkDeviceSize slots = VkDeviceSize(triangles) * 3 * 3 / 2;
    vertices.ensureSize(slots * sizeof(g::RasterVertex));
    indices.ensureSize(slots * sizeof(uint32_t));
    capacityTriangles = uint32_t(std::min(indices.size() / (3 * sizeof(uint32_t)),
                                          vertices.size() / (3 * sizeof(g::RasterVertex))));
    bindSets();
  }

  void recordFrame(bool readback) {
    const uint32_t cellCount = frame.constants.cellCount;
    const uint32_t groups = (cellCount + kProjectGroup - 1) / kProjectGroup;
    commands.begin();
    timestamps.reset(commands);
    g::FrameConstants constants = frame.constants;
    if (cellCount > 0 && !tetraOnly()) {
      timestamps.begin(commands, "count");
      constants.pass = 0;
      commands.bindPipeline(project);
      commands.bindDescriptorSet(project, projectSet);
      commands.pushConstants(project, constants);
      commands.dispatch(groups);
      timestamps.end(commands, "count");
      commands.barrier(gpu::kComputeWriteToComputeReadWrite);
      timestamps.begin(commands, "scan");
      commands.bindPipeline(scan);
      commands.bindDescriptorSet(scan, scanSet);
      commands.pushConstants(scan, cellCount);
      commands.dispatch(1);
      timestamps.end(commands, "scan");
      commands.barrier({gpu::kComputeWriteToComputeReadWrite, gpu::kComputeWriteToIndirectRead});
    }
    if (cellCount > 0) {
      timestamps.begin(commands, "write");
      constants.pass = 1;
      // Each shader projects the cells of its kind and skips the others;
      // both write at the same offsets (no barrier between them: they
      // touch disjoint cells).
      if (hasTetra) {
        commands.bindPipeline(projectTetra);
        commands.bindDescriptorSet(projectTetra, projectTetraSet);
        commands.pushConstants(projectTetra, constants);
        commands.dispatch(groups);
      }
      if (hasOther) {
        commands.bindPipeline(project);
        commands.bindDescriptorSet(project, projectSet);
        commands.pushConstants(project, constants);
        commands.dispatch(groups);
      }
      timestamps.end(commands, "write");
      commands.barrier({gpu::kComputeWriteToShaderRead, gpu::kComputeWriteToIndexRead});
    }
    commands.targetBarrier(target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
    timestamps.begin(commands, "raster");
    commands.beginRendering(target, clearColor);
    if (cellCount > 0) {
      commands.setViewportAndScissor(target);
      commands.bindPipeline(blend);
      commands.bindDescriptorSet(blend, blendSet);
      commands.pushConstants(blend, frame.constants);
      commands.bindIndexBuffer(indices);
      if (tetraOnly())
        commands.drawIndexed(3 * std::min(cpuTotal, capacityTriangles));
      else
        commands.drawIndexedIndirect(indirect);
    }
    commands.endRendering();
    timestamps.end(commands, "raster");
    if (readback) recordReadback();
    commands.barrier(gpu::kComputeWriteToHostRead);
    commands.end();
  }

  void recordReadback() {
    commands.targetBarrier(target, gpu::TargetLayout::ColorAttachment, gpu::TargetLayout::TransferSrc);
    commands.copyTargetToBuffer(target, image);
    commands.barrier(gpu::kTransferWriteToHostRead);
  }

  Image readImage() const {
    Image result(width, height);
    image.read(std::as_writable_bytes(std::span<glm::vec4>(result.pixels)));
    return result;
  }
};

GpuRenderer::GpuRenderer(gpu::Context& context, const Mesh& renderMesh, std::vector<double> scalar,
                         const glsl::TransferTable& transfer, int width, int height, SubdivideMode mode)
    : impl_(std::make_unique<Impl>(context, renderMesh, std::move(scalar), transfer, width, height, mode)) {}

GpuRenderer::~GpuRenderer() = default;

Image GpuRenderer::render(const Camera& camera, int colorMethod, bool readback, GpuFrameStats* stats,
                          GpuFrameTimings* timings) {
  Impl& m = *impl_;
  Timer total;
  m.builder.build(camera, colorMethod, &m.frame);
  Timer upload;
  const uint32_t cellCount = m.frame.constants.cellCount;
  m.hasOther = m.frame.otherCells > 0;
  m.hasTetra = m.frame.otherCells < cellCount;
  m.fitRecords(cellCount);
  m.layoutTetra();
  if (m.tetraOnly()) m.growTo(m.cpuTotal);
  m.points.writeValues(std::span<const g::vec4>(m.frame.points));
  if (cellCount > 0) {
    m.cells.writeValues(std::span<const g::CellRecord>(m.frame.cells));
    m.counts.writeValues(std::span<const uint32_t>(m.cpuCounts));
    if (m.tetraOnly()) m.offsets.writeValues(std::span<const uint32_t>(m.cpuOffsets));
  }
  const double uploadMs = upload.elapsedMs();
  double gpuMs = 0;
  Status result{};
  uint64_t regrown = 0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const Status reset{0, m.capacityTriangles, 0, 0};
    m.status.writeValues(std::span<const Status>(&reset, 1));
    m.recordFrame(readback);
    Timer gpuTimer;
    gpu::submitAndWait(m.context, m.commands);
    gpuMs = gpuTimer.elapsedMs();
    result = m.status.readValues<Status>(1)[0];
    if (m.tetraOnly()) result.totalTriangles = m.cpuTotal;
    if (result.droppedTriangles == 0) break;
    // The frame needed more triangles than the buffers hold: grow them and
    // draw it again.
    m.growTo(result.totalTriangles);
    ++regrown;
  }
  m.lastIndexCount = 3 * std::min(result.totalTriangles, m.capacityTriangles);
  m.lastConstants = m.frame.constants;
  if (stats) {
    stats->view = m.frame.view;
    stats->cells = m.builder.cellCount();
    stats->drawnCells = cellCount;
    stats->skippedNearPlane = m.frame.skippedNearPlane;
    stats->triangles = result.totalTriangles;
    stats->overflowCells = result.overflowCells;
    stats->regrownFrames += regrown;
  }
  if (timings) {
    timings->view = m.frame.viewMs;
    timings->sort = m.frame.sortMs;
    timings->upload = uploadMs;
    timings->gpu = gpuMs;
    timings->total = total.elapsedMs();
    timings->count = m.timestamps.milliseconds("count").value_or(0.0);
    timings->scan = m.timestamps.milliseconds("scan").value_or(0.0);
    timings->write = m.timestamps.milliseconds("write").value_or(0.0);
    timings->raster = m.timestamps.milliseconds("raster").value_or(0.0);
  }
  return readback ? m.readImage() : Image();
}

void GpuRenderer::setClearColor(const std::array<float, 4>& rgba) { impl_->clearColor = rgba; }

const gpu::RenderTarget& GpuRenderer::target() const { return impl_->target; }

Image GpuRenderer::renderFloor(bool readback, GpuFrameTimings* timings) {
  Impl& m = *impl_;
  Timer total;
  m.commands.begin();
  m.commands.targetBarrier(m.target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
  m.commands.beginRendering(m.target, m.clearColor);
  if (m.lastIndexCount > 0) {
    m.commands.setViewportAndScissor(m.target);
    m.commands.bindPipeline(m.floor);
    m.commands.bindDescriptorSet(m.floor, m.floorSet);
    m.commands.pushConstants(m.floor, m.lastConstants);
    m.commands.bindIndexBuffer(m.indices);
    m.commands.drawIndexed(m.lastIndexCount);
  }
  m.commands.endRendering();
  if (readback) m.recordReadback();
  m.commands.end();
  gpu::submitAndWait(m.context, m.commands);
  if (timings) {
    *timings = {};
    timings->gpu = timings->total = total.elapsedMs();
  }
  return readback ? m.readImage() : Image();
}

}  // namespace cellproj
