// `cellproj view`'s panel: Dear ImGui (Debian's libimgui-dev, 1.86) drawn
// over the picture in the swapchain's overlay pass (engine/gpu/swapchain.h).
// It shows and edits what the window renders:
// - the methods (subdivide, sort, colour: the implemented ones);
// - the field (a list of the point fields) and the time step (a slider),
//   where the mesh has more than one;
// - the transfer function: the opacity curve (extinction against the
//   scalar: drag a point, click the curve's box to add one, right-click a
//   point to remove it) and colour-map presets applied to its points;
// - the last frame's statistics: cells, problem cells, pool, triangles,
//   cycles broken, milliseconds per stage;
// - a screenshot button (the window's F12 key does the same).
// The panel only records what changed; cmd/view.cpp remakes the renderer
// or writes the screenshot. One translation unit holds every ImGui call.
#pragma once

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <map>
#include <string>
#include <vector>

#include "engine/gpu/descriptor.h"
#include "engine/gpu/handle.h"
#include "engine/io/scene.h"
#include "engine/render/gpu_renderer.h"

namespace cellproj {

namespace gpu {
class Context;
class Swapchain;
}  // namespace gpu

class ViewPanel {
 public:
  // After the window's own GLFW callbacks are set: ImGui's chain to them.
  ViewPanel(GLFWwindow* window, gpu::Context& context, const gpu::Swapchain& swapchain);
  ~ViewPanel();
  ViewPanel(const ViewPanel&) = delete;
  ViewPanel& operator=(const ViewPanel&) = delete;

  struct Changes {
    bool methods = false;     // subdivide or sort: the renderer is made again
    bool transfer = false;    // scene.transfer: the renderer is made again
    bool screenshot = false;  // the button
    bool resetCamera = false;
    bool timeStep = false;    // scene.time_step: the mesh is read again
    bool field = false;       // scene.field: the mesh is read again, the transfer function refitted
  };
  // What the panel shows of the mesh read: its point fields, its time
  // steps (Exodus) or states (SILO), the one shown, and its time.
  struct MeshInfo {
    std::vector<std::string> fields;
    uint64_t steps = 0, step = 0;
    double time = 0;
  };
  // One frame of the panel over `scene` (edited in place), with the last
  // frame's figures. Call once per presented frame, before draw().
  Changes build(Scene* scene, const GpuFrameStats& stats, const GpuFrameTimings& timings, int renderWidth,
                int renderHeight, const MeshInfo& mesh);
  // Records the panel's draws (Swapchain::Overlay).
  void draw(VkCommandBuffer commands);

  // Whether ImGui takes the mouse or keyboard now (the window's orbit and
  // keys leave them to it).
  bool wantsMouse() const;
  bool wantsKeyboard() const;

  bool visible = true;
  // Where the last build() put each named widget, in window pixels (x0, y0,
  // x1, y1): `view` prints them with CELLPROJ_VIEW_LAYOUT=1, for scripts and
  // tests that click on the panel.
  std::map<std::string, std::array<float, 4>> layout;

 private:
  gpu::Context& context_;
  gpu::UniqueDescriptorPool pool_;
  int selected_ = -1;  // the transfer point being dragged
  int preset_ = 0;
  int step_ = -1;  // the time step slider's value while it is dragged
};

}  // namespace cellproj
