#include "cmd/view_panel.h"

#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/methods.h"
#include "engine/gpu/command.h"
#include "engine/gpu/context.h"
#include "engine/gpu/error.h"
#include "engine/gpu/swapchain.h"
#include "transfer_table.h"  // kMaxTransferNodes

namespace cellproj {

namespace {

// Colour maps a transfer function's points take, by their place between
// the first and last point: evenly spaced control colours, linear between
// them (the first is ParaView's default; the others are ParaView's presets
// of those names, sampled).
struct Preset {
  const char* name;
  std::vector<std::array<float, 3>> colours;
};
const std::vector<Preset>& presets() {
  static const std::vector<Preset> list = {
      {"(the scene's colours)", {}},
      {"Cool to Warm", {{0.230f, 0.299f, 0.754f}, {0.865f, 0.865f, 0.865f}, {0.706f, 0.016f, 0.150f}}},
      {"Viridis",
       {{0.267f, 0.005f, 0.329f}, {0.229f, 0.322f, 0.546f}, {0.128f, 0.567f, 0.551f}, {0.369f, 0.789f, 0.383f},
        {0.993f, 0.906f, 0.144f}}},
      {"Black-Body Radiation", {{0.0f, 0.0f, 0.0f}, {0.902f, 0.118f, 0.118f}, {0.902f, 0.902f, 0.208f}, {1.0f, 1.0f, 1.0f}}},
      {"Grayscale", {{0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}}},
      {"Jet", {{0.0f, 0.0f, 0.5f}, {0.0f, 0.0f, 1.0f}, {0.0f, 1.0f, 1.0f}, {1.0f, 1.0f, 0.0f}, {1.0f, 0.0f, 0.0f},
               {0.5f, 0.0f, 0.0f}}},
  };
  return list;
}

std::array<float, 3> presetAt(const Preset& preset, double t) {
  const auto& c = preset.colours;
  const double x = std::clamp(t, 0.0, 1.0) * double(c.size() - 1);
  const size_t k = std::min(size_t(x), c.size() - 2);
  const float f = float(x - double(k));
  return {c[k][0] + f * (c[k + 1][0] - c[k][0]), c[k][1] + f * (c[k + 1][1] - c[k][1]),
          c[k][2] + f * (c[k + 1][2] - c[k][2])};
}

// A combo over a method table's implemented entries; true when changed.
template <class Mode>
bool methodCombo(const char* label, Mode* mode) {
  bool changed = false;
  const std::string current(methodName(*mode));
  if (ImGui::BeginCombo(label, current.c_str())) {
    for (const MethodEntry<Mode>& entry : Methods<Mode>::entries) {
      if (!entry.implemented) continue;
      const std::string name(entry.name);
      if (ImGui::Selectable(name.c_str(), entry.mode == *mode)) {
        changed = entry.mode != *mode;
        *mode = entry.mode;
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%.*s", int(entry.description.size()), entry.description.data());
    }
    ImGui::EndCombo();
  }
  return changed;
}

void checkVk(VkResult result) {
  if (result != VK_SUCCESS) throw gpu::GpuError("Dear ImGui's Vulkan backend", result, "failed");
}

}  // namespace

ViewPanel::ViewPanel(GLFWwindow* window, gpu::Context& context, const gpu::Swapchain& swapchain) : context_(context) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui::StyleColorsDark();
  // true: ImGui's callbacks chain to the window's, set before.
  ImGui_ImplGlfw_InitForVulkan(window, true);
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  auto poolInfo = gpu::vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  poolInfo.maxSets = 4;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  CELLPROJ_VK(vkCreateDescriptorPool(context.device(), &poolInfo, nullptr, &pool));
  pool_ = gpu::UniqueDescriptorPool(context.device(), pool);
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = context.instance();
  info.PhysicalDevice = context.physicalDevice();
  info.Device = context.device();
  info.QueueFamily = context.queueFamilyIndex();
  info.Queue = context.queue();
  info.DescriptorPool = pool;
  info.Subpass = 0;
  info.MinImageCount = swapchain.minImageCount();
  info.ImageCount = std::max(swapchain.imageCount(), swapchain.minImageCount());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkVk;
  ImGui_ImplVulkan_Init(&info, swapchain.overlayPass());
  // The font atlas, uploaded once.
  gpu::CommandBuffer upload(context, "imgui fonts");
  upload.begin();
  ImGui_ImplVulkan_CreateFontsTexture(upload.handle());
  upload.end();
  gpu::submitAndWait(context, upload);
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

ViewPanel::~ViewPanel() {
  vkDeviceWaitIdle(context_.device());
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

bool ViewPanel::wantsMouse() const { return visible && ImGui::GetIO().WantCaptureMouse; }
bool ViewPanel::wantsKeyboard() const { return visible && ImGui::GetIO().WantCaptureKeyboard; }

ViewPanel::Changes ViewPanel::build(Scene* scene, const GpuFrameStats& stats, const GpuFrameTimings& timings,
                                    int renderWidth, int renderHeight, const MeshInfo& mesh) {
  Changes changes;
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  layout.clear();
  auto remember = [&](const std::string& name) {
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    layout[name] = {lo.x, lo.y, hi.x, hi.y};
  };
  if (!visible) {
    ImGui::Render();
    return changes;
  }
  // Top left, as tall as its content or the window (then it scrolls).
  ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
  ImGui::SetNextWindowSizeConstraints(ImVec2(290, 0), ImVec2(290, ImGui::GetIO().DisplaySize.y));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("cellproj", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_AlwaysAutoResize);

  ImGui::PushItemWidth(200);
  ImGui::TextUnformatted("Methods");
  changes.methods |= methodCombo("subdivide", &scene->subdivide);
  remember("subdivide");
  changes.methods |= methodCombo("sort", &scene->sort);
  remember("sort");
  // The colour method needs no new renderer: it is the frame's. Two to a row.
  int column = 0;
  for (const MethodEntry<ColorMethod>& entry : Methods<ColorMethod>::entries) {
    if (!entry.implemented) continue;
    const std::string name(entry.name);
    if (column++ % 2) ImGui::SameLine(140);
    if (ImGui::RadioButton(name.c_str(), scene->color == entry.mode)) scene->color = entry.mode;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%.*s", int(entry.description.size()), entry.description.data());
    remember("color " + name);
  }

  // The field rendered: a list (every name visible, as ParaView's array
  // selector), the first one when the scene names none.
  if (mesh.fields.size() > 1) {
    ImGui::Separator();
    const std::string& current = scene->field.empty() ? mesh.fields.front() : scene->field;
    if (ImGui::BeginListBox("field", ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * float(std::min<size_t>(mesh.fields.size(), 4)) + 4))) {
      for (const std::string& name : mesh.fields) {
        if (ImGui::Selectable(name.c_str(), name == current) && name != current) {
          scene->field = name;
          changes.field = true;
        }
        remember("field " + name);
      }
      ImGui::EndListBox();
    }
  }
  // Time steps (Exodus) or states (SILO): the mesh is read again at the
  // step the slider is let go at.
  if (mesh.steps > 1) {
    ImGui::Separator();
    if (!ImGui::IsAnyItemActive() || step_ < 0) step_ = int(mesh.step);
    ImGui::SliderInt("time step", &step_, 0, int(mesh.steps) - 1);
    remember("time step");
    if (ImGui::IsItemDeactivatedAfterEdit() && uint64_t(step_) != mesh.step) {
      scene->timeStep = step_;
      changes.timeStep = true;
    }
    ImGui::Text("t = %.6g (step %llu of %llu)", mesh.time, (unsigned long long)mesh.step,
                (unsigned long long)mesh.steps);
  }

  ImGui::Separator();
  ImGui::TextUnformatted("Opacity: extinction over the scalar");
  std::vector<TransferPoint>& points = scene->transfer;
  const double s0 = points.front().s, s1 = points.back().s;
  double tauMax = 0;
  for (const TransferPoint& p : points) tauMax = std::max(tauMax, p.tau);
  tauMax = tauMax > 0 ? 1.25 * tauMax : 1.0;
  // As wide as the panel's content (less where its scrollbar shows).
  const ImVec2 canvas = ImGui::GetCursorScreenPos(), extent(std::max(ImGui::GetContentRegionAvail().x, 100.0f), 80);
  ImGui::InvisibleButton("opacity", extent, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  remember("opacity");
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(canvas, ImVec2(canvas.x + extent.x, canvas.y + extent.y), IM_COL32(30, 30, 30, 255));
  // The points' box, inset so that the end points lie inside the button.
  const float inset = 6.0f, boxWidth = extent.x - 2 * inset, boxHeight = extent.y - 2 * inset;
  auto toScreen = [&](double s, double tau) {
    const double x = s1 > s0 ? (s - s0) / (s1 - s0) : 0.5;
    return ImVec2(canvas.x + inset + float(x) * boxWidth, canvas.y + inset + boxHeight - float(tau / tauMax) * boxHeight);
  };
  for (size_t k = 0; k + 1 < points.size(); ++k)
    draw->AddLine(toScreen(points[k].s, points[k].tau), toScreen(points[k + 1].s, points[k + 1].tau),
                  IM_COL32(230, 230, 230, 255), 1.5f);
  for (size_t k = 0; k < points.size(); ++k) {
    const TransferPoint& p = points[k];
    const ImU32 colour = IM_COL32(int(std::clamp(p.r, 0.0, 1.0) * 255), int(std::clamp(p.g, 0.0, 1.0) * 255),
                                  int(std::clamp(p.b, 0.0, 1.0) * 255), 255);
    draw->AddCircleFilled(toScreen(p.s, p.tau), 5.0f, colour);
    draw->AddCircle(toScreen(p.s, p.tau), 5.0f, int(k) == selected_ ? IM_COL32(255, 255, 0, 255) : IM_COL32(0, 0, 0, 255));
    layout["point " + std::to_string(k)] = {toScreen(p.s, p.tau).x - 5, toScreen(p.s, p.tau).y - 5,
                                             toScreen(p.s, p.tau).x + 5, toScreen(p.s, p.tau).y + 5};
  }
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  auto nearest = [&]() {
    int best = -1;
    float bestDistance = 8.0f;
    for (size_t k = 0; k < points.size(); ++k) {
      const ImVec2 q = toScreen(points[k].s, points[k].tau);
      const float d = std::hypot(q.x - mouse.x, q.y - mouse.y);
      if (d < bestDistance) best = int(k), bestDistance = d;
    }
    return best;
  };
  // The box's range: up to 1.25 times the largest extinction now, so one
  // drag raises it by at most that much (a fixed range would not fit every
  // data set's units).
  const double mouseS = s0 + double((mouse.x - canvas.x - inset) / boxWidth) * (s1 - s0);
  const double mouseTau =
      std::clamp(double((canvas.y + inset + boxHeight - mouse.y) / boxHeight) * tauMax, 0.0, tauMax);
  if (ImGui::IsItemClicked(ImGuiMouseButton_Left) && ImGui::IsMousePosValid()) {
    selected_ = nearest();
    // A click away from the points adds one on the curve's box, its colour
    // interpolated between its neighbours.
    if (selected_ < 0 && int(points.size()) < glsl::kMaxTransferNodes && mouseS > s0 && mouseS < s1) {
      size_t k = 1;
      while (k < points.size() && points[k].s < mouseS) ++k;
      const TransferPoint &a = points[k - 1], &b = points[k];
      const double f = b.s > a.s ? (mouseS - a.s) / (b.s - a.s) : 0.5;
      points.insert(points.begin() + ptrdiff_t(k), TransferPoint{mouseS, a.r + f * (b.r - a.r), a.g + f * (b.g - a.g),
                                                                 a.b + f * (b.b - a.b), mouseTau});
      selected_ = int(k);
      changes.transfer = true;
    }
  }
  if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
    const int k = nearest();
    // The ends stay: they span the scalar range.
    if (k > 0 && k + 1 < int(points.size())) {
      points.erase(points.begin() + k);
      changes.transfer = true;
    }
    selected_ = -1;
  }
  // (No mouse position while the window is not focused: nothing to follow.)
  if (selected_ >= 0 && ImGui::IsItemActive() && ImGui::IsMousePosValid() &&
      ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
    TransferPoint& p = points[size_t(selected_)];
    p.tau = mouseTau;
    // Inner points move along the scalar too, between their neighbours.
    if (selected_ > 0 && selected_ + 1 < int(points.size()))
      p.s = std::clamp(mouseS, points[size_t(selected_) - 1].s, points[size_t(selected_) + 1].s);
  }
  // The renderer is made again once a drag ends (not at every step of it).
  if (ImGui::IsItemDeactivated() && selected_ >= 0) changes.transfer = true;
  ImGui::Text("s %.4g .. %.4g, extinction up to %.4g", s0, s1, tauMax / 1.25);

  const std::vector<Preset>& list = presets();
  if (ImGui::BeginCombo("colours", list[size_t(preset_)].name)) {
    for (size_t k = 0; k < list.size(); ++k)
      if (ImGui::Selectable(list[k].name, int(k) == preset_) && int(k) != preset_) {
        preset_ = int(k);
        if (!list[k].colours.empty()) {
          for (TransferPoint& p : points) {
            const std::array<float, 3> c = presetAt(list[k], s1 > s0 ? (p.s - s0) / (s1 - s0) : 0.0);
            p.r = c[0], p.g = c[1], p.b = c[2];
          }
          changes.transfer = true;
        }
      }
    ImGui::EndCombo();
  }
  remember("colours");

  ImGui::Separator();
  ImGui::Text("Frame %dx%d: %.1f ms", renderWidth, renderHeight, timings.total);
  ImGui::Text("view %.0f  sort %.0f  upload %.0f  gpu %.0f ms", timings.view, timings.sort, timings.upload, timings.gpu);
  ImGui::Text("cells %llu, problem %llu, pool %llu", (unsigned long long)stats.cells,
              (unsigned long long)stats.view.problemCells, (unsigned long long)stats.view.poolCells);
  ImGui::Text("drawn %llu, triangles %llu, cycles broken %llu", (unsigned long long)stats.drawnCells,
              (unsigned long long)stats.triangles, (unsigned long long)stats.cycleBreaks);
  if (scene->color == ColorMethod::Auto)
    ImGui::Text("auto: %llu pixel-exact, estimate %.2g", (unsigned long long)stats.autoColor.exactCells,
                stats.autoColor.estimate);
  changes.screenshot = ImGui::Button("Screenshot (F12)");
  remember("screenshot");
  ImGui::SameLine();
  changes.resetCamera = ImGui::Button("Reset camera (R)");
  remember("reset");
  ImGui::PopItemWidth();
  ImGui::End();
  ImGui::Render();
  return changes;
}

void ViewPanel::draw(VkCommandBuffer commands) {
  if (ImDrawData* data = ImGui::GetDrawData()) ImGui_ImplVulkan_RenderDrawData(data, commands);
}

}  // namespace cellproj
