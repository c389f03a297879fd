// A scene's [render] settings turned into what the frame needs: the cells
// to project (`subdivide`), the colour method, the checks that a method is
// implemented (DESIGN.md §5: a method value not implemented yet is bad
// input naming the file, the key and the value).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/mesh/mesh.h"
#include "engine/render/cell_frame.h"
#include "engine/view/cell_pool.h"
#include "transfer_eval.h"

namespace cellproj {

struct RenderSetup {
  Mesh renderMesh;              // the scene mesh
  SubdivideMode subdivide = SubdivideMode::None;  // `render.subdivide`
  SortMode sort = SortMode::Centroid;              // `render.sort`
  ColorMethod color = ColorMethod::ThickExact;     // `render.color`
  CycleMode cycles = CycleMode::Split;             // `render.cycles`
  double warpTolerance = std::numeric_limits<double>::infinity();  // `render.warp_tolerance`
  double maxError = 1e-3;                                          // `render.max_error`
  std::vector<double> scalar;   // per point of renderMesh
  glsl::TransferTable transfer;
};

// Every cell of `mesh` as the tetrahedra of the one split table (the
// `linear` truth's cells), sourceCells naming each tetrahedron's cell.
Mesh tetrahedralize(const Mesh& mesh);

// InputError for [render] settings this version does not implement on the
// GPU path (the tables' `implemented`; cheap: call it before loading the
// mesh).
void checkRenderSettings(const Scene& scene);

class GpuRenderer;
namespace gpu {
class Context;
}
// The one line `sort = mpvo` deserves on a mesh whose exterior is not
// convex ("" otherwise): the order may be wrong there (DESIGN.md §2 step 3).
std::string sortWarning(const Scene& scene, const GpuRenderer& renderer);

// checkRenderSettings, then the render mesh, scalar and transfer table.
RenderSetup prepareRender(const Scene& scene, const Mesh& sceneMesh);

// The GPU renderer of `setup` at width x height: its mesh, methods, cycles
// and max_error (the one place every command makes it).
std::unique_ptr<GpuRenderer> makeRenderer(gpu::Context& context, const RenderSetup& setup, int width, int height);

}  // namespace cellproj
