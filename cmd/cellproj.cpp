// cellproj: the renderer's command line (DESIGN.md §5). Exit 0 on success,
// 2 on bad input with one line on stderr naming the file and the problem.
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/methods.h"

namespace cellproj {
int runCheck(const std::vector<std::string>& args);
int runRender(const std::vector<std::string>& args);
int runBench(const std::vector<std::string>& args);
int runView(const std::vector<std::string>& args);
int runExport(const std::vector<std::string>& args);
int runRegress(const std::vector<std::string>& args);
int runSweep(const std::vector<std::string>& args);
int runScene(const std::vector<std::string>& args);
}

namespace {

constexpr const char* kUsage =
    "usage: cellproj check MESH|SCENE.toml [--solution Q] [--time-step N] [--cheap]\n"
    "       cellproj render SCENE.toml|MESH -o OUT.{png,exr} [--field NAME] [--time-step N] [--set key=value]... [--reference [linear|trilinear]]\n"
    "       cellproj bench SCENE.toml [--frames N] [--threads N] [--json]\n"
    "       cellproj view SCENE.toml|MESH [--field NAME] [--time-step N] [--set key=value]... [--device NAME] [--frames N] [--no-panel] [--shots DIR]\n"
    "       cellproj export SCENE.toml -o OUT.vtk [--tets] [--set key=value]...\n"
    "       cellproj regress [SCENE.toml|DIR]... [--out DIR] [--cache DIR] [--jobs N] [--device NAME]\n"
    "       cellproj sweep SCENE.toml -o DIR [--frames N] [--threads N] [--set key=value]... [--peers] [--device NAME]\n"
    "       cellproj scene MESH [--field NAME] [--time-step N] > SCENE.toml\n";

// The methods a scene's [render] keys take (--set render.KEY=NAME), from the
// tables of engine/core/methods.h.
template <class Mode>
std::string methodLines() {
  std::string lines = cellproj::concat("  render.", cellproj::Methods<Mode>::key, ":\n");
  for (const auto& entry : cellproj::Methods<Mode>::entries)
    lines += cellproj::concat("    ", entry.name, entry.implemented ? "" : " (not implemented yet)", ": ",
                              entry.description, "\n");
  return lines;
}

std::string usage() {
  return std::string(kUsage) + "methods (cheap to exact):\n" + methodLines<cellproj::SubdivideMode>() +
         methodLines<cellproj::SortMode>() + methodLines<cellproj::ColorMethod>() + methodLines<cellproj::CycleMode>();
}

// glibc gives the top of its heaps back to the system once more than
// 128 KB there is free, and grows them again at the next allocation. A
// driver that allocates and frees its per-frame memory (lavapipe's binned
// scenes) then pays for fresh zeroed pages every frame, and whether it
// does depends on the heap's layout at start-up: measured on spx_tet,
// thick-exact, a frame took 60 or 200 ms from one run to the next (3 to 6
// s of system time in 30 frames), 37-40 ms every run with these settings.
// The cost: up to 256 MB of freed heap kept (64 MB more at each growth).
void keepFreedMemory() {
  mallopt(M_TOP_PAD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace

int main(int argc, char** argv) {
  keepFreedMemory();
  if (argc < 2) {
    std::fputs(usage().c_str(), stderr);
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "check") return cellproj::runCheck(args);
    if (command == "render") return cellproj::runRender(args);
    if (command == "bench") return cellproj::runBench(args);
    if (command == "view") return cellproj::runView(args);
    if (command == "export") return cellproj::runExport(args);
    if (command == "regress") return cellproj::runRegress(args);
    if (command == "sweep") return cellproj::runSweep(args);
    if (command == "scene") return cellproj::runScene(args);
    if (command == "-h" || command == "--help" || command == "help") {
      std::fputs(usage().c_str(), stdout);
      return 0;
    }
    std::fprintf(stderr, "cellproj: unknown command '%s' (check, render, bench, view, export, regress, sweep, scene; --help for usage)\n", command.c_str());
    return 2;
  } catch (const cellproj::InputError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "cellproj: out of memory\n");
    return 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cellproj: %s\n", error.what());
    return 1;
  }
}
