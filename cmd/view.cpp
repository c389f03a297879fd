// `cellproj view SCENE.toml [--set key=value]... [--device NAME] [--frames N]`:
// the scene in a window (GLFW), rendered by the same GPU frame as `render`
// and blitted to the window's swapchain (engine/gpu/swapchain.h).
//
// Mouse: drag with the left button to orbit about look_at, the wheel to
// move closer or away. Keys: C cycles the colour method, T cycles
// subdivide, S cycles the sort (each through its implemented methods in the
// order of engine/core/methods.h), R puts the camera back,
// Q or Esc quits. The title shows the methods, the cycles the sort broke and
// the last frame's milliseconds. With --frames N the window closes after N
// frames and the median frame time is printed (scripts, tests); stdout gets
// one line when the first frame is on the screen; SIGINT or SIGTERM close
// the window like Q.
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/swapchain.h"
#include "engine/io/scene.h"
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
};

Controls& controlsOf(GLFWwindow* window) { return *static_cast<Controls*>(glfwGetWindowUserPointer(window)); }

void onKey(GLFWwindow* window, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  Controls& c = controlsOf(window);
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) glfwSetWindowShouldClose(window, GLFW_TRUE);
  if (key == GLFW_KEY_C) c.cycleColor = true;
  if (key == GLFW_KEY_T) c.toggleTets = true;
  if (key == GLFW_KEY_S) c.cycleSort = true;
  if (key == GLFW_KEY_R) c.reset = true;
}

void onButton(GLFWwindow* window, int button, int action, int) {
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  Controls& c = controlsOf(window);
  c.dragging = action == GLFW_PRESS;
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

void onScroll(GLFWwindow* window, double, double steps) { controlsOf(window).dolly *= std::pow(kDollyPerWheelStep, steps); }

}  // namespace

int runView(const std::vector<std::string>& args) {
  const std::string command = "cellproj view";
  std::string scenePath, device;
  MeshChoice choice;
  std::vector<std::string> overrides;
  long frameLimit = 0;  // 0: until the window closes
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("--frames"))
      frameLimit = reader.integer("a frame count", 1, 100000000);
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

  const Camera home = scene.camera;
  Camera camera = home;
  std::vector<double> frameMs;
  long presented = 0;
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

    GpuFrameTimings timings;
    GpuFrameStats stats;
    renderer->render(camera, scene.color, false, &stats, &timings);
    frameMs.push_back(timings.total);
    glfwGetFramebufferSize(window.handle, &framebufferWidth, &framebufferHeight);
    if (swapchain.present(renderer->target(), uint32_t(framebufferWidth), uint32_t(framebufferHeight))) {
      // One line on stdout when the window first shows the scene (scripts
      // that capture the screen wait for it).
      if (++presented == 1) {
        std::printf("cellproj view: first frame presented\n");
        std::fflush(stdout);
      }
    }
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
