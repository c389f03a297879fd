// `cellproj regress [SCENE|DIR ...] [--out DIR] [--cache DIR] [--jobs N]
//  [--device NAME]` (issue 13): every scene with a [regress] table (a
// directory: its *.toml files, recursively; none named: scenes/), rendered
// on the GPU with the scene's methods and compared with the CPU reference
// of its truth, held to its bounds. Writes DIR/report.html (a summary
// table, then per scene the actual, reference and false-colour difference
// images) and DIR/report.json. Exit 0 when every scene passes, 1 when any
// fails (named on stderr), 2 for bad input.
//
// References are cached in the cache directory under a hash of the scene
// (engine/io/scene.h contentHash), the truth, the size and the bytes of
// the mesh and solution files: a scene whose methods change is compared
// again without a new reference.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/core/hash.h"
#include "engine/core/methods.h"
#include "engine/core/timer.h"
#include "engine/gpu/context.h"
#include "engine/io/image_io.h"
#include "engine/io/scene.h"
#include "engine/reference/scene_reference.h"
#include "engine/render/frame_report.h"
#include "engine/render/gpu_renderer.h"
#include "engine/render/scene_render.h"

namespace cellproj {

namespace {

namespace fs = std::filesystem;

// Bumped whenever the CPU reference's images change, so that cached
// references made by an older build are not used.
constexpr const char* kReferenceVersion = "cellproj reference 1";

struct Case {
  std::string name;  // unique; the report's folder for the scene
  Scene scene;
  std::string referencePath;  // in the cache
  bool cached = false;
  // Filled as the case runs.
  Image actual, reference;
  ImageErrors errors;
  double referenceMs = 0;
  FrameReport frame;  // the rendered frame's statistics
  std::vector<std::string> failures;  // why it failed; empty: passed
  // What the render said: the geometry summary, the sort's warning, the
  // frame's notes ([regress] expect_message is looked for in these).
  std::vector<std::string> diagnostics;
  double flicker = 0;  // [regress] orbit: the largest frame's flicker
  int flickerFrame = 0;
};

// [regress] orbit: per inner frame of the orbit, its mean absolute
// difference (over pixels and channels) from the mean of the frames
// before and after it; the largest, and at which frame.
std::pair<double, int> orbitFlicker(GpuRenderer& renderer, const Scene& scene, ColorMethod color) {
  const RegressSpec& r = scene.regress;
  std::vector<Image> frames;
  for (int k = 0; k < r.orbitFrames; ++k)
    frames.push_back(renderer.render(orbitCamera(scene.camera, r.orbitStep * k), color, true, nullptr, nullptr));
  double worst = 0;
  int at = 0;
  for (int k = 1; k + 1 < r.orbitFrames; ++k) {
    double sum = 0;
    for (size_t p = 0; p < frames[size_t(k)].pixels.size(); ++p)
      for (int c = 0; c < 4; ++c)
        sum += std::abs(double(frames[size_t(k)].pixels[p][c]) -
                        0.5 * (double(frames[size_t(k - 1)].pixels[p][c]) + double(frames[size_t(k + 1)].pixels[p][c])));
    const double mean = sum / double(4 * frames[size_t(k)].pixels.size());
    if (mean > worst) {
      worst = mean;
      at = k;
    }
  }
  return {worst, at};
}

uint64_t hashFile(const std::string& path, uint64_t seed) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the file to hash it");
  std::string buffer(1 << 20, '\0');
  uint64_t hash = seed;
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    hash = fnv1a64(std::string_view(buffer.data(), size_t(in.gcount())), hash);
  }
  return hash;
}

std::string hexHash(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", (unsigned long long)hash);
  return text;
}

// The scene as regress renders it: at [regress].size when given.
Scene regressScene(Scene scene) {
  if (scene.regress.width > 0) {
    scene.camera.width = scene.regress.width;
    scene.camera.height = scene.regress.height;
  }
  return scene;
}

std::string referenceKey(const Scene& scene) {
  uint64_t hash = fnv1a64(kReferenceVersion);
  hash = fnv1a64(concat(hexHash(scene.contentHash), " ", scene.regress.truth, " ", scene.camera.width, "x",
                        scene.camera.height),
                 hash);
  if (!scene.meshFile.empty()) hash = hashFile(scene.meshFile, hash);
  if (!scene.solutionFile.empty()) hash = hashFile(scene.solutionFile, hash);
  return hexHash(hash);
}

// A scene's name in the report: its path below the directory it was
// found in (or its file name), without .toml, '/' as '-'.
std::string caseName(const fs::path& file, const fs::path& root) {
  std::string name = (root.empty() ? file.filename() : fs::relative(file, root)).replace_extension().generic_string();
  std::replace(name.begin(), name.end(), '/', '-');
  return name;
}

std::vector<Case> collectCases(const std::vector<std::string>& inputs) {
  std::vector<Case> cases;
  auto add = [&](const fs::path& file, const fs::path& root, bool named) {
    Scene scene = loadScene(file.string(), {});
    if (!scene.regress.present) {
      if (named) throw InputError(file.string(), "", "no [regress] table (the truth and bounds regress holds it to)");
      return;
    }
    Case c;
    c.name = caseName(file, root);
    for (int k = 2; std::any_of(cases.begin(), cases.end(), [&](const Case& o) { return o.name == c.name; }); ++k)
      c.name = concat(caseName(file, root), "-", k);
    c.scene = regressScene(std::move(scene));
    cases.push_back(std::move(c));
  };
  for (const std::string& input : inputs) {
    const fs::path path(input);
    if (fs::is_directory(path)) {
      std::vector<fs::path> files;
      for (const fs::directory_entry& entry : fs::recursive_directory_iterator(path))
        if (entry.is_regular_file() && entry.path().extension() == ".toml") files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& file : files) add(file, path, false);
    } else if (fs::is_regular_file(path)) {
      add(path, {}, true);
    } else {
      throw InputError(input, "", "no such scene file or directory");
    }
  }
  return cases;
}

std::string defaultCache() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return concat(xdg, "/cellproj/references");
  if (const char* home = std::getenv("HOME"); home && *home) return concat(home, "/.cache/cellproj/references");
  return ".cellproj-cache/references";
}

// Per pixel the largest channel error on a log scale: black at or below
// 1e-5, then blue, cyan, green (1/255 is about 10^-2.4, between green and
// yellow), yellow, red at 0.1 and above.
Image errorColours(const Image& a, const Image& b) {
  static constexpr float stops[6][3] = {{0, 0, 0}, {0.1f, 0.1f, 0.8f}, {0, 0.8f, 0.9f},
                                        {0.1f, 0.8f, 0.1f}, {1, 0.9f, 0}, {1, 0.05f, 0.05f}};
  Image out(a.width, a.height);
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    const double e = pixelError(a.pixels[k], b.pixels[k]);
    // log10(e) from -5 to -1 onto the stops 0 .. 5.
    const double t = std::clamp((std::log10(std::max(e, 1e-30)) + 5.0) / 4.0 * 5.0, 0.0, 5.0);
    const int i = std::min(4, int(t));
    const float f = float(t - i);
    glm::vec4 colour(1.0f);
    for (int c = 0; c < 3; ++c) colour[c] = stops[i][c] + f * (stops[i + 1][c] - stops[i][c]);
    out.pixels[k] = e <= 1e-5 ? glm::vec4(0, 0, 0, 1) : colour;
  }
  return out;
}

std::string escapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string methods(const Scene& s) {
  return concat(methodName(s.subdivide), " / ", methodName(s.sort), " / ", methodName(s.color), " / cycles ",
                methodName(s.cycles));
}

std::string bound(double value) { return std::isfinite(value) ? concat(value) : std::string("-"); }

// JSON: infinity (a bound not held) as null.
nlohmann::ordered_json jsonBound(double value) { return std::isfinite(value) ? nlohmann::ordered_json(value) : nullptr; }

void writeReport(const fs::path& out, const std::vector<Case>& cases) {
  const size_t failed = size_t(std::count_if(cases.begin(), cases.end(), [](const Case& c) { return !c.failures.empty(); }));
  std::ofstream html(out / "report.html");
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>cellproj regress</title>\n"
          "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
          "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}td.l,th.l{text-align:left}"
          ".pass{color:#080}.fail{color:#c00;font-weight:bold}figure{display:inline-block;margin:4px}"
          "figcaption{font-size:small}img{image-rendering:pixelated;border:1px solid #ccc}</style></head>\n<body>\n"
       << "<h1>cellproj regress: " << (cases.size() - failed) << " of " << cases.size() << " passed</h1>\n"
       << "<p>Each scene rendered on the GPU with its methods against the CPU reference of its truth. Errors are "
          "absolute, over the four premultiplied channels; <i>over</i> is the share of pixels with a channel off by "
          "more than 1/255. Difference images: the largest channel error per pixel, log scale, black at or below "
          "1e-5, blue 1e-4, cyan, green 1e-3 (1/255 between green and yellow), red at 0.1 and above.</p>\n"
       << "<table><tr><th class=\"l\">scene</th><th class=\"l\">methods</th><th>truth</th><th>mean</th><th>bound</th>"
          "<th>max</th><th>bound</th><th>over</th><th>bound</th><th>first frame ms</th><th>triangles</th>"
          "<th class=\"l\">result</th></tr>\n";
  for (const Case& c : cases) {
    const RegressSpec& r = c.scene.regress;
    char row[512];
    std::snprintf(row, sizeof row,
                  "<td>%s</td><td>%.3e</td><td>%s</td><td>%.4f</td><td>%s</td><td>%.4f</td><td>%s</td><td>%.1f</td>"
                  "<td>%llu</td>",
                  r.truth.c_str(), c.errors.mean, bound(r.mean).c_str(), c.errors.max, bound(r.max).c_str(),
                  c.errors.fractionOver, bound(r.over).c_str(), c.frame.median.total,
                  (unsigned long long)c.frame.last.triangles);
    std::string result = "<span class=\"pass\">pass</span>";
    if (!c.failures.empty()) {
      result = "<span class=\"fail\">FAIL</span>";
      for (const std::string& f : c.failures) result += "<br>" + escapeHtml(f);
    }
    html << "<tr><td class=\"l\"><a href=\"#" << escapeHtml(c.name) << "\">" << escapeHtml(c.name) << "</a></td>"
         << "<td class=\"l\">" << escapeHtml(methods(c.scene)) << "</td>" << row << "<td class=\"l\">" << result
         << "</td></tr>\n";
  }
  html << "</table>\n";
  for (const Case& c : cases) {
    const std::string dir = escapeHtml(c.name);
    html << "<h2 id=\"" << dir << "\">" << dir << "</h2>\n<p>" << escapeHtml(c.scene.file) << ", "
         << c.scene.camera.width << "x" << c.scene.camera.height << ", " << escapeHtml(methods(c.scene))
         << "; reference (" << escapeHtml(c.scene.regress.truth) << ") "
         << (c.cached ? "from the cache" : concat("made in ", int(c.referenceMs + 0.5), " ms")) << "</p>\n<ul>";
    for (const std::string& line : c.diagnostics) html << "<li>" << escapeHtml(line) << "</li>";
    html << "</ul>\n";
    for (const char* image : {"actual", "reference", "difference"})
      html << "<figure><img src=\"" << dir << "/" << image << ".png\" width=\"" << c.scene.camera.width
           << "\" height=\"" << c.scene.camera.height << "\" alt=\"" << image << "\"><figcaption>" << image
           << "</figcaption></figure>\n";
  }
  // For a headless browser's test: how many images there are and how many
  // decoded (tests/cmd/regress_report_test.sh).
  html << "<script>window.addEventListener('load',()=>{const i=[...document.images];"
          "document.body.dataset.images=i.length;"
          "document.body.dataset.loaded=i.filter(x=>x.complete&&x.naturalWidth>0).length;});</script>\n"
          "</body></html>\n";
  if (!html) throw InputError((out / "report.html").string(), "", "cannot write the report");

  nlohmann::ordered_json report;
  report["passed"] = cases.size() - failed;
  report["failed"] = failed;
  report["scenes"] = nlohmann::ordered_json::array();
  for (const Case& c : cases) {
    const RegressSpec& r = c.scene.regress;
    nlohmann::ordered_json scene;
    scene["name"] = c.name;
    scene["truth"] = r.truth;
    scene["mean"] = c.errors.mean;
    scene["max"] = c.errors.max;
    scene["over"] = c.errors.fractionOver;
    scene["bounds"] = {{"mean", jsonBound(r.mean)}, {"max", jsonBound(r.max)}, {"over", jsonBound(r.over)}};
    scene["passed"] = c.failures.empty();
    scene["failures"] = c.failures;
    scene["diagnostics"] = c.diagnostics;
    if (r.orbitFrames > 0) scene["flicker"] = {{"value", c.flicker}, {"frame", c.flickerFrame}, {"bound", jsonBound(r.flicker)}};
    scene["expect_message"] = r.expectMessage;
    scene["reference_cached"] = c.cached;
    scene["frame"] = frameReportJson(c.frame);
    report["scenes"].push_back(scene);
  }
  std::ofstream json(out / "report.json");
  json << report.dump(1) << "\n";
  if (!json) throw InputError((out / "report.json").string(), "", "cannot write the report");
}

}  // namespace

int runRegress(const std::vector<std::string>& args) {
  const std::string command = "cellproj regress";
  std::vector<std::string> inputs;
  std::string out = "regress-report", cache, device;
  int jobs = 1;
  ArgumentReader reader(command, args);
  while (reader.next()) {
    if (reader.is("--out"))
      out = reader.value("a directory");
    else if (reader.is("--cache"))
      cache = reader.value("a directory");
    else if (reader.is("--device"))
      device = reader.value("a device name");
    else if (reader.is("--jobs"))
      jobs = int(reader.integer("a count", 1, 64));
    else
      reader.positionals(&inputs);
  }
  if (inputs.empty()) inputs.push_back("scenes");
  if (cache.empty()) cache = defaultCache();
  std::vector<Case> cases = collectCases(inputs);
  if (cases.empty()) throw InputError(command, "command line", "no scene with a [regress] table in what was named");
  for (Case& c : cases) checkRenderSettings(c.scene);
  std::error_code error;
  fs::create_directories(cache, error);
  if (error) throw InputError(cache, "--cache", concat("cannot create the directory: ", error.message()));
  fs::create_directories(out, error);
  if (error) throw InputError(out, "--out", concat("cannot create the directory: ", error.message()));

  // The references not in the cache, `jobs` at a time, each on its share
  // of the hardware's threads.
  for (Case& c : cases) {
    c.referencePath = (fs::path(cache) / (referenceKey(c.scene) + ".exr")).string();
    c.cached = fs::is_regular_file(c.referencePath);
  }
  {
    std::mutex mutex;
    size_t next = 0;
    auto worker = [&]() {
      for (;;) {
        Case* c = nullptr;
        {
          std::lock_guard<std::mutex> lock(mutex);
          while (next < cases.size() && cases[next].cached) ++next;
          if (next == cases.size()) return;
          c = &cases[next++];
        }
        Timer timer;
        const SceneMesh sceneMesh = prepareSceneMesh(c->scene, false);
        ReferenceOptions options;
        options.threads = std::max(1, int(std::thread::hardware_concurrency()) / jobs);
        ReferenceStats stats;
        c->reference = renderSceneReference(c->scene, sceneMesh.loaded.mesh, c->scene.regress.truth, options, &stats);
        c->referenceMs = timer.elapsedMs();
        // Written under a temporary name, then renamed: a run cut off
        // leaves no half-written reference in the cache.
        const std::string partial = concat(c->referencePath, ".", getpid(), ".partial.exr");
        writeImage(partial, c->reference, Vec3(0.0));
        fs::rename(partial, c->referencePath);
      }
    };
    std::vector<std::thread> threads;
    for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
  }

  gpu::ContextOptions options;
  options.deviceName = device;
  gpu::Context context(options);
  size_t failed = 0;
  for (Case& c : cases) {
    if (c.cached) c.reference = readImage(c.referencePath);
    const SceneMesh sceneMesh = prepareSceneMesh(c.scene, c.scene.regress.expensiveChecks);
    RenderSetup setup = prepareRender(c.scene, sceneMesh.loaded.mesh);
    c.diagnostics.push_back(geometrySummary(sceneMesh.loaded, sceneMesh.report));
    const size_t messagesBefore = context.validationMessages().size();
    const std::unique_ptr<GpuRenderer> made = makeRenderer(context, setup, c.scene.camera.width, c.scene.camera.height);
    GpuRenderer& renderer = *made;
    GpuFrameStats stats;
    GpuFrameTimings timings;
    c.actual = renderer.render(c.scene.camera, setup.color, true, &stats, &timings);
    c.frame = singleFrame(context, c.scene, stats, timings, renderer.threads());
    if (const std::string warning = sortWarning(c.scene, renderer); !warning.empty()) c.diagnostics.push_back(warning);
    if (stats.cycleBreaks > 0)
      c.diagnostics.push_back(concat("the sort broke ", stats.cycleBreaks, " visibility cycles (cells drawn out of order)"));
    if (stats.gapEdges > 0)
      c.diagnostics.push_back(
          concat("the sort added ", stats.gapEdges, " edges across gaps between exterior faces (sxmpvo)"));
    if (stats.clippedNearPlane > 0)
      c.diagnostics.push_back(concat(stats.clippedNearPlane, " tetrahedra clipped at the near plane"));
    if (stats.culledNearPlane > 0)
      c.diagnostics.push_back(concat(stats.culledNearPlane, " cells wholly behind the near plane"));
    if (stats.overflowCells > 0)
      c.diagnostics.push_back(concat(stats.overflowCells, " cells needed more triangles than a cell may have"));
    if (c.reference.width != c.actual.width || c.reference.height != c.actual.height)
      throw InputError(c.referencePath, "", "the cached reference has another size than the scene's image");
    c.errors = compareImages(c.actual, c.reference);
    const RegressSpec& r = c.scene.regress;
    // A scene whose truth shows nothing would pass any bound.
    if (std::none_of(c.reference.pixels.begin(), c.reference.pixels.end(),
                     [](const glm::vec4& p) { return p.a > 0.0f; }))
      c.failures.push_back("the reference is empty: the camera sees no cell");
    if (!(c.errors.mean <= r.mean)) c.failures.push_back(concat("mean ", c.errors.mean, " > ", r.mean));
    if (!(c.errors.max <= r.max)) c.failures.push_back(concat("max ", c.errors.max, " > ", r.max));
    if (!(c.errors.fractionOver <= r.over)) c.failures.push_back(concat("over ", c.errors.fractionOver, " > ", r.over));
    if (!r.expectMessage.empty() &&
        std::none_of(c.diagnostics.begin(), c.diagnostics.end(),
                     [&](const std::string& line) { return line.find(r.expectMessage) != std::string::npos; }))
      c.failures.push_back(concat("expected a message with '", r.expectMessage, "'"));
    if (r.orbitFrames > 0) {
      std::tie(c.flicker, c.flickerFrame) = orbitFlicker(renderer, c.scene, setup.color);
      c.diagnostics.push_back(concat("orbit of ", r.orbitFrames, " frames, ", r.orbitStep, " degrees apart: flicker ",
                                     c.flicker, " at frame ", c.flickerFrame));
      if (!(c.flicker <= r.flicker)) c.failures.push_back(concat("flicker ", c.flicker, " > ", r.flicker));
    }
    const std::vector<std::string> messages = context.validationMessages();
    for (size_t k = messagesBefore; k < messages.size(); ++k) c.failures.push_back("validation: " + messages[k]);
    const fs::path dir = fs::path(out) / c.name;
    fs::create_directories(dir, error);
    if (error) throw InputError(dir.string(), "--out", concat("cannot create the directory: ", error.message()));
    writeImage((dir / "actual.png").string(), c.actual, c.scene.background);
    writeImage((dir / "reference.png").string(), c.reference, c.scene.background);
    writeImage((dir / "difference.png").string(), errorColours(c.actual, c.reference), Vec3(0.0));
    failed += !c.failures.empty();
    std::printf("%s %s: mean %.3e (bound %s), max %.3g (%s), over %.4f (%s); %s\n",
                c.failures.empty() ? "pass" : "FAIL", c.name.c_str(), c.errors.mean, bound(r.mean).c_str(),
                c.errors.max, bound(r.max).c_str(), c.errors.fractionOver, bound(r.over).c_str(),
                methods(c.scene).c_str());
    // Each scene's images are freed once written.
    c.actual = {};
    c.reference = {};
  }
  writeReport(out, cases);
  std::printf("%zu of %zu passed; report %s\n", cases.size() - failed, cases.size(),
              (fs::path(out) / "report.html").string().c_str());
  if (failed == 0) return 0;
  std::string names;
  for (const Case& c : cases)
    if (!c.failures.empty()) names += (names.empty() ? "" : ", ") + c.name;
  std::fprintf(stderr, "cellproj regress: %zu of %zu failed: %s\n", failed, cases.size(), names.c_str());
  return 1;
}

}  // namespace cellproj
