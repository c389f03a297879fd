// `cellproj view SCENE.toml|MESH [--set key=value]... [--device NAME]
// [--frames N] [--no-panel] [--shots DIR]`: the scene in a window (GLFW),
// rendered by the same GPU frame as `render` at the window's size (made
// again when the window is resized) and blitted to the window's swapchain
// (engine/gpu/swapchain.h), with the panel over it (cmd/view_panel.h:
// methods, the transfer function, the frame's figures).
//
// Mouse (where the panel is not): drag with the left button to orbit about
// look_at, the wheel to move closer or away. Keys: C cycles the colour
// method, T cycles subdivide, S cycles the sort (each through its
// implemented methods in the order of engine/core/methods.h), R puts the
// camera back, F1 shows or hides the panel, F12 writes a screenshot (the
// frame again with readback: DIR/cellproj_view_NNN.exr and .png, as
// `render` writes them), Q or Esc quits. The title shows the methods, the
// cycles the sort broke and the last frame's milliseconds. With --frames N
// the window closes after N frames and the median frame time is printed
// (scripts, tests); stdout gets one line when the first frame is on the
// screen (before it, with CELLPROJ_VIEW_LAYOUT=1, a line per panel widget
// with its box in window pixels, for scripts that click on it), and one per
// screenshot; SIGINT or SIGTERM close the window like Q.
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "cmd/view_panel.h"
#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/swapchain.h"
#include "engine/io/image_io.h"
#include "engine/io/scene.h"
#include "engine/reference/scene_reference.h"  // sceneScalar
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

namespace {

constexpr double kOrbitDegPerPixel = 0.3;

// SIGINT and SIGTERM close the window after the frame in flight, so the
// run ends as if Q had been pressed (validation messages are reported).
volatile std::sig_atomic_t stopRequested = 0;
void onStopSignal(int) { stopRequested = 1; }
constexpr double kDollyPerWheelStep = 0.9;

// glfwInit and glfwTerminate, and the window, as one scope.
struct Window {
  GLFWwindow* handle = nullptr;
  Window(int width, int height, const std::string& title) {
    if (!glfwInit()) {
      const char* why = nullptr;
      glfwGetError(&why);
      throw std::runtime_error(concat("view: cannot open a window (", why ? why : "glfwInit failed", ")"));
    }
    if (!glfwVulkanSupported()) {
      glfwTerminate();
      throw std::runtime_error("view: GLFW finds no Vulkan loader for windows");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    handle = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!handle) {
      const char* why = nullptr;
      glfwGetError(&why);
      glfwTerminate();
      throw std::runtime_error(concat("view: cannot open a window (", why ? why : "glfwCreateWindow failed", ")"));
    }
  }
  ~Window() {
    glfwDestroyWindow(handle);
    glfwTerminate();
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
};

// What the callbacks change; the loop reads it.
struct Controls {
  bool dragging = false;
  double lastX = 0, lastY = 0;
  double azimuthDeg = 0, elevationDeg = 0;  // accumulated since the last frame
  double dolly = 1.0;                       // factor on the eye's distance
  bool cycleColor = false, toggleTets = false, cycleSort = false, reset = false;
  bool screenshot = false, togglePanel = false;
  const ViewPanel* panel = nullptr;  // the mouse and keys it takes are not the window's
};

Controls& controlsOf(GLFWwindow* window) { return *static_cast<Controls*>(glfwGetWindowUserPointer(window)); }

void onKey(GLFWwindow* window, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  Controls& c = controlsOf(window);
  if (key == GLFW_KEY_F1) c.togglePanel = true;
  if (key == GLFW_KEY_F12) c.screenshot = true;
  if (c.panel && c.panel->wantsKeyboard()) return;
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) glfwSetWindowShouldClose(window, GLFW_TRUE);
  if (key == GLFW_KEY_C) c.cycleColor = true;
  if (key == GLFW_KEY_T) c.toggleTets = true;
  if (key == GLFW_KEY_S) c.cycleSort = true;
  if (key == GLFW_KEY_R) c.reset = true;
}

void onButton(GLFWwindow* window, int button, int action, int) {
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  Controls& c = controlsOf(window);
  c.dragging = action == GLFW_PRESS && !(c.panel && c.panel->wantsMouse());
  glfwGetCursorPos(window, &c.lastX, &c.lastY);
}

void onCursor(GLFWwindow* window, double x, double y) {
  Controls& c = controlsOf(window);
  if (!c.dragging) return;
  c.azimuthDeg -= (x - c.lastX) * kOrbitDegPerPixel;
  c.elevationDeg += (y - c.lastY) * kOrbitDegPerPixel;
  c.lastX = x;
  c.lastY = y;
}

void onScroll(GLFWwindow* window, double, double steps) {
  Controls& c = controlsOf(window);
  if (c.panel && c.panel->wantsMouse()) return;
  c.dolly *= std::pow(kDollyPerWheelStep, steps);
}

}  // namespace

int runView(const std::vector<std::string>& args) {
  const std::string command = "cellproj view";
  std::string scenePath, device, shots = ".";
  MeshChoice choice;
  std::vector<std::string> overrides;
  long frameLimit = 0;  // 0: until the window closes
  bool showPanel = true;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("--frames"))
      frameLimit = reader.integer("a frame count", 1, 100000000);
    else if (reader.is("--no-panel"))
      showPanel = false;
    else if (reader.is("--shots"))
      shots = reader.value("a directory for screenshots");
    else if (reader.meshOption(&choice)) {
    } else if (!reader.sceneOption(&overrides, &device))
      reader.positional(&scenePath);
  }
  if (scenePath.empty()) throw InputError(command, "command line", "view needs a SCENE.toml or a mesh file");
  Scene scene = loadSceneOrMesh(scenePath, overrides, choice);
  checkRenderSettings(scene);

  Window window(scene.camera.width, scene.camera.height, "cellproj view");
  Controls controls;
  glfwSetWindowUserPointer(window.handle, &controls);
  glfwSetKeyCallback(window.handle, onKey);
  glfwSetMouseButtonCallback(window.handle, onButton);
  glfwSetCursorPosCallback(window.handle, onCursor);
  glfwSetScrollCallback(window.handle, onScroll);

  gpu::ContextOptions options;
  options.deviceName = device;
  uint32_t extensionCount = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
  for (uint32_t k = 0; k < extensionCount; ++k) options.instanceExtensions.push_back(extensions[k]);
  options.createSurface = [&](VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    const VkResult result = glfwCreateWindowSurface(instance, window.handle, nullptr, &surface);
    if (result != VK_SUCCESS) throw gpu::GpuError("glfwCreateWindowSurface", result, "cannot make the window's surface");
    return surface;
  };
  gpu::Context context(options);
  std::fprintf(stderr, "cellproj: device %s\n", context.describeDevice().c_str());
  SceneMesh sceneMesh = prepareSceneMesh(scene, false);
  std::fprintf(stderr, "%s: %s\n", scene.file.c_str(), geometrySummary(sceneMesh.loaded, sceneMesh.report).c_str());

  const gpu::Rgba background{float(scene.background.r), float(scene.background.g), float(scene.background.b), 1.0f};
  std::unique_ptr<GpuRenderer> renderer;
  auto remakeRenderer = [&]() {
    renderer.reset();
    RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
    renderer = makeRenderer(context, setup, scene.camera.width, scene.camera.height);
    renderer->setClearColor(background);
  };
  remakeRenderer();
  if (const std::string warning = sortWarning(scene, *renderer); !warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  int framebufferWidth = 0, framebufferHeight = 0;
  glfwGetFramebufferSize(window.handle, &framebufferWidth, &framebufferHeight);
  gpu::Swapchain swapchain(context, uint32_t(framebufferWidth), uint32_t(framebufferHeight));
  ViewPanel panel(window.handle, context, swapchain);
  panel.visible = showPanel;
  controls.panel = &panel;
  const bool printLayout = std::getenv("CELLPROJ_VIEW_LAYOUT") && std::string(std::getenv("CELLPROJ_VIEW_LAYOUT")) == "1";

  auto describe = [](const LoadedMesh& loaded) {
    ViewPanel::MeshInfo info;
    for (const FieldArray& field : loaded.mesh.pointFields) info.fields.push_back(field.name);
    info.steps = loaded.timeSteps;
    info.step = loaded.timeStep;
    info.time = loaded.time;
    return info;
  };
  ViewPanel::MeshInfo meshInfo = describe(sceneMesh.loaded);
  Camera home = scene.camera;
  Camera camera = home;
  std::vector<double> frameMs;
  long presented = 0, shotCount = 0;
  GpuFrameStats stats;
  GpuFrameTimings timings;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  while (!glfwWindowShouldClose(window.handle) && !stopRequested && (frameLimit == 0 || presented < frameLimit)) {
    glfwPollEvents();
    if (controls.reset) camera = home;
    camera = orbitCamera(camera, controls.azimuthDeg, controls.elevationDeg);
    camera.eye = camera.lookAt + (camera.eye - camera.lookAt) * controls.dolly;
    controls.azimuthDeg = controls.elevationDeg = 0;
    controls.dolly = 1.0;
    controls.reset = false;
    // Each key steps through its axis's implemented methods in table order
    // (engine/core/methods.h).
    if (controls.cycleColor) scene.color = nextMethod(scene.color);
    controls.cycleColor = false;
    if (controls.toggleTets || controls.cycleSort) {
      if (controls.toggleTets) scene.subdivide = nextMethod(scene.subdivide);
      if (controls.cycleSort) scene.sort = nextMethod(scene.sort);
      remakeRenderer();
    }
    controls.toggleTets = controls.cycleSort = false;
    if (controls.togglePanel) panel.visible = !panel.visible;
    controls.togglePanel = false;
    // The picture is rendered at the window's size: a resized window gets
    // a renderer of its new size (the camera keeps its vertical angle).
    glfwGetFramebufferSize(window.handle, &framebufferWidth, &framebufferHeight);
    if (framebufferWidth > 0 && framebufferHeight > 0 &&
        (framebufferWidth != scene.camera.width || framebufferHeight != scene.camera.height)) {
      scene.camera.width = home.width = camera.width = framebufferWidth;
      scene.camera.height = home.height = camera.height = framebufferHeight;
      remakeRenderer();
    }

    renderer->render(camera, scene.color, false, &stats, &timings);
    frameMs.push_back(timings.total);
    // ImGui sizes a window on its first frame and shows it from the second:
    // the first presented frame is the panel's second.
    if (presented == 0 && panel.visible)
      panel.build(&scene, stats, timings, scene.camera.width, scene.camera.height, meshInfo);
    const ViewPanel::Changes changes =
        panel.build(&scene, stats, timings, scene.camera.width, scene.camera.height, meshInfo);
    if (swapchain.present(renderer->target(), uint32_t(framebufferWidth), uint32_t(framebufferHeight),
                          [&](VkCommandBuffer commands) { panel.draw(commands); })) {
      // One line on stdout when the window first shows the scene (scripts
      // that capture the screen wait for it), after the panel's layout.
      if (++presented == 1) {
        if (printLayout)
          for (const auto& [name, box] : panel.layout)
            std::printf("cellproj view: panel '%s' %.0f %.0f %.0f %.0f\n", name.c_str(), box[0], box[1], box[2], box[3]);
        std::printf("cellproj view: first frame presented\n");
        std::fflush(stdout);
      }
    }
    if (changes.timeStep || changes.field) {
      // Another time step (the points move with a deforming mesh) or
      // field: the mesh read again (the NaN policy is the field's). A new
      // field gets the transfer function stretched over its finite range,
      // as ParaView rescales its map.
      const double s0 = scene.transfer.front().s, s1 = scene.transfer.back().s;
      if (changes.field) scene.component = -1;
      sceneMesh = prepareSceneMesh(scene, false);
      std::fprintf(stderr, "%s: %s\n", scene.file.c_str(), geometrySummary(sceneMesh.loaded, sceneMesh.report).c_str());
      if (changes.field) {
        const FiniteRange range = firstLookRange(sceneScalar(scene, sceneMesh.loaded.mesh));
        const double lo = range.low, hi = range.high;
        for (TransferPoint& p : scene.transfer) p.s = s1 > s0 ? lo + (p.s - s0) / (s1 - s0) * (hi - lo) : lo;
        std::fprintf(stderr, "%s: field %s, the transfer function over [%g, %g]\n", scene.file.c_str(),
                     scene.field.c_str(), lo, hi);
      }
      meshInfo = describe(sceneMesh.loaded);
    }
    if (changes.methods || changes.transfer || changes.timeStep || changes.field) remakeRenderer();
    if (changes.resetCamera) controls.reset = true;
    if (changes.screenshot || controls.screenshot) {
      // The frame again, read back over transparent black: the EXR and PNG
      // `render` would write (the window's frames are cleared to the
      // background, opaque).
      renderer->setClearColor({0.0f, 0.0f, 0.0f, 0.0f});
      const Image image = renderer->render(camera, scene.color, true, nullptr, nullptr);
      renderer->setClearColor(background);
      char name[64];
      std::snprintf(name, sizeof name, "cellproj_view_%03ld", ++shotCount);
      const std::string base = (std::filesystem::path(shots) / name).string();
      writeImage(base + ".exr", image, scene.background);
      writeImage(base + ".png", image, scene.background);
      std::printf("cellproj view: wrote %s.exr and %s.png (%dx%d, %s, %s, %s)\n", base.c_str(), base.c_str(),
                  image.width, image.height, std::string(methodName(scene.subdivide)).c_str(),
                  std::string(methodName(scene.sort)).c_str(), std::string(methodName(scene.color)).c_str());
      std::fflush(stdout);
    }
    controls.screenshot = false;
    const std::string title =
        concat("cellproj view - ", methodName(scene.subdivide), ", ", methodName(scene.sort), " (", stats.cycleBreaks,
               " cycles), ", methodName(scene.color), " - ", int(timings.total + 0.5), " ms");
    glfwSetWindowTitle(window.handle, title.c_str());
  }
  std::fprintf(stderr, "%s: %ld frames presented at %ux%u, median frame %.1f ms\n", scene.file.c_str(), presented,
               swapchain.extent().width, swapchain.extent().height, median(frameMs));
  renderer.reset();
  for (const std::string& message : context.validationMessages()) std::fprintf(stderr, "validation: %s\n", message.c_str());
  return context.validationMessages().empty() ? 0 : 1;
}

}  // namespace cellproj
