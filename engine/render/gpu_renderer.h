// The frame on the GPU (DESIGN.md §2): the CPU half from CellFrameBuilder,
// then one submission that counts each sorted cell's triangles, scans the
// counts, writes the triangles in sorted order (project_cells.comp,
// scan.comp) and draws them in one indirect call into an RGBA32F target
// with the premultiplied back-to-front blend (blend.vert/frag, walk.vert/frag).
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/image.h"
#include "engine/mesh/mesh.h"
#include "engine/render/auto_color.h"
#include "engine/render/cell_frame.h"
#include "transfer_table.h"

namespace cellproj {

namespace gpu {
class Context;
class RenderTarget;
}

struct GpuFrameStats {
  FrameViewStats view;            // arrows, problem cells, pool (engine/view)
  uint64_t cells = 0;             // cells of the render mesh
  uint64_t drawnCells = 0;        // cells projected this frame
  uint64_t clippedNearPlane = 0;  // tetrahedra clipped at the near plane (drawn: their part in front)
  uint64_t culledNearPlane = 0;   // renderables wholly behind the near plane (not drawn)
  uint64_t triangles = 0;         // triangles drawn
  uint64_t overflowCells = 0;     // cells whose pieces needed more than kMaxCellTriangles
  uint64_t regrownFrames = 0;     // frames drawn twice because the vertex buffer grew
  uint64_t sortEdges = 0, cycleBreaks = 0;  // mpvo
  uint32_t sortPasses = 0;                  // CellFrame::sortPasses
  uint64_t gapEdges = 0, exteriorFragments = 0;  // sxmpvo
  // Drawn cells per projection shader: tetrahedra (project_tetra.comp),
  // hexahedra by class (project_hex.comp), the general overlay
  // (project_cells.comp).
  uint64_t tetraCells = 0, hexByClassCells = 0, generalCells = 0;
  // Of the tetrahedra: whole cells no class takes, drawn as their split's
  // (CellFrameBuilder::setWholeCellsByClass); counted here as cells.
  uint64_t tetrahedralizedCells = 0;
  uint64_t sortedCells = 0;  // CellFrame::sortedCells
  // color = auto (engine/render/auto_color.h): the frame's choice (all 0
  // for the fixed methods), and the raster pass's draws (runs of
  // consecutive cells of one method; 1 for the fixed methods).
  AutoColorChoice autoColor;
  uint64_t rasterDraws = 0;
};

// Milliseconds per stage of the last frame (DESIGN.md §5 `bench --json`);
// count, scan, write and raster are GPU timestamps of the shaders (0 where
// the device has none).
struct GpuFrameTimings {
  double view = 0, sort = 0, upload = 0, gpu = 0, total = 0;
  double count = 0, scan = 0, write = 0, raster = 0;
  CellFrame::SortParts sortParts;  // sort in parts (CellFrame)
};

class GpuRenderer {
 public:
  // renderMesh: the cells to project, subdivided per frame as `mode` says
  // (engine/view); scalar: per point.
  GpuRenderer(gpu::Context& context, const Mesh& renderMesh, std::vector<double> scalar,
              const glsl::TransferTable& transfer, int width, int height, SubdivideMode mode = SubdivideMode::None,
              SortMode sort = SortMode::Centroid, double warpTolerance = std::numeric_limits<double>::infinity());
  ~GpuRenderer();

  // The threads the CPU half of a frame is split over (CellFrameBuilder;
  // default: the hardware's).
  void setThreads(int threads);
  int threads() const;
  // CellFrameBuilder::setWholeCellsByClass (default on): off, whole cells no
  // overlay class takes go to the general overlay instead of their
  // tetrahedra.
  void setWholeCellsByClass(bool on);
  // CellFrameBuilder::setCycles (`render.cycles`, default split).
  void setCycles(CycleMode cycles);
  // color = auto: the image's mean error the per-cell choice may leave
  // (`render.max_error`, default 1e-3; engine/render/auto_color.h).
  void setMaxError(double maxError);

  // Renders one frame. With readback, returns the image (premultiplied
  // RGBA, row 0 at the top); without, an empty image (benchmarks).
  // renderFloor (below) is the `bench --floor` variant: the triangles of
  // the last frame drawn again with trivial shaders and no compute.
  Image render(const Camera& camera, ColorMethod color, bool readback, GpuFrameStats* stats, GpuFrameTimings* timings);

  // Pipelined frames (DESIGN.md §2: the CPU builds frame N+1 while the GPU
  // renders frame N). submit() builds a frame on the CPU (view, pool, sort)
  // and submits it without waiting; two frames may be in flight, and a
  // third submit() first waits for the oldest (whose report is then lost).
  // finish() waits for the oldest pending frame and reports it; false when
  // none is pending. render() finishes whatever is pending first. Its
  // `total` runs from the start of the frame's CPU work to finish().
  void submit(const Camera& camera, ColorMethod color);
  bool finish(GpuFrameStats* stats, GpuFrameTimings* timings);
  Image renderFloor(bool readback, GpuFrameTimings* timings);
  // Tests: the last finished frame's triangles as the raster pass reads
  // them (3 vertices each, the indices resolved), copied back from the
  // device; the CPU twin's projectFrameOnCpu makes the same list.
  std::vector<glsl::RasterVertex> readTriangles();

  // What the target is cleared to before the cells are blended (linear,
  // premultiplied; transparent black unless set). A window sets its
  // background with alpha 1: blending over it composites the picture.
  void setClearColor(const std::array<float, 4>& rgba);
  // The frame's RGBA32F target: after render() without readback it is in
  // gpu::TargetLayout::ColorAttachment, its work complete (a window blits
  // it, gpu::Swapchain).
  const gpu::RenderTarget& target() const;
  // Whether the mesh's exterior is convex (engine/view): `sort = mpvo` is
  // exact only then; callers warn once otherwise.
  bool exteriorConvex() const;
  // Cell faces split for their warp (CellFrameBuilder::warpedQuadSlots).
  uint64_t warpedQuadSlots() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The scene's transfer function as the GPU table (at most kMaxTransferNodes
// points; InputError beyond).
glsl::TransferTable makeTransferTable(const std::vector<std::array<double, 5>>& rows, const std::string& sceneFile);

}  // namespace cellproj
