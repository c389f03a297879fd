// The three axes of choice (DESIGN.md §3: subdivide, sort, color), and how
// `problem`'s pool meets visibility cycles (`cycles`), each one table of {name, value, implemented, description}. The scene loader, the
// renderer, `view`'s key cycling, `bench --json`, the usage text and the
// README's list all read these tables, so that a new method is one entry
// here plus its code (pbrt registers each integrator once in the same way).
//
// A method that is not `implemented` is still a valid scene value (the
// schema knows it); the GPU path rejects it as bad input naming the key.
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

namespace cellproj {

enum class SubdivideMode : uint8_t { None, Problem, Faces, Tets, Auto };
enum class SortMode : uint8_t { Centroid, Mpvo, Mpvonc, Sxmpvo };
enum class CycleMode : uint8_t { Break, Split };
// The values are the shaders' kColor* (transfer_table.h; engine/render
// static_asserts that they agree). Auto is no shader's: it chooses
// thick-exact or pixel-exact per cell (engine/render/auto_color.h).
enum class ColorMethod : uint8_t { Average = 0, PixelExp = 1, ThickExact = 2, Preintegrated = 3, PixelExact = 4, Auto = 5 };

template <class Mode>
struct MethodEntry {
  std::string_view name;  // the scene file's value
  Mode mode;
  bool implemented;       // on the GPU path
  std::string_view description;
};

// Methods<Mode>::key is the scene key under [render]; ::entries the table,
// cheap to exact.
template <class Mode>
struct Methods;

template <>
struct Methods<SubdivideMode> {
  static constexpr std::string_view key = "subdivide";
  static constexpr MethodEntry<SubdivideMode> entries[] = {
      {"none", SubdivideMode::None, true,
       "nothing subdivided for the view or the sort: problem cells drawn as if convex (with the per-vertex colour "
       "methods, a cell no projection class takes is drawn as its tetrahedra in its place)"},
      {"problem", SubdivideMode::Problem, true,
       "the paper's: problem cells into tetrahedra (and, for the sort, folds seen from both sides and cycles), "
       "quads shared with them split"},
      {"faces", SubdivideMode::Faces, true, "as problem, and every other quad split into its two triangles"},
      {"tets", SubdivideMode::Tets, true, "every cell into tetrahedra"},
      {"auto", SubdivideMode::Auto, true,
       "as problem, but a cell problem would split stays whole where its estimated error (its opacity times its "
       "projected box) fits render.max_error (half of it with color = auto)"},
  };
};

template <>
struct Methods<SortMode> {
  static constexpr std::string_view key = "sort";
  static constexpr MethodEntry<SortMode> entries[] = {
      {"centroid", SortMode::Centroid, true, "centroid depth (radix sort); approximate"},
      {"mpvo", SortMode::Mpvo, true, "Williams' MPVO over shared faces; exact on convex meshes"},
      {"mpvonc", SortMode::Mpvonc, true, "MPVONC, depth first from the exterior cells; approximate on non-convex"},
      {"sxmpvo", SortMode::Sxmpvo, true, "MPVO with edges across gaps from scan-converted exterior faces; exact"},
  };
};

// What `problem` and `faces` do with the whole cells on a visibility cycle
// of the graph sorts (centroid has no cycles to meet).
template <>
struct Methods<CycleMode> {
  static constexpr std::string_view key = "cycles";
  static constexpr MethodEntry<CycleMode> entries[] = {
      {"break", CycleMode::Break, true,
       "problem's cells on a visibility cycle stay whole and the sort breaks each cycle (mpvo and sxmpvo at a "
       "cell the cycle's walk meets again, mpvonc by not following the edge that closes it): one sort, "
       "approximate where they overlap"},
      {"split", CycleMode::Split, true,
       "problem's cells on a visibility cycle are split into tetrahedra and the pool sorted again (the graph's "
       "strong components, at most 3 more times): no cycle left"},
  };
};

template <>
struct Methods<ColorMethod> {
  static constexpr std::string_view key = "color";
  static constexpr MethodEntry<ColorMethod> entries[] = {
      {"average", ColorMethod::Average, true,
       "Shirley-Tuchman: mean colour and opacity at thick vertices, interpolated"},
      {"pixel-exp", ColorMethod::PixelExp, true, "mean colour interpolated; opacity 1 - exp(-tau l) per pixel"},
      {"thick-exact", ColorMethod::ThickExact, true,
       "the paper's: exact colour at thick vertices, interpolated; opacity per pixel"},
      {"preintegrated", ColorMethod::Preintegrated, true,
       "per pixel, the ray through the cell's tetrahedra, each span looked up in a 64 x 64 x 128 table of "
       "(s front, s back, log l)"},
      {"pixel-exact", ColorMethod::PixelExact, true,
       "per pixel, the ray through the cell's tetrahedra, each span integrated through every breakpoint: "
       "the linear truth"},
      {"auto", ColorMethod::Auto, true,
       "per cell, thick-exact where its error estimate allows and pixel-exact elsewhere, so that the image's "
       "mean error stays under render.max_error"},
  };
};

// The entry named `name`, or nullptr.
template <class Mode>
constexpr const MethodEntry<Mode>* findMethod(std::string_view name) {
  for (const MethodEntry<Mode>& entry : Methods<Mode>::entries)
    if (entry.name == name) return &entry;
  return nullptr;
}

template <class Mode>
constexpr const MethodEntry<Mode>& methodEntry(Mode mode) {
  for (const MethodEntry<Mode>& entry : Methods<Mode>::entries)
    if (entry.mode == mode) return entry;
  return Methods<Mode>::entries[0];  // unreachable: every enumerator has an entry
}

template <class Mode>
constexpr std::string_view methodName(Mode mode) {
  return methodEntry(mode).name;
}

// The next implemented method after `mode`, in table order, wrapping
// (`view`'s keys).
template <class Mode>
constexpr Mode nextMethod(Mode mode) {
  constexpr std::span<const MethodEntry<Mode>> entries(Methods<Mode>::entries);
  size_t at = 0;
  while (at < entries.size() && entries[at].mode != mode) ++at;
  for (size_t step = 1; step <= entries.size(); ++step) {
    const MethodEntry<Mode>& next = entries[(at + step) % entries.size()];
    if (next.implemented) return next.mode;
  }
  return mode;
}

// Streams a method as its name (messages, test output).
template <class Mode, class = decltype(Methods<Mode>::key)>
std::ostream& operator<<(std::ostream& out, Mode mode) {
  return out << methodName(mode);
}

// "a, b, c": every name, or only the implemented ones.
template <class Mode>
std::string methodNames(bool implementedOnly) {
  std::string out;
  for (const MethodEntry<Mode>& entry : Methods<Mode>::entries) {
    if (implementedOnly && !entry.implemented) continue;
    if (!out.empty()) out += ", ";
    out += entry.name;
  }
  return out;
}

}  // namespace cellproj
