#include "engine/render/gpu_renderer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <chrono>
#include <cstring>

#include "engine/core/error.h"
#include "engine/core/timer.h"
#include "engine/gpu/buffer.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"
#include "engine/gpu/descriptor.h"
#include "engine/gpu/error.h"
#include "engine/gpu/pipeline.h"
#include "engine/gpu/render_target.h"
#include "engine/gpu/timestamps.h"
#include "cell_overlay.h"
#include "cell_walk.h"
#include "raster_bindings.h"
#include "walk_bindings.h"
#include "preintegration.h"
#include "transfer_eval.h"
#include "spirv/blend.frag.h"
#include "spirv/blend.vert.h"
#include "spirv/floor.frag.h"
#include "spirv/preintegrate.comp.h"
#include "spirv/project_cells.comp.h"
#include "spirv/project_hex.comp.h"
#include "spirv/project_hex_count.comp.h"
#include "spirv/project_tetra.comp.h"
#include "spirv/project_tetra_faces.comp.h"
#include "spirv/scan.comp.h"
#include "spirv/walk.frag.h"
#include "spirv/walk_cells.comp.h"
#include "spirv/walk.vert.h"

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

constexpr uint32_t kProjectGroup = 64;  // local_size_x of the project_*.comp shaders

// blend.vert/frag, walk.vert/frag and floor.frag: raster_bindings.h. The projection
// shaders: project_output.h's 10 bindings; preintegrate.comp: the transfer
// table and its output.
constexpr uint32_t kBlendBindings = uint32_t(g::kRasterBindingCount);
constexpr uint32_t kProjectBindings = 10;
constexpr uint32_t kPreintegrateBindings = 2;
constexpr uint32_t kPreintegrateGroup = 64;  // local_size_x of preintegrate.comp
constexpr uint32_t kWalkGroup = 64;          // local_size_x of walk_cells.comp

// The preintegration table's axes for this data: its scalar range, and the
// longest segment one cell can hold.
g::PreintegrationAxes preintegrationAxesFor(const std::vector<double>& scalar, const Mesh& mesh) {
  // Finite values only: points of cells left out for a NaN scalar keep it.
  FiniteRange range = finiteRange(scalar);
  if (range.empty()) range = {0.0, 1.0};
  const double low = range.low, high = range.high;
  return g::preintegrationAxes(float(low), float(high), float(mesh.longestCellDiagonal()));
}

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

// A run of consecutive drawn cells that one raster pipeline draws: its
// first drawn cell, whether its cells are the frame's per-pixel group
// (GpuRenderer::Impl::groupMethod), whether all are tetrahedra (the walk's
// tetrahedra-only pipeline then draws them), and on a frame the CPU laid
// out its triangles.
struct RasterRun {
  uint32_t firstCell = 0;
  bool exact = false, tetraOnly = true;
  uint32_t firstTriangle = 0, triangles = 0;
};

// What one frame in flight owns: everything the CPU writes for it (so the
// CPU can fill one slot while the GPU reads the other), its descriptor
// sets, commands, timestamps and fence, and what finish() reports.
struct FrameSlot {
  gpu::Buffer points, cells, counts, offsets, status, drawn;
  // The runs' first cells, for scan.comp's draw commands.
  gpu::Buffer runStarts;
  // The per-pixel methods': per drawn cell where its walk entry begins
  // (walk_cells.comp).
  gpu::Buffer walkOffsets;
  // The projection shaders' set (all three take the same buffers), the
  // scan's and walk_cells.comp's.
  gpu::DescriptorSet projectSet, scanSet, walkSet;
  // The raster pass's: its vertex stage reads this slot's points and
  // records (walk_gather.h).
  gpu::DescriptorSet blendSet;
  gpu::CommandBuffer commands;
  gpu::TimestampPool timestamps;
  gpu::Fence fence;
  bool pending = false;
  bool readback = false;
  bool tetraOnly = false;
  // The drawn cells per group (0: the per-vertex method's, 1: the per-pixel
  // method's) and projection class (ProjectClass), listed in that order
  // after the drawn order (FrameConstants.listFirst): group * 3 + class.
  std::array<uint32_t, 6> classCounts{};
  // The raster pass's draws in order, and what the frame's groups draw with.
  std::vector<RasterRun> runs;
  std::array<int, 2> groupMethod{};
  AutoColorChoice autoColor;  // color = auto's choice; empty otherwise
  // The CPU laid the frame out (offsets, total): no cell of the per-vertex
  // group needs the count pass (tetrahedra's counts follow from their
  // arrows, front faces' from the record); no count pass.
  bool cpuLaidOut = false;
  uint32_t cellCount = 0, cpuTotal = 0;
  g::FrameConstants constants{};
  FrameViewStats view;
  uint64_t clippedNearPlane = 0, culledNearPlane = 0, sortEdges = 0, cycleBreaks = 0, gapEdges = 0, exteriorFragments = 0;
  uint64_t tetrahedralizedCells = 0, sortedCells = 0;
  uint32_t sortPasses = 0;
  double viewMs = 0, sortMs = 0, uploadMs = 0;
  CellFrame::SortParts sortParts;
  Timer started;    // build start
  Timer submitted;  // submission

  FrameSlot(gpu::Context& ctx, const Mesh& mesh, const gpu::DescriptorSetLayout& projectLayout,
            const gpu::ComputePipeline& scan, const gpu::DescriptorSetLayout& walkSetLayout,
            const gpu::GraphicsPipeline& raster, int index)
      : points(ctx, gpu::BufferIntent::Upload, std::max<size_t>(16, mesh.pointCount() * sizeof(g::vec4)),
               concat("points", index)),
        cells(ctx, gpu::BufferIntent::Upload, std::max<size_t>(48, mesh.cellCount() * sizeof(g::CellRecord)),
              concat("cells", index)),
        counts(ctx, gpu::BufferIntent::Upload, std::max<size_t>(4, mesh.cellCount() * 4), concat("counts", index)),
        offsets(ctx, gpu::BufferIntent::Upload, std::max<size_t>(4, mesh.cellCount() * 4), concat("offsets", index)),
        status(ctx, gpu::BufferIntent::Upload, sizeof(Status), concat("status", index)),
        drawn(ctx, gpu::BufferIntent::Upload, std::max<size_t>(8, mesh.cellCount() * 8), concat("drawn", index)),
        runStarts(ctx, gpu::BufferIntent::Upload, 64, concat("runStarts", index)),
        walkOffsets(ctx, gpu::BufferIntent::Upload, 4, concat("walkOffsets", index)),
        projectSet(ctx, projectLayout),
        scanSet(ctx, scan.descriptorSetLayout()),
        walkSet(ctx, walkSetLayout),
        blendSet(ctx, raster.descriptorSetLayout()),
        commands(ctx, concat("frame", index)),
        timestamps(ctx, 4),
        fence(ctx) {}
};

struct GpuRenderer::Impl {
  gpu::Context& context;
  CellFrameBuilder builder;
  CellFrame frame;
  // color = auto: the per-cell choice (auto_color.h), its bound, and per
  // drawn cell 1 where pixel-exact draws it.
  AutoColor autoColor;
  double maxError = 1e-3;
  std::vector<uint8_t> exactOf;
  AutoColorChoice autoChoice;
  int width, height;
  // The projection shaders, one per ProjectClass (project_tetra,
  // project_hex, project_cells): a pipeline per colour method
  // (specialization constant 0) and pass (constant 1: 0 counts, 1 writes),
  // made when a frame first needs it, for the raster stages' reason below
  // (project_output.h). Their sets are made from projectLayout, which each
  // of them defines identically.
  static constexpr size_t kColorMethods = std::size(Methods<ColorMethod>::entries);
  gpu::DescriptorSetLayout projectLayout;
  std::array<std::array<std::array<std::unique_ptr<gpu::ComputePipeline>, 2>, kColorMethods>, 3> projects;
  gpu::ComputePipeline scan;
  // The per-pixel methods' cell part of the walk's inputs, once per drawn
  // cell (walk_cells.comp), into walkEntries (shared by the slots, as the
  // vertices are): a pipeline for the other cells and one for the
  // tetrahedra (specialization constant 0 = 1), made when a per-pixel frame
  // first needs it. Their sets are made from walkSetLayout, which both
  // define identically.
  gpu::DescriptorSetLayout walkSetLayout;
  std::array<std::unique_ptr<gpu::ComputePipeline>, 2> walkPipelines;
  // The raster pass: a pipeline per colour method (specialization
  // constant 0) and per tetrahedra-only frame or not (constant 1), made
  // when a frame first draws with it, so that the fragment stage holds only
  // that code (lavapipe runs every side of a branch its lanes might take:
  // the cell walk's code alone tripled thick-exact's raster time). The
  // per-vertex methods draw with blend.vert/frag, the per-pixel ones with
  // walk.vert/frag. The sets are made from floor's layout, which is defined
  // identically.
  std::array<std::array<std::unique_ptr<gpu::GraphicsPipeline>, 2>, kColorMethods> blends;
  // The raster and projection stages' constants: their two, then the
  // transfer function's (transfer_table.h's ids), these filled once from
  // the table.
  std::array<int32_t, size_t(g::kBlendConstants)> transferConstants{};
  gpu::GraphicsPipeline floor;
  // Shared by the slots: the GPU's own output (frames run one after the
  // other on the queue: each begins with a barrier on everything before),
  // and what never changes.
  gpu::Buffer pointTransfer, vertices, indices, transfer, indirect, image;
  // The zoo's split table (splitTableWords), for the fragments' cell walk.
  gpu::Buffer splits;
  gpu::Buffer walkEntries;
  // color = preintegrated: the table (its axes, then its entries), built on
  // the device by preintegrate.comp before the first frame that reads it.
  gpu::ComputePipeline preintegrate;
  gpu::Buffer preintegration;
  g::PreintegrationAxes preintegrationAxes;
  bool preintegrationBuilt = false;
  gpu::RenderTarget target;
  gpu::DescriptorSet floorSet;
  gpu::CommandBuffer floorCommands;
  // Frames alternate between the slots, so with both pending the older is
  // the one submit() fills next.
  std::array<std::unique_ptr<FrameSlot>, 2> slots;
  int nextSlot = 0;
  uint32_t capacityTriangles;
  // Per sorted cell, from the tetrahedra's triangle counts (known from
  // their arrows): for a frame of tetrahedra only, the offsets (it needs
  // neither the count pass nor the scan); otherwise the counts, which the
  // count pass completes for the other cells.
  std::vector<uint32_t> cpuLayout;
  // The per-pixel methods': per drawn cell where its walk entry begins (in
  // vec4s), and their total.
  std::vector<uint32_t> walkLayout;
  uint32_t walkTotal = 0;
  // The transfer function at the frame's near-plane crossings (its points
  // past the mesh's meshPoints), and the table it is evaluated from.
  std::vector<g::vec4> crossingTransfer;
  size_t meshPoints = 0;
  g::TransferTable table{};
  // layoutOnCpu's: per drawn cell its ProjectClass, and the class lists.
  std::vector<uint8_t> classOf;
  std::vector<uint32_t> classLists;
  std::vector<uint32_t> runStartValues;
  uint32_t lastIndexCount = 0;
  gpu::Rgba clearColor{0.0f, 0.0f, 0.0f, 0.0f};
  g::FrameConstants lastConstants{};

  Impl(gpu::Context& ctx, const Mesh& mesh, std::vector<double> scalar, const g::TransferTable& table, int w, int h,
       SubdivideMode mode, SortMode sort, double warpTolerance)
      : context(ctx),
        builder(mesh, scalar, mode, sort, warpTolerance),
        autoColor(table),
        width(w),
        height(h),
        projectLayout(ctx, kProjectBindings, VK_SHADER_STAGE_COMPUTE_BIT),
        scan(ctx, {spirv_scan_comp, 5, 2 * sizeof(uint32_t), "scan"}),
        walkSetLayout(ctx, uint32_t(g::kWalkBindingCount), VK_SHADER_STAGE_COMPUTE_BIT),
        floor(ctx, {spirv_blend_vert, spirv_floor_frag, kBlendBindings, sizeof(g::FrameConstants), gpu::Blend::PremultipliedOver,
                    {}, "floor"}),
        pointTransfer(ctx, gpu::BufferIntent::Upload, std::max<size_t>(16, mesh.pointCount() * sizeof(g::vec4)),
                      "pointTransfer"),
        // A first guess of 4 triangles per cell (a tetrahedron's most); it
        // grows to what a frame needs.
        vertices(ctx, gpu::BufferIntent::DeviceLocal,
                 std::max<size_t>(1, mesh.cellCount() * 4) * 3 * sizeof(g::RasterVertex), "vertices"),
        indices(ctx, gpu::BufferIntent::DeviceLocal, std::max<size_t>(1, mesh.cellCount() * 4) * 3 * sizeof(uint32_t),
                "indices"),
        transfer(ctx, gpu::BufferIntent::Upload, sizeof(g::TransferTable), "transfer"),
        indirect(ctx, gpu::BufferIntent::DeviceLocal, 16 * sizeof(VkDrawIndexedIndirectCommand), "indirect"),
        image(ctx, gpu::BufferIntent::Readback, VkDeviceSize(w) * VkDeviceSize(h) * 16, "image"),
        splits(ctx, gpu::BufferIntent::Upload, size_t(g::kSplitEntries) * g::kSplitEntryWords * sizeof(uint32_t),
               "splits"),
        walkEntries(ctx, gpu::BufferIntent::DeviceLocal, 16, "walkEntries"),
        preintegrate(ctx, {spirv_preintegrate_comp, kPreintegrateBindings, sizeof(g::PreintegrationAxes), "preintegrate"}),
        preintegration(ctx, gpu::BufferIntent::DeviceLocal, sizeof(g::vec4) * (1 + size_t(g::kPreintegratedEntries)),
                       "preintegration"),
        preintegrationAxes(preintegrationAxesFor(scalar, mesh)),
        target(ctx, uint32_t(w), uint32_t(h), "target"),
        floorSet(ctx, floor.descriptorSetLayout()),
        floorCommands(ctx, "floor") {
    meshPoints = mesh.pointCount();
    this->table = table;
    for (int k = 0; k < 2; ++k)
      slots[k] = std::make_unique<FrameSlot>(ctx, mesh, projectLayout, scan, walkSetLayout, floor, k);
    const std::vector<uint32_t> splitWords = splitTableWords();
    splits.writeValues(std::span<const uint32_t>(splitWords));
    capacityTriangles = uint32_t(indices.size() / (3 * sizeof(uint32_t)));
    transfer.writeValues(std::span<const g::TransferTable>(&table, 1));
    transferConstants[g::kTransferCountConstant] = table.count.x;
    for (int k = 0; k < g::kMaxTransferNodes; ++k) {
      for (int c = 0; c < 4; ++c)
        transferConstants[size_t(g::kTransferNodeConstants + 4 * k + c)] = std::bit_cast<int32_t>(table.nodes[k][c]);
      transferConstants[size_t(g::kTransferScalarConstants + k)] = std::bit_cast<int32_t>(table.scalars[k / 4][k % 4]);
    }
    std::vector<g::vec4> transferAtPoints(scalar.size());
    for (size_t k = 0; k < scalar.size(); ++k) transferAtPoints[k] = g::evaluateTransfer(table, float(scalar[k]));
    std::vector<float> pointTau(scalar.size());
    for (size_t k = 0; k < scalar.size(); ++k) pointTau[k] = transferAtPoints[k].w;
    builder.setPointExtinction(std::move(pointTau));
    builder.setMaxError(maxError);
    pointTransfer.writeValues(std::span<const g::vec4>(transferAtPoints));
    for (auto& slot : slots) bindSets(*slot);
    bindRasterSets();
  }

  ~Impl() {
    // Buffers may not be destroyed under a pending frame, however long it
    // takes. A lost device finishes nothing: its fences' own destructors
    // then leak them.
    for (auto& slot : slots) {
      if (!slot->pending) continue;
      try {
        slot->fence.wait();
      } catch (const gpu::GpuError&) {
      }
    }
  }

  // The floor pass's set (kBlendBindings; floor.frag reads none of the
  // walk's buffers, which stand in for the slot's), again whenever a buffer
  // grows.
  void bindRasterSets() { bindRasterSet(floorSet, splits, splits, splits); }

  // The raster pass's buffers by raster_bindings.h's names; points, cells
  // and walk offsets: the frame slot's.
  void bindRasterSet(gpu::DescriptorSet& set, const gpu::Buffer& points, const gpu::Buffer& cells,
                     const gpu::Buffer& walkOffsets) {
    set.bindStorageBuffer(g::kRasterVertices, vertices);
    set.bindStorageBuffer(g::kRasterPreintegration, preintegration);
    set.bindStorageBuffer(g::kRasterPoints, points);
    set.bindStorageBuffer(g::kRasterCells, cells);
    set.bindStorageBuffer(g::kRasterSplits, splits);
    set.bindStorageBuffer(g::kRasterWalkOffsets, walkOffsets);
    set.bindStorageBuffer(g::kRasterWalkEntries, walkEntries);
  }

  void bindSets(FrameSlot& slot) {
    slot.projectSet.bindStorageBuffers({&slot.points, &slot.cells, &slot.counts, &slot.offsets, &vertices, &transfer,
                                        &slot.status, &indices, &pointTransfer, &slot.drawn});
    slot.scanSet.bindStorageBuffers({&slot.counts, &slot.offsets, &indirect, &slot.status, &slot.runStarts});
    // walk_bindings.h's order.
    slot.walkSet.bindStorageBuffers({&slot.points, &slot.cells, &slot.drawn, &splits, &slot.walkOffsets, &walkEntries});
    bindRasterSet(slot.blendSet, slot.points, slot.cells, slot.walkOffsets);
  }

  bool anyPending() const { return slots[0]->pending || slots[1]->pending; }
  // The oldest pending slot, or -1.
  int oldestPending() const {
    if (slots[0]->pending && slots[1]->pending) return nextSlot;
    return slots[0]->pending ? 0 : slots[1]->pending ? 1 : -1;
  }

  // The slot's per-record buffers hold its frame's pool (whole cells plus
  // tetrahedra), which subdivision may make larger than the mesh: all
  // records, and per drawn cell its index, count and offset. The slot is
  // not pending.
  void fitRecords(FrameSlot& slot, size_t points, size_t records, size_t drawnCells) {
    bool grown = slot.points.ensureSize(std::max<size_t>(16, points * sizeof(g::vec4)));
    grown |= slot.cells.ensureSize(std::max<size_t>(1, records) * sizeof(g::CellRecord));
    grown |= slot.drawn.ensureSize(std::max<size_t>(1, drawnCells) * 8);  // the order, then the class lists
    grown |= slot.counts.ensureSize(std::max<size_t>(1, drawnCells) * 4);
    grown |= slot.offsets.ensureSize(std::max<size_t>(1, drawnCells) * 4);
    if (grown) bindSets(slot);
  }

  // The CPU's share of the layout (cpuLayout): a tetrahedron's triangles
  // follow from its arrows (class 2 has 4, the others 3), and the
  // per-pixel group's from their front faces (cell_overlay.h
  // recordFrontTriangles). exact: per drawn cell whether it is of the
  // per-pixel group (empty: every cell is of `perPixel`'s). Fills the
  // slot's class counts and runs and whether the CPU laid it out: then
  // cpuLayout holds the offsets and the total is returned; otherwise it
  // holds the counts the count pass completes.
  uint32_t layoutOnCpu(bool perPixel, const std::vector<uint8_t>& exact, FrameSlot* slot) {
    const uint32_t cellCount = frame.constants.cellCount;
    cpuLayout.resize(cellCount);
    classOf.resize(cellCount);
    std::array<uint32_t, 6> counts{};
    walkLayout.resize(cellCount);
    uint64_t walkRunning = 0;
    slot->runs.clear();
    // The records' classes and triangle counts are bytes the builder made
    // in record order: here, in drawn order, a record's 64 bytes would be
    // a cache miss a cell (the per-pixel group's counts still read them).
    for (uint32_t k = 0; k < cellCount; ++k) {
      const uint32_t r = frame.drawn[k];
      const bool group = exact.empty() ? perPixel : exact[k] != 0;
      cpuLayout[k] = group ? uint32_t(g::recordFrontTriangles(frame.records[r].info)) : frame.tetTriangles[r];
      if (group) {
        walkLayout[k] = uint32_t(walkRunning);
        walkRunning += g::walkEntryVec4s(frame.records[r].info.x);
      }
      const ProjectClass c = frame.classes[r];
      const uint8_t list = uint8_t((group ? 3 : 0) + int(c));
      classOf[k] = list;
      ++counts[list];
      // The per-pixel group's tetrahedra get runs of their own, which the
      // tetrahedra-only walk pipeline draws (shell, auto at 1e-3: 4,073 ->
      // 4,429 draws, raster 228 -> 202 ms).
      const bool tetra = c == ProjectClass::Tetra;
      if (slot->runs.empty() || slot->runs.back().exact != group ||
          (group && slot->runs.back().tetraOnly != tetra))
        slot->runs.push_back({k, group, tetra, 0, 0});
      slot->runs.back().tetraOnly &= tetra;
    }
    // The class lists: each list's drawn positions in drawn order.
    classLists.resize(cellCount);
    std::array<uint32_t, 6> next{};
    for (size_t list = 1; list < next.size(); ++list) next[list] = next[list - 1] + counts[list - 1];
    for (uint32_t k = 0; k < cellCount; ++k) classLists[next[classOf[k]]++] = k;
    slot->classCounts = counts;
    CELLPROJ_CHECK(walkRunning < (uint64_t(1) << 32) / sizeof(g::vec4), "too many cells for one frame's walk entries: ",
                   walkRunning);
    walkTotal = uint32_t(walkRunning);
    slot->cpuLaidOut = counts[size_t(ProjectClass::HexByClass)] + counts[size_t(ProjectClass::General)] == 0;
    if (!slot->cpuLaidOut) return 0;
    uint32_t running = 0;
    size_t run = 0;
    for (uint32_t k = 0; k < cellCount; ++k) {
      if (run < slot->runs.size() && slot->runs[run].firstCell == k) slot->runs[run++].firstTriangle = running;
      const uint32_t count = cpuLayout[k];
      cpuLayout[k] = running;
      running += count;
    }
    for (size_t r = 0; r < slot->runs.size(); ++r)
      slot->runs[r].triangles =
          (r + 1 < slot->runs.size() ? slot->runs[r + 1].firstTriangle : running) - slot->runs[r].firstTriangle;
    return running;
  }

  // Grows the shared output buffers; waits for every pending frame first.
  void growTo(uint32_t triangles) {
    if (triangles <= capacityTriangles) return;
    if (anyPending()) context.waitIdle();
    // What this frame needs, and half as much again.
    const VkDeviceSize count = VkDeviceSize(triangles) * 3 * 3 / 2;
    vertices.ensureSize(count * sizeof(g::RasterVertex));
    indices.ensureSize(count * sizeof(uint32_t));
    capacityTriangles = uint32_t(
        std::min(indices.size() / (3 * sizeof(uint32_t)), vertices.size() / (3 * sizeof(g::RasterVertex))));
    for (auto& slot : slots) bindSets(*slot);
    bindRasterSets();
  }

  // Sizes the slot's run starts and the shared draw commands for its runs
  // (growing the commands waits for every pending frame first).
  void fitRuns(FrameSlot& slot) {
    const size_t runs = std::max<size_t>(1, slot.runs.size());
    if (slot.runStarts.ensureSize(runs * sizeof(uint32_t))) bindSets(slot);
    const VkDeviceSize bytes = runs * sizeof(VkDrawIndexedIndirectCommand);
    if (bytes <= indirect.size()) return;
    if (anyPending()) context.waitIdle();
    indirect.ensureSize(bytes * 3 / 2);
    for (auto& other : slots) bindSets(*other);
  }

  // Sizes walkEntries for walkTotal and the slot's offsets for its cells
  // (growing the shared entries waits for every pending frame first).
  void fitWalk(FrameSlot& slot) {
    if (slot.walkOffsets.ensureSize(std::max<size_t>(1, slot.cellCount) * sizeof(uint32_t))) bindSets(slot);
    const VkDeviceSize bytes = std::max<VkDeviceSize>(1, walkTotal) * sizeof(g::vec4);
    if (bytes <= walkEntries.size()) return;
    if (anyPending()) context.waitIdle();
    walkEntries.ensureSize(bytes * 3 / 2);
    for (auto& s : slots) bindSets(*s);
    bindRasterSets();
  }

  const gpu::ComputePipeline& walkPipeline(bool tetraOnly) {
    auto& pipeline = walkPipelines[tetraOnly ? 1 : 0];
    if (!pipeline) {
      static constexpr std::array<int32_t, 1> kTetraOnly{1};
      pipeline = std::make_unique<gpu::ComputePipeline>(
          context, gpu::ComputePipelineDesc{spirv_walk_cells_comp, uint32_t(g::kWalkBindingCount),
                                            sizeof(g::FrameConstants), tetraOnly ? "walk_cells tetra" : "walk_cells",
                                            tetraOnly ? std::span<const int32_t>(kTetraOnly) : std::span<const int32_t>()});
    }
    return *pipeline;
  }

  const gpu::ComputePipeline& projectPipeline(ProjectClass c, int method, int pass) {
    CELLPROJ_CHECK(method >= 0 && size_t(method) < projects[0].size() && (pass == 0 || pass == 1),
                   "colour method or pass out of range");
    auto& pipeline = projects[size_t(c)][size_t(method)][size_t(pass)];
    if (!pipeline) {
      std::array<int32_t, size_t(g::kBlendConstants)> constants = transferConstants;
      constants[0] = method;
      constants[1] = pass;
      static constexpr const char* kNames[] = {"project_tetra", "project_hex", "project_cells"};
      // project_hex's passes, and project_tetra's per-vertex and per-pixel
      // methods, are two shaders each (include/project_hex.h and
      // project_tetra.h say why).
      const bool perPixel = g::colorPerPixel(method);
      const std::span<const uint32_t> spirv =
          c == ProjectClass::Tetra ? (perPixel ? std::span<const uint32_t>(spirv_project_tetra_faces_comp)
                                               : std::span<const uint32_t>(spirv_project_tetra_comp))
          : c == ProjectClass::HexByClass ? (pass == 0 ? std::span<const uint32_t>(spirv_project_hex_count_comp)
                                                       : std::span<const uint32_t>(spirv_project_hex_comp))
                                          : std::span<const uint32_t>(spirv_project_cells_comp);
      pipeline = std::make_unique<gpu::ComputePipeline>(
          context, gpu::ComputePipelineDesc{spirv, kProjectBindings, sizeof(g::FrameConstants),
                                            concat(kNames[size_t(c)], " ", method, " pass ", pass), constants});
    }
    return *pipeline;
  }

  const gpu::GraphicsPipeline& blendPipeline(int method, bool tetraOnly) {
    CELLPROJ_CHECK(method >= 0 && size_t(method) < blends.size(), "colour method out of range");
    auto& pipeline = blends[size_t(method)][tetraOnly ? 1 : 0];
    if (!pipeline) {
      std::array<int32_t, size_t(g::kBlendConstants)> constants = transferConstants;
      constants[0] = method;
      constants[1] = tetraOnly ? 1 : 0;
      // The per-pixel methods' stages carry the walk's attributes; the
      // others' do without (blend.vert says why).
      const bool perPixel = g::colorPerPixel(method);
      pipeline = std::make_unique<gpu::GraphicsPipeline>(
          context, gpu::GraphicsPipelineDesc{perPixel ? std::span<const uint32_t>(spirv_walk_vert)
                                                      : std::span<const uint32_t>(spirv_blend_vert),
                                             perPixel ? std::span<const uint32_t>(spirv_walk_frag)
                                                      : std::span<const uint32_t>(spirv_blend_frag),
                                             kBlendBindings,
                                             sizeof(g::FrameConstants), gpu::Blend::PremultipliedOver, constants,
                                             concat("blend ", method, tetraOnly ? " tetra" : "")});
    }
    return *pipeline;
  }

  void recordFrame(FrameSlot& slot) {
    gpu::CommandBuffer& commands = slot.commands;
    gpu::TimestampPool& timestamps = slot.timestamps;
    const uint32_t cellCount = slot.cellCount;
    commands.begin();
    // The previous frame (the other slot) may still run: everything it
    // does (its raster reads of the shared vertices, its writes of the
    // target) comes before this frame's writes.
    commands.barrier(gpu::kAllCommands);
    timestamps.reset(commands);
    g::FrameConstants constants = slot.constants;
    // One dispatch per class of cells, each over its list (projection
    // classes never share a SIMD group).
    const auto dispatchClass = [&](int group, ProjectClass c, int pass) {
      const size_t list = size_t(3 * group) + size_t(c);
      const uint32_t listed = slot.classCounts[list];
      if (listed == 0) return;
      const gpu::ComputePipeline& pipeline = projectPipeline(c, slot.groupMethod[size_t(group)], pass);
      constants.colorMethod = slot.groupMethod[size_t(group)];
      constants.listFirst = 0;
      for (size_t before = 0; before < list; ++before) constants.listFirst += slot.classCounts[before];
      constants.listCount = listed;
      commands.bindPipeline(pipeline);
      commands.bindDescriptorSet(pipeline, slot.projectSet);
      commands.pushConstants(pipeline, constants);
      commands.dispatch((listed + kProjectGroup - 1) / kProjectGroup);
    };
    if (cellCount > 0 && !slot.cpuLaidOut) {
      timestamps.begin(commands, "count");
      dispatchClass(0, ProjectClass::HexByClass, 0);
      dispatchClass(0, ProjectClass::General, 0);
      timestamps.end(commands, "count");
      commands.barrier(gpu::kComputeWriteToComputeReadWrite);
      timestamps.begin(commands, "scan");
      commands.bindPipeline(scan);
      commands.bindDescriptorSet(scan, slot.scanSet);
      const std::array<uint32_t, 2> scanConstants{cellCount, uint32_t(slot.runs.size())};
      commands.pushConstants(scan, scanConstants);
      commands.dispatch(1);
      timestamps.end(commands, "scan");
      commands.barrier({gpu::kComputeWriteToComputeReadWrite, gpu::kComputeWriteToIndirectRead});
    }
    if (cellCount > 0) {
      timestamps.begin(commands, "write");
      // Each class writes its cells at the same scan's offsets (no barrier
      // between them: they touch disjoint cells).
      for (int group = 0; group < 2; ++group) {
        dispatchClass(group, ProjectClass::Tetra, 1);
        dispatchClass(group, ProjectClass::HexByClass, 1);
        dispatchClass(group, ProjectClass::General, 1);
      }
      const uint32_t perVertex = slot.classCounts[0] + slot.classCounts[1] + slot.classCounts[2];
      if (perVertex < cellCount) {
        // The per-pixel group's walk entries, beside the triangles
        // (walk.vert reads both), by its class lists: the tetrahedra's,
        // then the others'.
        const uint32_t tetras = slot.classCounts[3 + size_t(ProjectClass::Tetra)];
        const std::array<std::pair<uint32_t, uint32_t>, 2> lists{
            {{perVertex, tetras}, {perVertex + tetras, cellCount - perVertex - tetras}}};
        for (int k = 0; k < 2; ++k) {
          if (lists[size_t(k)].second == 0) continue;
          const gpu::ComputePipeline& pipeline = walkPipeline(k == 0);
          constants.listFirst = lists[size_t(k)].first;
          constants.listCount = lists[size_t(k)].second;
          commands.bindPipeline(pipeline);
          commands.bindDescriptorSet(pipeline, slot.walkSet);
          commands.pushConstants(pipeline, constants);
          commands.dispatch((constants.listCount + kWalkGroup - 1) / kWalkGroup);
        }
      }
      timestamps.end(commands, "write");
      commands.barrier({gpu::kComputeWriteToShaderRead, gpu::kComputeWriteToIndexRead});
    }
    commands.targetBarrier(target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
    timestamps.begin(commands, "raster");
    commands.beginRendering(target, clearColor);
    if (cellCount > 0) {
      commands.setViewportAndScissor(target);
      commands.bindIndexBuffer(indices);
      const gpu::GraphicsPipeline* bound = nullptr;
      for (size_t r = 0; r < slot.runs.size(); ++r) {
        const RasterRun& run = slot.runs[r];
        g::FrameConstants runConstants = slot.constants;
        runConstants.colorMethod = slot.groupMethod[run.exact ? 1 : 0];
        const gpu::GraphicsPipeline& blend =
            blendPipeline(runConstants.colorMethod, slot.tetraOnly || (run.exact && run.tetraOnly));
        if (&blend != bound) {
          commands.bindPipeline(blend);
          commands.bindDescriptorSet(blend, slot.blendSet);
          bound = &blend;
        }
        commands.pushConstants(blend, runConstants);
        if (slot.cpuLaidOut) {
          const uint32_t first = std::min(run.firstTriangle, capacityTriangles);
          const uint32_t end = std::min(run.firstTriangle + run.triangles, capacityTriangles);
          if (end > first) commands.drawIndexed(3 * (end - first), 3 * first);
        } else {
          commands.drawIndexedIndirect(indirect, r * sizeof(VkDrawIndexedIndirectCommand));
        }
      }
    }
    commands.endRendering();
    timestamps.end(commands, "raster");
    if (slot.readback) recordReadback(commands);
    commands.barrier(gpu::kComputeWriteToHostRead);
    commands.end();
  }

  void submitSlot(FrameSlot& slot) {
    const Status reset{0, capacityTriangles, 0, 0};
    slot.status.writeValues(std::span<const Status>(&reset, 1));
    recordFrame(slot);
    slot.submitted.restart();
    gpu::submit(context, slot.commands, slot.fence);
    slot.pending = true;
  }

  // The preintegration table, once (the transfer function never changes
  // for this renderer).
  void buildPreintegration() {
    if (preintegrationBuilt) return;
    gpu::DescriptorSet set(context, preintegrate.descriptorSetLayout());
    set.bindStorageBuffers({&transfer, &preintegration});
    gpu::CommandBuffer commands(context, "preintegrate");
    commands.begin();
    commands.bindPipeline(preintegrate);
    commands.bindDescriptorSet(preintegrate, set);
    commands.pushConstants(preintegrate, preintegrationAxes);
    commands.dispatch((uint32_t(g::kPreintegratedEntries) + kPreintegrateGroup - 1) / kPreintegrateGroup);
    // Read by the raster pass of every later frame (later submissions).
    commands.barrier(gpu::kComputeWriteToShaderRead);
    commands.end();
    gpu::submitAndWait(context, commands);
    preintegrationBuilt = true;
  }

  // DESIGN.md §2 steps 1-3 on the CPU, then the upload into a free slot
  // and the submission; does not wait for the GPU.
  void submitFrame(const Camera& camera, ColorMethod color, bool readback) {
    if (color == ColorMethod::Preintegrated) buildPreintegration();
    FrameSlot& slot = *slots[nextSlot];
    // Built before waiting: this overlaps the other slot's frame on the GPU.
    Timer started;
    // color = auto builds the frame as thick-exact's (its whole cells no
    // overlay class takes become tetrahedra, which either method draws) and
    // then chooses per cell.
    const bool autoColorFrame = color == ColorMethod::Auto;
    builder.build(camera, autoColorFrame ? ColorMethod::ThickExact : color, &frame);
    if (autoColorFrame) autoColor.choose(frame, width, height, maxError, &exactOf, &autoChoice);
    // At most two frames in flight: this slot's last frame must be done.
    if (slot.pending) finishSlot(slot, nullptr, nullptr);
    slot.started = started;
    Timer upload;
    slot.readback = readback;
    slot.cellCount = frame.constants.cellCount;
    slot.tetraOnly = frame.otherCells == 0;
    const bool perPixel = glsl::colorPerPixel(int(color));
    slot.groupMethod = autoColorFrame ? std::array<int, 2>{g::kColorThickExact, g::kColorPixelExact}
                                      : std::array<int, 2>{int(color), int(color)};
    slot.autoColor = autoColorFrame ? autoChoice : AutoColorChoice{};
    slot.constants = frame.constants;
    slot.view = frame.view;
    slot.clippedNearPlane = frame.clippedNearPlane;
    slot.culledNearPlane = frame.culledNearPlane;
    slot.sortEdges = frame.sortEdges;
    slot.cycleBreaks = frame.cycleBreaks;
    slot.sortPasses = frame.sortPasses;
    slot.gapEdges = frame.gapEdges;
    slot.exteriorFragments = frame.exteriorFragments;
    slot.tetrahedralizedCells = frame.tetrahedralizedCells;
    slot.sortedCells = frame.sortedCells;
    slot.viewMs = frame.viewMs;
    slot.sortMs = frame.sortMs;
    slot.sortParts = frame.sortParts;
    // The near-plane crossings' transfer function, after the points
    // (FrameConstants.crossingTransfer).
    crossingTransfer.clear();
    for (size_t p = meshPoints; p < frame.points.size(); ++p)
      crossingTransfer.push_back(g::evaluateTransfer(table, frame.points[p].w));
    slot.constants.crossingTransfer = uint32_t(frame.points.size());
    fitRecords(slot, frame.points.size() + crossingTransfer.size(), frame.records.size(), slot.cellCount);
    static const std::vector<uint8_t> kOneGroup;
    slot.cpuTotal = layoutOnCpu(perPixel, autoColorFrame ? exactOf : kOneGroup, &slot);
    const bool anyPerPixel = slot.classCounts[3] + slot.classCounts[4] + slot.classCounts[5] > 0;
    if (slot.cpuLaidOut) growTo(slot.cpuTotal);
    if (anyPerPixel) fitWalk(slot);
    fitRuns(slot);
    slot.points.writeValues(std::span<const g::vec4>(frame.points));
    if (!crossingTransfer.empty())
      slot.points.writeValues(std::span<const g::vec4>(crossingTransfer), frame.points.size() * sizeof(g::vec4));
    if (slot.cellCount > 0) {
      slot.cells.writeValues(std::span<const g::CellRecord>(frame.records));
      slot.drawn.writeValues(std::span<const uint32_t>(frame.drawn));
      slot.drawn.writeValues(std::span<const uint32_t>(classLists), frame.drawn.size() * sizeof(uint32_t));
      (slot.cpuLaidOut ? slot.offsets : slot.counts).writeValues(std::span<const uint32_t>(cpuLayout));
      if (anyPerPixel) slot.walkOffsets.writeValues(std::span<const uint32_t>(walkLayout));
      if (!slot.cpuLaidOut) {
        runStartValues.resize(slot.runs.size());
        for (size_t r = 0; r < slot.runs.size(); ++r) runStartValues[r] = slot.runs[r].firstCell;
        slot.runStarts.writeValues(std::span<const uint32_t>(runStartValues));
      }
    }
    slot.uploadMs = upload.elapsedMs();
    submitSlot(slot);
    nextSlot = 1 - nextSlot;
  }

  // Waits for the slot's frame and reports it. A frame that needed more
  // triangles than the buffers held is drawn again once they have grown
  // (its slot still holds its input).
  void finishSlot(FrameSlot& slot, GpuFrameStats* stats, GpuFrameTimings* timings) {
    slot.fence.wait();
    slot.pending = false;
    double gpuMs = slot.submitted.elapsedMs();
    Status result = slot.status.readValues<Status>(1)[0];
    if (slot.cpuLaidOut) result.totalTriangles = slot.cpuTotal;
    uint64_t regrown = 0;
    if (result.droppedTriangles > 0) {
      growTo(result.totalTriangles);
      submitSlot(slot);
      slot.fence.wait();
      slot.pending = false;
      gpuMs = slot.submitted.elapsedMs();
      result = slot.status.readValues<Status>(1)[0];
      if (slot.cpuLaidOut) result.totalTriangles = slot.cpuTotal;
      regrown = 1;
    }
    lastIndexCount = 3 * std::min(result.totalTriangles, capacityTriangles);
    lastConstants = slot.constants;
    if (stats) {
      stats->view = slot.view;
      stats->cells = builder.cellCount();
      stats->drawnCells = slot.cellCount;
      stats->clippedNearPlane = slot.clippedNearPlane;
      stats->culledNearPlane = slot.culledNearPlane;
      stats->sortEdges = slot.sortEdges;
      stats->cycleBreaks = slot.cycleBreaks;
      stats->sortPasses = slot.sortPasses;
      stats->gapEdges = slot.gapEdges;
      stats->exteriorFragments = slot.exteriorFragments;
      stats->triangles = result.totalTriangles;
      stats->tetraCells = slot.classCounts[size_t(ProjectClass::Tetra)] + slot.classCounts[3 + size_t(ProjectClass::Tetra)];
      stats->hexByClassCells =
          slot.classCounts[size_t(ProjectClass::HexByClass)] + slot.classCounts[3 + size_t(ProjectClass::HexByClass)];
      stats->generalCells =
          slot.classCounts[size_t(ProjectClass::General)] + slot.classCounts[3 + size_t(ProjectClass::General)];
      stats->autoColor = slot.autoColor;
      stats->rasterDraws = slot.runs.size();
      stats->tetrahedralizedCells = slot.tetrahedralizedCells;
      stats->sortedCells = slot.sortedCells;
      stats->overflowCells = result.overflowCells;
      stats->regrownFrames += regrown;
    }
    if (timings) {
      timings->view = slot.viewMs;
      timings->sort = slot.sortMs;
      timings->sortParts = slot.sortParts;
      timings->upload = slot.uploadMs;
      timings->gpu = gpuMs;
      timings->total = slot.started.elapsedMs();
      timings->count = slot.timestamps.milliseconds("count").value_or(0.0);
      timings->scan = slot.timestamps.milliseconds("scan").value_or(0.0);
      timings->write = slot.timestamps.milliseconds("write").value_or(0.0);
      timings->raster = slot.timestamps.milliseconds("raster").value_or(0.0);
    }
  }

  void recordReadback(gpu::CommandBuffer& commands) {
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
                         const glsl::TransferTable& transfer, int width, int height, SubdivideMode mode,
                         SortMode sort, double warpTolerance)
    : impl_(std::make_unique<Impl>(context, renderMesh, std::move(scalar), transfer, width, height, mode, sort,
                                   warpTolerance)) {}

GpuRenderer::~GpuRenderer() = default;

void GpuRenderer::setThreads(int threads) { impl_->builder.setThreads(threads); }
int GpuRenderer::threads() const { return impl_->builder.threads(); }
void GpuRenderer::setWholeCellsByClass(bool on) { impl_->builder.setWholeCellsByClass(on); }
void GpuRenderer::setCycles(CycleMode cycles) { impl_->builder.setCycles(cycles); }
void GpuRenderer::setMaxError(double maxError) {
  impl_->maxError = maxError;
  impl_->builder.setMaxError(maxError);
}

void GpuRenderer::submit(const Camera& camera, ColorMethod color) { impl_->submitFrame(camera, color, false); }

bool GpuRenderer::finish(GpuFrameStats* stats, GpuFrameTimings* timings) {
  Impl& m = *impl_;
  const int oldest = m.oldestPending();
  if (oldest < 0) return false;
  m.finishSlot(*m.slots[oldest], stats, timings);
  return true;
}

Image GpuRenderer::render(const Camera& camera, ColorMethod color, bool readback, GpuFrameStats* stats,
                          GpuFrameTimings* timings) {
  Impl& m = *impl_;
  while (finish(nullptr, nullptr)) {
  }
  m.submitFrame(camera, color, readback);
  finish(stats, timings);
  return readback ? m.readImage() : Image();
}

void GpuRenderer::setClearColor(const std::array<float, 4>& rgba) { impl_->clearColor = rgba; }

const gpu::RenderTarget& GpuRenderer::target() const { return impl_->target; }

bool GpuRenderer::exteriorConvex() const { return impl_->builder.viewState().exteriorConvex(); }

uint64_t GpuRenderer::warpedQuadSlots() const { return impl_->builder.warpedQuadSlots(); }

Image GpuRenderer::renderFloor(bool readback, GpuFrameTimings* timings) {
  Impl& m = *impl_;
  while (finish(nullptr, nullptr)) {
  }
  Timer total;
  gpu::CommandBuffer& commands = m.floorCommands;
  commands.begin();
  commands.targetBarrier(m.target, gpu::TargetLayout::Undefined, gpu::TargetLayout::ColorAttachment);
  commands.beginRendering(m.target, m.clearColor);
  if (m.lastIndexCount > 0) {
    commands.setViewportAndScissor(m.target);
    commands.bindPipeline(m.floor);
    commands.bindDescriptorSet(m.floor, m.floorSet);
    commands.pushConstants(m.floor, m.lastConstants);
    commands.bindIndexBuffer(m.indices);
    commands.drawIndexed(m.lastIndexCount);
  }
  commands.endRendering();
  if (readback) m.recordReadback(commands);
  commands.end();
  gpu::submitAndWait(m.context, commands);
  if (timings) {
    *timings = {};
    timings->gpu = timings->total = total.elapsedMs();
  }
  return readback ? m.readImage() : Image();
}

std::vector<glsl::RasterVertex> GpuRenderer::readTriangles() {
  Impl& m = *impl_;
  while (finish(nullptr, nullptr)) {
  }
  const VkDeviceSize indexBytes = VkDeviceSize(m.lastIndexCount) * sizeof(uint32_t);
  if (indexBytes == 0) return {};
  gpu::Buffer indices(m.context, gpu::BufferIntent::Readback, indexBytes, "readIndices");
  gpu::Buffer vertices(m.context, gpu::BufferIntent::Readback, m.vertices.size(), "readVertices");
  gpu::CommandBuffer commands(m.context, "readTriangles");
  commands.begin();
  // The frame's writes are complete (its fence); the copies only need the
  // host to see theirs.
  commands.copyBuffer(m.indices, indices, indexBytes);
  commands.copyBuffer(m.vertices, vertices, m.vertices.size());
  commands.barrier(gpu::kTransferWriteToHostRead);
  commands.end();
  gpu::submitAndWait(m.context, commands);
  std::vector<uint32_t> index(m.lastIndexCount);
  indices.read(std::as_writable_bytes(std::span<uint32_t>(index)));
  std::vector<glsl::RasterVertex> vertex(m.vertices.size() / sizeof(glsl::RasterVertex));
  vertices.read(std::as_writable_bytes(std::span<glsl::RasterVertex>(vertex)));
  std::vector<glsl::RasterVertex> soup;
  soup.reserve(index.size());
  for (uint32_t k : index) soup.push_back(k < vertex.size() ? vertex[k] : glsl::RasterVertex{});
  return soup;
}

}  // namespace cellproj
