// Scene files (DESIGN.md §5): TOML, strict (an unknown key, a wrong type or
// an unknown method value is an InputError naming the file, the line and
// the key), paths relative to the scene file, `--set key=value` overrides
// applied before validation.
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/core/camera.h"
#include "engine/core/math.h"
#include "engine/core/methods.h"
#include "engine/geom/geom.h"
#include "engine/io/generators.h"
#include "engine/io/readers.h"

namespace cellproj {

struct TransferPoint {
  double s, r, g, b, tau;  // scalar; colour; extinction per world unit
};

// camera.near where the scene does not set it: this fraction of the
// distance from camera.eye to camera.look_at (world units).
constexpr double kDefaultNearFraction = 1e-4;

// [regress] (`cellproj regress`): the truth a scene's image is held to and
// the bounds it must meet, each against the CPU reference of that truth
// (engine/core/image.h compareImages). A bound not given is not held.
struct RegressSpec {
  bool present = false;  // the scene has a [regress] table
  std::string truth = "linear";  // "linear" or "trilinear"
  double mean = std::numeric_limits<double>::infinity();  // mean absolute channel error
  double max = std::numeric_limits<double>::infinity();   // largest channel error
  double over = std::numeric_limits<double>::infinity();  // share of pixels off by more than 1/255, in [0, 1]
  int width = 0, height = 0;  // the size regress renders at; 0: the camera's
  // A diagnostic the render must print (a substring of one of its lines:
  // the geometry summary, the sort's warning, the frame's notes), for
  // scenes where a method is expected to fail and say so; empty: none.
  std::string expectMessage;
  // The geometry checks `cellproj check` runs by default (the exterior
  // closed, its self-intersections: CGAL) before the render, their results
  // in the summary line; off, the cheap ones only.
  bool expensiveChecks = false;
  // Temporal stability: `orbit` frames orbiting the camera `orbit_step`
  // degrees a frame, each frame's mean absolute difference from the mean
  // of its two neighbours (smooth motion cancels to first order, flicker
  // does not) held to `flicker`; 0 frames: none.
  int orbitFrames = 0;
  double orbitStep = 1.0;
  double flicker = std::numeric_limits<double>::infinity();
};

struct Scene {
  std::string file;      // the scene file as given
  std::string directory;  // where relative paths start

  // [mesh]
  std::string meshFile;      // resolved path, empty for a generator
  std::string solutionFile;  // PLOT3D solution, resolved; may be empty
  std::string generator;     // "twisted_shell", "box", "cell"
  TwistedShellParams shell;
  BoxParams box;
  CellParams cell;
  std::string field;         // empty: the mesh's first point field
  int component = -1;        // -1: magnitude of a vector field
  // Exodus time step or SILO time state (ReadOptions::timeStep): 0 the
  // first, negative from the last; -1 (the last) when not given.
  int64_t timeStep = -1;
  // mesh.cell_data: a cell field (mesh.field naming one) rendered averaged
  // to the points (false, "points", as VTK's cell-to-point filter and
  // ParaView's volume mapper do) or constant in each cell (true,
  // "constant": every cell's corners copied, each copy with its cell's
  // value; Mesh::pointIdentity keeps the topology).
  bool cellDataConstant = false;
  // mesh.displacements: Exodus displacements added to the coordinates
  // (ReadOptions::applyDisplacements; true, as ParaView, when not given).
  bool displacements = true;

  // [transfer]
  std::vector<TransferPoint> transfer;
  bool normalize = false;

  Camera camera;

  // [render]
  // The scene's methods (engine/core/methods.h); the defaults are the
  // paper's.
  SubdivideMode subdivide = SubdivideMode::Problem;
  SortMode sort = SortMode::Mpvonc;
  ColorMethod color = ColorMethod::ThickExact;
  CycleMode cycles = CycleMode::Split;
  // Quadrilaterals of whole cells warped past this (engine/geom quadWarp,
  // the measure `cellproj check` reports) are taken as their two triangles;
  // infinity (the key absent) keeps the paper's choice, every non-problem
  // quad whole.
  double warpTolerance = std::numeric_limits<double>::infinity();
  // color = "auto": the mean error (absolute, over pixels and channels, as
  // `cellproj render --compare` measures it) the image may have against the
  // linear truth, by the per-cell estimate of engine/render/auto_color.h.
  double maxError = 1e-3;
  Vec3 background{0.0};

  RegressSpec regress;
  // A hash (FNV-1a, 64 bits) of everything in the scene file, after the
  // overrides, but its [render] and [regress] tables: what the CPU
  // reference's image depends on besides the mesh file's bytes and the
  // size (`cellproj regress` caches references under it).
  uint64_t contentHash = 0;

  std::string meshDescription() const;
};

// overrides: "key.path=value", the value in TOML syntax or a bare string.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides);
// The same from the scene's text; `path` names it in messages, and relative
// paths start from its directory.
Scene loadSceneText(const std::string& text, const std::string& path, const std::vector<std::string>& overrides);

// A first look at a mesh file, as a scene's text (`cellproj scene FILE`;
// render and view open a file that is not a .toml through it): the field
// (empty: the first point field; a vector's magnitude) over its finite
// range in ParaView's Cool to Warm with a linear opacity ramp, and
// ParaView's reset camera closest (looking down -z at the bounds, y up, 30
// degrees). The mesh by its absolute path, so that the text works wherever
// it is saved. InputError for a file no
// reader takes, one without volume cells, or a field it lacks.
//
// A file without a point field is coloured by height: the field "Points"
// (its coordinates, as ParaView's Points array), component 2. A PLOT3D
// grid takes the solution named like it (combxyz.bin: combq.bin; x.xyz:
// x.q) when one is beside it.
struct MeshChoice {
  std::string field;                // --field NAME: mesh.field
  std::optional<int64_t> timeStep;  // --time-step N: mesh.time_step
};
std::string defaultSceneText(const std::string& meshFile, const MeshChoice& choice);

// The scalar range a first look spreads its transfer function over (and
// view's panel stretches it to for another field): the finite range, [0, 1]
// without finite values, and for a constant field [v - 1, v] (the value at
// the top of the ramp, so that the mesh shows).
FiniteRange firstLookRange(std::span<const double> scalar);

// loadScene for a .toml (the choice as overrides); otherwise the scene
// defaultSceneText makes of the mesh file, with the overrides.
Scene loadSceneOrMesh(const std::string& path, const std::vector<std::string>& overrides, const MeshChoice& choice);

// The field a scene names that is not in the file but made from it:
// "Points", the coordinates (3 components).
constexpr const char* kPointsField = "Points";

// Reads or generates the scene's mesh; checks that the named field exists.
LoadedMesh loadSceneMesh(const Scene& scene);

// The scene's mesh with its face topology and geometry checks: the cheap
// ones always, the expensive ones (exterior surface) when asked.
struct SceneMesh {
  LoadedMesh loaded;
  FaceTopology topology;
  GeometryReport report;
};
SceneMesh prepareSceneMesh(const Scene& scene, bool expensiveChecks);

// One line for the scene loader to print: cell counts and what the cheap
// checks found ("19000 cells (19000 hexahedra); 57938 of 59210 quads warped
// over 1e-3 (max 0.0152); 0 inverted; ...").
std::string geometrySummary(const LoadedMesh& loaded, const GeometryReport& report);

}  // namespace cellproj
