// `cellproj sweep SCENE.toml -o DIR [--frames N] [--threads N] [--set key=value]...
//  [--device NAME]` (issue 13): every implemented (subdivide, sort, color)
// combination, and `cycles = break` where it changes anything (problem and
// faces with a graph sort), benched as `bench` does (medians of total and
// floor over --frames, default 2; no pipelined frames) and scored against the CPU reference of both truths at the scene
// camera: mean, p99 and max of the per-pixel largest channel error, and
// the share of pixels off by more than 1/255. Writes DIR/sweep.csv,
// DIR/sweep.json (each row with its frame report) and, through
// tools/sweep_chart.py (python3-matplotlib), DIR/chart.png: ms against mean
// error, both logarithmic, one labelled marker per combination, the
// Pareto front drawn.
//
// --peers (python3-vtk9, `./bootstrap.sh --peers`): VTK's projected
// tetrahedra, ray caster and ZSweep draw the same mesh as its tetrahedra
// (cellproj export --tets) with the same camera and transfer function
// (tools/vtk_peer.py, --frames frames orbiting as bench's do, the median
// reported), scored against the same references and drawn on the same
// chart. Their images are 8-bit PNGs composited over the background, so
// they are scored over RGB against the references composited alike
// (VTK's values are written as they are, not sRGB-encoded).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "cmd/export.h"
#include "engine/core/error.h"
#include "engine/core/methods.h"
#include "engine/core/thread_pool.h"
#include "engine/core/timer.h"
#include "engine/gpu/context.h"
#include "engine/io/image_io.h"
#include "engine/io/scene.h"
#include "engine/reference/scene_reference.h"
#include "engine/render/frame_report.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

#ifndef CELLPROJ_TOOLS_DIR
#define CELLPROJ_TOOLS_DIR "tools"
#endif

namespace cellproj {

namespace {

namespace fs = std::filesystem;

// An image's error against a truth, per pixel the largest channel
// difference: mean over pixels and channels (compareImages), the 99th
// percentile and the largest of the per-pixel values, the share over 1/255.
struct Score {
  double mean = 0, p99 = 0, max = 0, over = 0;
};

// The 99th percentile of per-pixel errors (0 for none; reorders them).
float percentile99(std::vector<float>& perPixel) {
  if (perPixel.empty()) return 0;
  const size_t at = std::min(perPixel.size() - 1, size_t(0.99 * double(perPixel.size())));
  std::nth_element(perPixel.begin(), perPixel.begin() + std::ptrdiff_t(at), perPixel.end());
  return perPixel[at];
}

Score score(const Image& image, const Image& truth) {
  const ImageErrors e = compareImages(image, truth);
  std::vector<float> perPixel(image.pixels.size());
  for (size_t k = 0; k < perPixel.size(); ++k) perPixel[k] = float(pixelError(image.pixels[k], truth.pixels[k]));
  Score s;
  s.mean = e.mean;
  s.max = e.max;
  s.over = e.fractionOver;
  s.p99 = percentile99(perPixel);
  return s;
}

// score() for a peer's RGB image against a premultiplied reference
// composited over the background: per pixel the largest RGB difference,
// the mean over pixels and the three channels.
Score scoreRgb(const Image& image, const Image& truth, const Vec3& background) {
  Score s;
  std::vector<float> perPixel(image.pixels.size());
  double sum = 0;
  size_t over = 0;
  for (size_t k = 0; k < perPixel.size(); ++k) {
    const glm::vec4 t = truth.pixels[k];
    double largest = 0;
    for (int c = 0; c < 3; ++c) {
      const double composited = double(t[c]) + (1.0 - double(t.a)) * background[c];
      const double d = std::abs(double(image.pixels[k][c]) - composited);
      sum += d;
      largest = std::max(largest, d);
    }
    perPixel[k] = float(largest);
    s.max = std::max(s.max, largest);
    over += largest > 1.0 / 255.0;
  }
  if (perPixel.empty()) return s;
  s.mean = sum / double(3 * perPixel.size());
  s.over = double(over) / double(perPixel.size());
  s.p99 = percentile99(perPixel);
  return s;
}

struct Peer {
  std::string mapper;
  double medianMs = 0;
  Score linear, trilinear;
};

// VTK's three mappers on the scene's tetrahedra (the file comment); none
// when python3-vtk9 is missing (said once), and a mapper that fails is
// left out with its message.
std::vector<Peer> runPeers(const Scene& scene, const Mesh& sceneMesh, const fs::path& dir, int frames,
                           const Image& linear, const Image& trilinear) {
  std::vector<Peer> peers;
  if (std::system("/usr/bin/python3 -c 'import vtk' > /dev/null 2>&1") != 0) {
    std::fprintf(stderr, "cellproj sweep: --peers: python3-vtk9 is not installed (./bootstrap.sh --peers); no peers\n");
    return peers;
  }
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw InputError(dir.string(), "--peers", concat("cannot create the directory: ", error.message()));
  const std::string mesh = (dir / "mesh.vtk").string();
  writePeerMesh(scene, sceneMesh, mesh, true);
  for (const char* mapper : {"projected", "raycast", "zsweep"}) {
    const std::string png = (dir / concat(mapper, ".png")).string(), out = (dir / concat(mapper, ".json")).string();
    const std::string log = (dir / concat(mapper, ".log")).string();
    const std::string run = concat("/usr/bin/python3 ", CELLPROJ_TOOLS_DIR, "/vtk_peer.py '", mesh, "' --mapper ", mapper,
                                   " --frames ", frames, " -o '", png, "' > '", out, "' 2> '", log, "'");
    // VTK's own warnings (ZSweep writes thousands) go to the log.
    if (std::system(run.c_str()) != 0) {
      std::fprintf(stderr, "cellproj sweep: --peers: VTK's %s failed (%s; see %s)\n", mapper, run.c_str(), log.c_str());
      continue;
    }
    std::ifstream in(out);
    const nlohmann::json result = nlohmann::json::parse(in, nullptr, false);
    if (!result.is_object() || !result.contains("median_ms")) {
      std::fprintf(stderr, "cellproj sweep: --peers: %s: no median_ms\n", out.c_str());
      continue;
    }
    Image image = readImage(png);
    // readImage decodes sRGB; VTK wrote its values as they are.
    for (glm::vec4& p : image.pixels)
      for (int c = 0; c < 3; ++c) p[c] = float(linearToSrgb(p[c]));
    if (image.width != linear.width || image.height != linear.height) {
      std::fprintf(stderr, "cellproj sweep: --peers: %s is %dx%d, not the scene's %dx%d\n", png.c_str(), image.width,
                   image.height, linear.width, linear.height);
      continue;
    }
    Peer peer{mapper, result["median_ms"].get<double>(), scoreRgb(image, linear, scene.background),
              scoreRgb(image, trilinear, scene.background)};
    std::fprintf(stderr, "VTK %-36s %9.2f ms                  linear mean %.3e max %.4f\n", mapper, peer.medianMs,
                 peer.linear.mean, peer.linear.max);
    peers.push_back(peer);
  }
  return peers;
}

struct Row {
  SubdivideMode subdivide;
  SortMode sort;
  ColorMethod color;
  CycleMode cycles;
  FrameReport report;
  Score linear, trilinear;
  std::string label() const {
    std::string text = concat(methodName(subdivide), " ", methodName(sort), " ", methodName(color));
    if (color == ColorMethod::Auto || subdivide == SubdivideMode::Auto) text += concat(" E=", report.maxError);
    if (cycles == CycleMode::Break) text += " break";
    return text;
  }
};

template <class Mode>
std::vector<Mode> implemented() {
  std::vector<Mode> modes;
  for (const MethodEntry<Mode>& entry : Methods<Mode>::entries)
    if (entry.implemented) modes.push_back(entry.mode);
  return modes;
}

nlohmann::ordered_json scoreJson(const Score& s) {
  return {{"mean", s.mean}, {"p99", s.p99}, {"max", s.max}, {"over", s.over}};
}

}  // namespace

int runSweep(const std::vector<std::string>& args) {
  const std::string command = "cellproj sweep";
  std::string scenePath, out, device;
  std::vector<std::string> overrides;
  int frames = 2;
  int threads = ThreadPool::hardwareThreads();
  bool withPeers = false;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("-o"))
      out = reader.value("an output directory");
    else if (reader.is("--frames"))
      frames = int(reader.integer("a frame count", 1, 1000));
    else if (reader.is("--threads"))
      threads = int(reader.integer("a thread count", 1, 256));
    else if (reader.is("--peers"))
      withPeers = true;
    else if (!reader.sceneOption(&overrides, &device))
      reader.positional(&scenePath);
  }
  if (scenePath.empty() || out.empty()) throw InputError(command, "command line", "sweep needs SCENE.toml and -o DIR");
  const Scene base = loadScene(scenePath, overrides);
  if (out.find('\'') != std::string::npos) throw InputError(out, "-o", "a directory name with a quote is not supported");
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw InputError(out, "-o", concat("cannot create the directory: ", error.message()));

  Timer timer;
  gpu::ContextOptions options;
  options.deviceName = device;
  gpu::Context context(options);
  const SceneMesh sceneMesh = prepareSceneMesh(base, false);
  std::fprintf(stderr, "%s: %s\n", scenePath.c_str(), geometrySummary(sceneMesh.loaded, sceneMesh.report).c_str());
  // The two truths at the scene camera, once.
  ReferenceOptions referenceOptions;
  referenceOptions.threads = threads;
  ReferenceStats stats;
  const Image linear = renderSceneReference(base, sceneMesh.loaded.mesh, "linear", referenceOptions, &stats);
  const Image trilinear = renderSceneReference(base, sceneMesh.loaded.mesh, "trilinear", referenceOptions, &stats);
  std::fprintf(stderr, "cellproj sweep: references in %.0f ms\n", timer.elapsedMs());

  std::vector<Row> rows;
  for (SubdivideMode subdivide : implemented<SubdivideMode>())
    for (SortMode sort : implemented<SortMode>())
      for (CycleMode cycles : implemented<CycleMode>()) {
        // `break` differs from `split` only where `problem` (or `faces`)
        // meets a graph sort's cycles.
        const bool cyclesMatter = (subdivide == SubdivideMode::Problem || subdivide == SubdivideMode::Faces ||
                                   subdivide == SubdivideMode::Auto) &&
                                  sort != SortMode::Centroid;
        if (cycles != CycleMode::Split && !cyclesMatter) continue;
        Scene scene = base;
        scene.subdivide = subdivide;
        scene.sort = sort;
        scene.cycles = cycles;
        const RenderSetup setup = prepareRender(scene, sceneMesh.loaded.mesh);
        // One renderer for every colour method: the colour is a frame's.
        const std::unique_ptr<GpuRenderer> made = makeRenderer(context, setup, scene.camera.width, scene.camera.height);
        GpuRenderer& renderer = *made;
        renderer.setThreads(threads);
        for (ColorMethod color : implemented<ColorMethod>()) {
          // subdivide = auto only with color = auto (the one "choose for
          // me" row per sort: the sweep stays within 5 minutes).
          if (subdivide == SubdivideMode::Auto && color != ColorMethod::Auto) continue;
          Row row{subdivide, sort, color, cycles, {}, {}, {}};
          scene.color = color;
          GpuFrameStats frameStats;
          const Image image = renderer.render(scene.camera, color, true, &frameStats, nullptr);
          row.linear = score(image, linear);
          row.trilinear = score(image, trilinear);
          // The frame read back above is the first warm-up.
          row.report = benchFrames(context, renderer, scene, color, {.frames = frames, .warmups = 1, .pipelined = false});
          row.report.scene = scenePath;
          std::fprintf(stderr, "%-40s %9.2f ms (floor %7.2f)  linear mean %.3e max %.4f\n", row.label().c_str(),
                       row.report.median.total, row.report.floor, row.linear.mean, row.linear.max);
          rows.push_back(std::move(row));
        }
      }
  for (const std::string& message : context.validationMessages()) std::fprintf(stderr, "validation: %s\n", message.c_str());
  const std::vector<Peer> peers =
      withPeers ? runPeers(base, sceneMesh.loaded.mesh, fs::path(out) / "peers", frames, linear, trilinear)
                : std::vector<Peer>{};

  std::ofstream csv(fs::path(out) / "sweep.csv");
  csv << "subdivide,sort,color,cycles,total_ms,floor_ms,pipelined_ms,triangles,"
         "linear_mean,linear_p99,linear_max,linear_over,trilinear_mean,trilinear_p99,trilinear_max,trilinear_over\n";
  nlohmann::ordered_json json;
  json["scene"] = scenePath;
  json["device"] = context.deviceName();
  json["width"] = base.camera.width;
  json["height"] = base.camera.height;
  json["frames"] = frames;
  json["rows"] = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%s,%s,%.3f,%.3f,%.3f,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                  methodName(r.subdivide).data(), methodName(r.sort).data(), methodName(r.color).data(),
                  methodName(r.cycles).data(), r.report.median.total, r.report.floor, r.report.pipelined,
                  (unsigned long long)r.report.last.triangles, r.linear.mean, r.linear.p99, r.linear.max,
                  r.linear.over, r.trilinear.mean, r.trilinear.p99, r.trilinear.max, r.trilinear.over);
    csv << line;
    nlohmann::ordered_json row;
    row["label"] = r.label();
    row["subdivide"] = methodName(r.subdivide);
    row["sort"] = methodName(r.sort);
    row["color"] = methodName(r.color);
    row["cycles"] = methodName(r.cycles);
    row["total_ms"] = r.report.median.total;
    row["floor_ms"] = r.report.floor;
    row["error"] = {{"linear", scoreJson(r.linear)}, {"trilinear", scoreJson(r.trilinear)}};
    row["frame"] = frameReportJson(r.report);
    json["rows"].push_back(row);
  }
  json["peers"] = nlohmann::ordered_json::array();
  for (const Peer& p : peers) {
    char line[512];
    std::snprintf(line, sizeof line, "vtk,%s,-,-,%.3f,0,0,0,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                  p.mapper.c_str(), p.medianMs, p.linear.mean, p.linear.p99, p.linear.max, p.linear.over,
                  p.trilinear.mean, p.trilinear.p99, p.trilinear.max, p.trilinear.over);
    csv << line;
    json["peers"].push_back({{"label", concat("VTK ", p.mapper)},
                             {"mapper", p.mapper},
                             {"total_ms", p.medianMs},
                             {"error", {{"linear", scoreJson(p.linear)}, {"trilinear", scoreJson(p.trilinear)}}}});
  }
  if (!csv) throw InputError((fs::path(out) / "sweep.csv").string(), "", "cannot write the table");
  const fs::path jsonPath = fs::path(out) / "sweep.json";
  std::ofstream(jsonPath) << json.dump(1) << "\n";
  std::fprintf(stderr, "cellproj sweep: %zu rows in %.0f s; %s\n", rows.size(), timer.elapsedMs() / 1000.0,
               (fs::path(out) / "sweep.csv").string().c_str());
  // The chart: matplotlib from Debian's python3 (not a python3 earlier on
  // PATH, which may lack it).
  const std::string chart = (fs::path(out) / "chart.png").string();
  const std::string plot = concat("/usr/bin/python3 ", CELLPROJ_TOOLS_DIR, "/sweep_chart.py '", jsonPath.string(), "' '",
                                  chart, "'");
  if (std::system(plot.c_str()) != 0) {
    std::fprintf(stderr, "cellproj sweep: the chart failed (%s)\n", plot.c_str());
    return 1;
  }
  const bool clean = context.validationMessages().empty();
  return clean ? 0 : 1;
}

}  // namespace cellproj
