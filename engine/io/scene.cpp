#include "engine/io/scene.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "engine/core/error.h"
#include "engine/core/hash.h"
#include "engine/mesh/topology.h"

namespace cellproj {

namespace {

std::string joined(const std::set<std::string>& values) {
  std::string out;
  for (const std::string& v : values) out += (out.empty() ? "" : ", ") + v;
  return out;
}

// Validates one table against the keys the schema knows, reading typed
// values; every message names the file, the line and the dotted key.
class TableReader {
 public:
  TableReader(const std::string& file, const toml::table& table, std::string prefix)
      : file_(file), table_(table), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& key, const toml::node* node, const std::string& problem) const {
    throw InputError(file_, where(key, node), problem);
  }

  std::string where(const std::string& key, const toml::node* node) const {
    const std::string dotted = prefix_.empty() ? key : prefix_ + "." + key;
    if (!node) return "key " + dotted + " (its default)";
    const auto line = node->source().begin.line;
    if (line == 0) return "key " + dotted + " (from --set)";
    return "line " + std::to_string(line) + ": key " + dotted;
  }

  const toml::node* get(const std::string& key) {
    known_.insert(key);
    return table_.get(key);
  }

  void string(const std::string& key, std::string* out) {
    if (const toml::node* node = get(key)) {
      if (!node->is_string()) fail(key, node, "expected a string");
      *out = node->as_string()->get();
    }
  }
  void choice(const std::string& key, const std::set<std::string>& values, std::string* out) {
    const toml::node* node = get(key);
    string(key, out);
    if (node && !values.count(*out)) fail(key, node, concat("unknown value '", *out, "' (one of ", joined(values), ")"));
  }
  // A method axis (engine/core/methods.h): any name of its table.
  template <class Mode>
  void method(Mode* out) {
    const std::string key(Methods<Mode>::key);
    const toml::node* node = get(key);
    std::string name;
    string(key, &name);
    if (!node) return;
    const MethodEntry<Mode>* entry = findMethod<Mode>(name);
    if (!entry) fail(key, node, concat("unknown value '", name, "' (one of ", methodNames<Mode>(false), ")"));
    *out = entry->mode;
  }
  void number(const std::string& key, double* out) {
    if (const toml::node* node = get(key)) *out = asNumber(key, node);
  }
  void integer(const std::string& key, int64_t lo, int64_t hi, int64_t* out) {
    if (const toml::node* node = get(key)) {
      if (!node->is_integer()) fail(key, node, "expected an integer");
      *out = node->as_integer()->get();
      if (*out < lo || *out > hi) fail(key, node, concat("value ", *out, " outside [", lo, ", ", hi, "]"));
    }
  }
  void boolean(const std::string& key, bool* out) {
    if (const toml::node* node = get(key)) {
      if (!node->is_boolean()) fail(key, node, "expected true or false");
      *out = node->as_boolean()->get();
    }
  }
  template <size_t N>
  void numbers(const std::string& key, std::array<double, N>* out) {
    if (const toml::node* node = get(key)) {
      const toml::array* array = node->as_array();
      if (!array || array->size() != N) fail(key, node, concat("expected an array of ", N, " numbers"));
      for (size_t k = 0; k < N; ++k) (*out)[k] = asNumber(key, array->get(k));
    }
  }
  void vec3(const std::string& key, Vec3* out) {
    std::array<double, 3> values{out->x, out->y, out->z};
    numbers(key, &values);
    *out = {values[0], values[1], values[2]};
  }
  void integers3(const std::string& key, std::array<int64_t, 3>* out) {
    if (const toml::node* node = get(key)) {
      const toml::array* array = node->as_array();
      if (!array || array->size() != 3) fail(key, node, "expected an array of 3 integers");
      for (size_t k = 0; k < 3; ++k) {
        const toml::node* item = array->get(k);
        if (!item->is_integer()) fail(key, node, "expected an array of 3 integers");
        (*out)[k] = item->as_integer()->get();
      }
    }
  }
  // An array of arrays of N integers, at most `limit` of them.
  template <size_t N>
  void integerRows(const std::string& key, size_t limit, std::vector<std::array<int64_t, N>>* out) {
    const toml::node* node = get(key);
    if (!node) return;
    const std::string what = concat("expected an array of arrays of ", N, " integers");
    const toml::array* rows = node->as_array();
    if (!rows) fail(key, node, what);
    if (rows->size() > limit) fail(key, node, concat(rows->size(), " entries, at most ", limit));
    out->clear();
    for (const toml::node& row : *rows) {
      const toml::array* items = row.as_array();
      if (!items || items->size() != N) fail(key, &row, what);
      std::array<int64_t, N> values{};
      for (size_t k = 0; k < N; ++k) {
        const toml::node* item = items->get(k);
        if (!item->is_integer()) fail(key, &row, what);
        values[k] = item->as_integer()->get();
      }
      out->push_back(values);
    }
  }
  // Every key present must have been asked for.
  void rejectUnknown() const {
    for (auto&& [key, node] : table_) {
      const std::string name(key.str());
      if (!known_.count(name)) fail(name, &node, "unknown key");
    }
  }

 private:
  double asNumber(const std::string& key, const toml::node* node) const {
    double value;
    if (node->is_integer())
      value = double(node->as_integer()->get());
    else if (node->is_floating_point())
      value = node->as_floating_point()->get();
    else
      fail(key, node, "expected a number");
    if (!std::isfinite(value)) fail(key, node, "expected a finite number");
    return value;
  }

  const std::string& file_;
  const toml::table& table_;
  std::string prefix_;
  std::set<std::string> known_;
};

const toml::table* subTable(TableReader& reader, const std::string& key) {
  const toml::node* node = reader.get(key);
  if (!node) return nullptr;
  if (!node->is_table()) reader.fail(key, node, "expected a table");
  return node->as_table();
}

void applyOverride(const std::string& file, toml::table& root, const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(file, "--set " + text, "expected key=value");
  const std::string key = text.substr(0, eq), valueText = text.substr(eq + 1);
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const std::string& part : parts)
    if (part.empty()) throw InputError(file, "--set " + text, "empty part in key");
  // The value as TOML ("[1, 2]", "3.5", "true", "\"x\""), else a bare string.
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + valueText);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", valueText);
  }
  toml::node* value = parsed.get("v");
  toml::table* table = &root;
  for (size_t k = 0; k + 1 < parts.size(); ++k) {
    toml::node* next = table->get(parts[k]);
    if (!next) {
      table->insert(parts[k], toml::table{});
      next = table->get(parts[k]);
    }
    if (!next->is_table()) throw InputError(file, "--set " + text, concat("'", parts[k], "' is not a table"));
    table = next->as_table();
  }
  // Nodes made here carry no source line: messages then say "from --set".
  value->visit([&](auto&& v) { table->insert_or_assign(parts.back(), v); });
}

std::string resolve(const std::string& directory, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(directory) / path).lexically_normal().string();
}

}  // namespace

std::string Scene::meshDescription() const {
  if (!generator.empty()) return "generator " + generator;
  return solutionFile.empty() ? meshFile : meshFile + " + " + solutionFile;
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "cannot open the scene file");
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw InputError(path, "", "cannot read the scene file");
  return loadSceneText(text, path, overrides);
}

namespace {

// ParaView's "Cool to Warm" (Moreland's diverging map) at 0, 0.5 and 1.
constexpr double kCoolToWarm[3][3] = {{0.230, 0.299, 0.754}, {0.865, 0.865, 0.865}, {0.706, 0.016, 0.150}};

}  // namespace

Scene loadSceneOrMesh(const std::string& path, const std::vector<std::string>& overrides, const MeshChoice& choice) {
  const bool toml = path.size() >= 5 && path.compare(path.size() - 5, 5, ".toml") == 0;
  if (toml) {
    std::vector<std::string> withChoice = overrides;
    if (!choice.field.empty()) withChoice.push_back("mesh.field=" + choice.field);
    if (choice.timeStep) withChoice.push_back(concat("mesh.time_step=", *choice.timeStep));
    return loadScene(path, withChoice);
  }
  return loadSceneText(defaultSceneText(path, choice), path, overrides);
}

namespace {

// The coordinates as a field: kPointsField, 3 components, as ParaView's
// Points array.
FieldArray coordinatesField(const Mesh& mesh) {
  FieldArray points{kPointsField, 3, {}};
  points.values.reserve(mesh.points.size() * 3);
  for (const Vec3& p : mesh.points) points.values.insert(points.values.end(), {p.x, p.y, p.z});
  return points;
}

// The solution beside a PLOT3D grid, or the grid beside a solution, by the
// names NASA's and VTK's data use (combxyz.bin and combq.bin, multi-bin.xyz
// and multi-bin.q): the last `from` of the file name as `to`; empty when
// there is no such file.
std::string plot3dFileBeside(const std::string& file, const char* from, const char* to) {
  const std::filesystem::path path(file);
  std::string name = path.filename().string();
  const size_t at = name.rfind(from);
  if (at == std::string::npos) return "";
  name.replace(at, std::strlen(from), to);
  const std::filesystem::path beside = path.parent_path() / name;
  std::error_code error;
  return beside != path && std::filesystem::is_regular_file(beside, error) ? beside.string() : "";
}

}  // namespace

FiniteRange firstLookRange(std::span<const double> scalar) {
  FiniteRange range = finiteRange(scalar);
  if (range.empty()) return {0.0, 1.0};
  // A constant field (z1plt's stresses before the impact) sits at the top
  // of its ramp, so that the mesh shows as a uniform fog rather than not at all.
  if (range.high == range.low) range.low = range.high - 1;
  return range;
}

std::string defaultSceneText(const std::string& meshFile, const MeshChoice& choice) {
  const std::string& fieldName = choice.field;
  std::string gridFile = meshFile, solution, note;
  LoadedMesh loaded;
  try {
    loaded = readMeshFile(meshFile, ReadOptions{choice.timeStep.value_or(-1), fieldName, fieldName.empty()});
  } catch (const InputError& error) {
    // A PLOT3D solution on its own (no magic number says so): with the grid
    // beside it, that grid and this solution; otherwise what the readers said.
    gridFile = plot3dFileBeside(meshFile, "q", "xyz");
    if (gridFile.empty()) throw;
    try {
      loaded = readPlot3d(gridFile, meshFile);
    } catch (const InputError&) {
      throw error;
    }
    solution = meshFile;
    note = concat("# A PLOT3D solution; the grid beside it: ", gridFile, "\n");
  }
  if (loaded.format == "plot3d" && loaded.mesh.pointFields.empty()) {
    solution = plot3dFileBeside(meshFile, "xyz", "q");
    if (!solution.empty()) {
      loaded = readPlot3d(meshFile, solution);
      note = concat("# The PLOT3D solution beside the grid: ", solution, "\n");
    }
  }
  const Mesh& mesh = loaded.mesh;
  if (mesh.cellCount() == 0) throw InputError(meshFile, "", "no volume cells to show");
  int component = -1;
  const FieldArray* field = mesh.pointFieldOrFirst(fieldName);
  FieldArray points;
  if (!field && (fieldName.empty() || fieldName == kPointsField)) {
    // Without a field, height: z of the coordinates.
    points = coordinatesField(mesh);
    field = &points;
    component = 2;
    if (fieldName.empty()) note += "# The file has no point field: coloured by height (z of its Points).\n";
  }
  if (!field)
    throw InputError(meshFile, "--field " + fieldName,
                     concat("no field '", fieldName, "' (it has: ", mesh.pointFieldNames(), ")"));
  const FiniteRange range = firstLookRange(scalarFromField(*field, component));
  const double low = range.low, high = range.high;
  // The bounds of the volume cells (a file's points may also serve cells
  // the reader skipped, or none).
  Vec3 lo(INFINITY), hi(-INFINITY);
  for (uint32_t id : mesh.connectivity) lo = glm::min(lo, mesh.points[id]), hi = glm::max(hi, mesh.points[id]);
  const Vec3 centre = 0.5 * (lo + hi);
  const double diagonal = std::max(glm::length(hi - lo), 1e-30);
  // ParaView's "reset camera closest": looking down -z at the bounds'
  // centre, y up, a 30-degree view, as near as the box's corners all fit
  // the 641 x 465 view with 5 % to spare (its plain reset camera fits the
  // bounding sphere, which leaves a long mesh seen end on a few pixels:
  // curv3d.silo covered 4 % of the view).
  const double fov = 30.0, width = 641.0, height = 465.0;
  const double tanHalf = std::tan(fov * 3.14159265358979323846 / 360.0);
  const Vec3 half = 0.5 * (hi - lo);
  const double distance =
      half.z + 1.05 * std::max({half.x / (tanHalf * width / height), half.y / tanHalf, 1e-3 * diagonal});
  // Opacity ramps from 0 at the lowest value to an extinction that makes
  // the mesh's diagonal 8 optical depths at the highest.
  const double tauMax = 8.0 / diagonal;
  auto absolute = [](const std::string& file) {
    return toml::value<std::string>(std::filesystem::absolute(file).lexically_normal().string());
  };
  std::string text = concat("# cellproj scene ", meshFile, ": a first look (cellproj scene writes it).\n", note,
                            "version = 1\n\n[mesh]\nfile = ", absolute(gridFile));
  if (!solution.empty()) text += concat("\nsolution = ", absolute(solution));
  text += concat("\nfield = ", toml::value<std::string>(field->name));
  if (component >= 0) text += concat("\ncomponent = ", component);
  if (loaded.timeSteps)
    text += concat("\ntime_step = ", choice.timeStep.value_or(-1), "  # of ", loaded.timeSteps, " (0 to ",
                   loaded.timeSteps - 1, ", or negative from the last)");
  text += "\n\n[transfer]\n# ParaView's Cool to Warm over the field's range; opacity a linear ramp.\npoints = [ ";
  for (int k = 0; k < 3; ++k) {
    char row[256];
    std::snprintf(row, sizeof row, "%s[%.9g, %.3f, %.3f, %.3f, %.9g]", k ? ",\n           " : "",
                  low + 0.5 * k * (high - low), kCoolToWarm[k][0], kCoolToWarm[k][1], kCoolToWarm[k][2],
                  0.5 * k * tauMax);
    text += row;
  }
  char camera[512];
  std::snprintf(camera, sizeof camera,
                " ]\n\n[camera]\neye = [%.17g, %.17g, %.17g]\nlook_at = [%.17g, %.17g, %.17g]\nup = [0.0, 1.0, 0.0]\n"
                "fov_y = 30.0\nwidth = 641\nheight = 465\n",
                centre.x, centre.y, centre.z + distance, centre.x, centre.y, centre.z);
  text += camera;
  return text;
}

Scene loadSceneText(const std::string& text, const std::string& path, const std::vector<std::string>& overrides) {
  Scene scene;
  scene.file = path;
  scene.directory = std::filesystem::path(path).parent_path().string();
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& error) {
    throw InputError(path, atLine(error.source().begin.line), std::string(error.description()));
  }
  for (const std::string& text : overrides) applyOverride(path, root, text);

  TableReader top(path, root, "");
  int64_t version = 1;
  top.integer("version", 1, 1, &version);

  const toml::table* mesh = subTable(top, "mesh");
  if (!mesh) throw InputError(path, "", "no [mesh] section");
  {
    TableReader reader(path, *mesh, "mesh");
    std::string file;
    reader.string("file", &file);
    reader.string("generator", &scene.generator);
    std::string solution;
    reader.string("solution", &solution);
    reader.string("field", &scene.field);
    reader.integer("time_step", -(int64_t(1) << 31), (int64_t(1) << 31) - 1, &scene.timeStep);
    reader.boolean("displacements", &scene.displacements);
    if (const toml::node* node = reader.get("cell_data")) {
      const std::optional<std::string> value = node->value<std::string>();
      if (!value || (*value != "points" && *value != "constant"))
        reader.fail("cell_data", node, "expected \"points\" or \"constant\"");
      scene.cellDataConstant = *value == "constant";
    }
    if (const toml::node* node = reader.get("component")) {
      if (node->is_string() && node->as_string()->get() == "magnitude")
        scene.component = -1;
      else if (node->is_integer() && node->as_integer()->get() >= 0 && node->as_integer()->get() <= 2)
        scene.component = int(node->as_integer()->get());
      else
        reader.fail("component", node, "expected \"magnitude\", 0, 1 or 2");
    }
    if (file.empty() == scene.generator.empty())
      reader.fail(file.empty() ? "file" : "generator", reader.get(file.empty() ? "generator" : "file"),
                  "exactly one of mesh.file and mesh.generator is needed");
    scene.meshFile = resolve(scene.directory, file);
    scene.solutionFile = resolve(scene.directory, solution);
    const toml::table* params = subTable(reader, "params");
    if (params && scene.generator.empty()) reader.fail("params", reader.get("params"), "params need a generator");
    toml::table empty;
    TableReader p(path, params ? *params : empty, "mesh.params");
    if (scene.generator == "twisted_shell") {
      p.integers3("cells", &scene.shell.cells);
      p.number("r0", &scene.shell.r0);
      p.number("r1", &scene.shell.r1);
      p.number("height", &scene.shell.height);
      p.number("twist_deg", &scene.shell.twistDeg);
      p.number("a", &scene.shell.a);
      p.number("b", &scene.shell.b);
    } else if (scene.generator == "box") {
      p.integers3("cells", &scene.box.cells);
      p.numbers("size", &scene.box.size);
      p.numbers("origin", &scene.box.origin);
      p.number("twist_deg", &scene.box.twistDeg);
      p.boolean("tets", &scene.box.tets);
      p.numbers("gradient", &scene.box.gradient);
      p.number("offset", &scene.box.offset);
      p.integerRows("holes", 1024, &scene.box.holes);
      // Checked here too, so that the message names the scene's line.
      for (const auto& hole : scene.box.holes)
        if (const std::string problem = boxHoleProblem(hole, scene.box.cells); !problem.empty())
          p.fail("holes", p.get("holes"), problem);
    } else if (scene.generator == "cell") {
      p.string("type", &scene.cell.type);
      p.number("size", &scene.cell.size);
      p.numbers("gradient", &scene.cell.gradient);
      p.number("offset", &scene.cell.offset);
    } else if (!scene.generator.empty()) {
      reader.fail("generator", reader.get("generator"),
                  concat("unknown generator '", scene.generator, "' (twisted_shell, box or cell)"));
    }
    p.rejectUnknown();
    reader.rejectUnknown();
  }

  if (const toml::table* transfer = subTable(top, "transfer")) {
    TableReader reader(path, *transfer, "transfer");
    reader.boolean("normalize", &scene.normalize);
    if (const toml::node* node = reader.get("points")) {
      const toml::array* array = node->as_array();
      if (!array || array->empty()) reader.fail("points", node, "expected an array of [s, r, g, b, tau] points");
      for (const toml::node& item : *array) {
        const toml::array* point = item.as_array();
        if (!point || point->size() != 5) reader.fail("points", &item, "each point is [s, r, g, b, tau]");
        double v[5];
        for (size_t k = 0; k < 5; ++k) {
          const toml::node* x = point->get(k);
          if (x->is_integer())
            v[k] = double(x->as_integer()->get());
          else if (x->is_floating_point())
            v[k] = x->as_floating_point()->get();
          else
            reader.fail("points", &item, "each point is five numbers [s, r, g, b, tau]");
          if (!std::isfinite(v[k])) reader.fail("points", &item, "transfer function values must be finite");
        }
        if (v[1] < 0 || v[2] < 0 || v[3] < 0 || v[4] < 0)
          reader.fail("points", &item, "colour and tau must be non-negative");
        if (!scene.transfer.empty() && v[0] < scene.transfer.back().s)
          reader.fail("points", &item, "points must be sorted by s");
        scene.transfer.push_back({v[0], v[1], v[2], v[3], v[4]});
      }
    }
    reader.rejectUnknown();
  }
  if (scene.transfer.empty()) scene.transfer = {{0.0, 0.0, 0.0, 1.0, 0.0}, {1.0, 1.0, 0.0, 0.0, 4.0}};

  bool nearGiven = false;
  if (const toml::table* camera = subTable(top, "camera")) {
    TableReader reader(path, *camera, "camera");
    Camera& c = scene.camera;
    reader.vec3("eye", &c.eye);
    reader.vec3("look_at", &c.lookAt);
    reader.vec3("up", &c.up);
    reader.number("fov_y", &c.fovYDeg);
    reader.number("ortho_height", &c.orthoHeight);
    reader.number("near", &c.nearDepth);
    std::string projection = "perspective";
    reader.choice("projection", {"perspective", "ortho"}, &projection);
    c.ortho = projection == "ortho";
    int64_t width = c.width, height = c.height;
    reader.integer("width", 1, 16384, &width);
    reader.integer("height", 1, 16384, &height);
    c.width = int(width);
    c.height = int(height);
    if (!(c.fovYDeg > 0 && c.fovYDeg < 180)) reader.fail("fov_y", reader.get("fov_y"), "fov_y must be in (0, 180) degrees");
    if (!(c.orthoHeight > 0)) reader.fail("ortho_height", reader.get("ortho_height"), "ortho_height must be positive");
    if (!(c.nearDepth > 0) || !std::isfinite(c.nearDepth))
      reader.fail("near", reader.get("near"), "near must be a positive depth (world units)");
    const Vec3 forward = c.lookAt - c.eye;
    if (glm::length(forward) == 0) reader.fail("look_at", reader.get("look_at"), "look_at equals eye");
    nearGiven = reader.get("near") != nullptr;
    const Vec3 side = glm::cross(glm::normalize(forward), c.up);
    if (glm::length(side) < 1e-9 * glm::length(c.up) || glm::length(c.up) == 0)
      reader.fail("up", reader.get("up"), "up is parallel to the view direction");
    reader.rejectUnknown();
  }

  // camera.near unset: kDefaultNearFraction of the distance from the eye to
  // look_at, so that the near plane scales with the scene (one in
  // millimetres and one in kilometres both start their rays just in front
  // of the eye).
  if (!nearGiven) scene.camera.nearDepth = kDefaultNearFraction * glm::length(scene.camera.lookAt - scene.camera.eye);

  if (const toml::table* render = subTable(top, "render")) {
    TableReader reader(path, *render, "render");
    reader.method(&scene.subdivide);
    reader.method(&scene.sort);
    reader.method(&scene.color);
    reader.method(&scene.cycles);
    reader.number("warp_tolerance", &scene.warpTolerance);
    if (!(scene.warpTolerance >= 0))
      reader.fail("warp_tolerance", reader.get("warp_tolerance"), "warp_tolerance must be a non-negative number");
    reader.number("max_error", &scene.maxError);
    if (!(scene.maxError >= 0 && scene.maxError <= 1))
      reader.fail("max_error", reader.get("max_error"), "max_error must be a number from 0 to 1");
    reader.vec3("background", &scene.background);
    reader.rejectUnknown();
  }
  if (const toml::table* regress = subTable(top, "regress")) {
    TableReader reader(path, *regress, "regress");
    RegressSpec& spec = scene.regress;
    spec.present = true;
    reader.choice("truth", {"linear", "trilinear"}, &spec.truth);
    reader.string("expect_message", &spec.expectMessage);
    reader.boolean("expensive_checks", &spec.expensiveChecks);
    int64_t orbit = 0;
    reader.integer("orbit", 0, 3600, &orbit);
    if (orbit == 1 || orbit == 2) reader.fail("orbit", reader.get("orbit"), "an orbit needs at least 3 frames (or 0)");
    spec.orbitFrames = int(orbit);
    reader.number("orbit_step", &spec.orbitStep);
    reader.number("flicker", &spec.flicker);
    if (!(spec.flicker >= 0)) reader.fail("flicker", reader.get("flicker"), "flicker must be a non-negative bound");
    for (auto [key, bound] : {std::pair{"mean", &spec.mean}, {"max", &spec.max}, {"over", &spec.over}}) {
      reader.number(key, bound);
      if (!(*bound >= 0)) reader.fail(key, reader.get(key), concat(key, " must be a non-negative bound"));
    }
    if (std::isfinite(spec.over) && spec.over > 1) reader.fail("over", reader.get("over"), "over is a share of the pixels, at most 1");
    if (const toml::node* size = reader.get("size")) {
      const toml::array* array = size->as_array();
      if (!array || array->size() != 2 || !array->get(0)->is_integer() || !array->get(1)->is_integer())
        reader.fail("size", size, "expected [width, height], two integers");
      const int64_t w = array->get(0)->as_integer()->get(), h = array->get(1)->as_integer()->get();
      if (w < 1 || h < 1 || w > 16384 || h > 16384) reader.fail("size", size, "width and height must be in [1, 16384]");
      spec.width = int(w);
      spec.height = int(h);
    }
    reader.rejectUnknown();
  }
  top.rejectUnknown();
  // The hash of what the reference depends on: the table printed without
  // [render] and [regress] (toml++ prints its keys sorted).
  toml::table content = root;
  content.erase("render");
  content.erase("regress");
  std::ostringstream printed;
  printed << toml::toml_formatter{content};
  scene.contentHash = fnv1a64(printed.str());
  return scene;
}

namespace {

// mesh.cell_data = "constant": every cell corner becomes a point of its own,
// holding the cell's value of `cellField` (in the point field of its name,
// which replaces the averaged one; the other point fields are copied). The
// copies of point p are numbered together, in the order of p, and stand for
// the first of them in the topology (Mesh::pointIdentity), so neighbouring
// cells still share their faces, and the order of a cell's corner ids (its
// lowest-index diagonals) is the order of the points they copy.
void giveCellsTheirOwnCorners(Mesh* mesh, const FieldArray& cellField) {
  const size_t points = mesh->pointCount();
  std::vector<uint32_t> first(points + 1, 0);
  for (uint32_t id : mesh->connectivity) ++first[id + 1];
  for (size_t p = 0; p < points; ++p) first[p + 1] += first[p];
  const size_t copies = mesh->connectivity.size();
  std::vector<uint32_t> next(first.begin(), first.end() - 1);
  std::vector<Vec3> copied(copies);
  std::vector<uint32_t> source(copies), identity(copies);
  for (uint32_t& id : mesh->connectivity) {
    const uint32_t copy = next[id]++;
    copied[copy] = mesh->points[id];
    source[copy] = id;
    identity[copy] = first[id];
    id = copy;
  }
  const int nc = cellField.components;
  FieldArray constant{cellField.name, nc, std::vector<double>(copies * size_t(nc))};
  for (size_t c = 0; c < mesh->cellCount(); ++c) {
    const double* value = &cellField.values[size_t(mesh->sourceCells[c]) * size_t(nc)];
    for (uint32_t k = mesh->cellOffsets[c]; k < mesh->cellOffsets[c + 1]; ++k)
      std::copy(value, value + nc, constant.values.begin() + ptrdiff_t(size_t(mesh->connectivity[k]) * size_t(nc)));
  }
  std::vector<FieldArray> fields;
  fields.push_back(std::move(constant));
  for (const FieldArray& f : mesh->pointFields) {
    if (f.name == cellField.name) continue;
    FieldArray g{f.name, f.components, std::vector<double>(copies * size_t(f.components))};
    for (size_t copy = 0; copy < copies; ++copy)
      std::copy_n(f.values.begin() + ptrdiff_t(size_t(source[copy]) * size_t(f.components)), f.components,
                  g.values.begin() + ptrdiff_t(copy * size_t(f.components)));
    fields.push_back(std::move(g));
  }
  mesh->points = std::move(copied);
  mesh->pointFields = std::move(fields);
  mesh->pointIdentity = std::move(identity);
}

}  // namespace

LoadedMesh loadSceneMesh(const Scene& scene) {
  LoadedMesh loaded;
  if (scene.generator == "twisted_shell")
    loaded = makeTwistedShell(scene.shell);
  else if (scene.generator == "box")
    loaded = makeBox(scene.box);
  else if (scene.generator == "cell")
    loaded = makeCells(scene.cell);
  else if (!scene.solutionFile.empty())
    loaded = readPlot3d(scene.meshFile, scene.solutionFile);
  else {
    ReadOptions options{scene.timeStep, scene.field};
    options.applyDisplacements = scene.displacements;
    loaded = readMeshFile(scene.meshFile, options);
  }
  if (scene.cellDataConstant) {
    const FieldArray* cellField = nullptr;
    for (const FieldArray& f : loaded.mesh.cellFields)
      if (f.name == scene.field || (scene.field.empty() && !cellField)) cellField = &f;
    if (!cellField)
      throw InputError(scene.file, "key mesh.cell_data",
                       scene.field.empty() ? concat(scene.meshDescription(), " has no cell field")
                                           : concat("'", scene.field, "' is not a cell field of ",
                                                    scene.meshDescription()));
    giveCellsTheirOwnCorners(&loaded.mesh, *cellField);
  }
  // The coordinates as a field, when the scene names it and the file has none of that name.
  if (scene.field == kPointsField && !loaded.mesh.findPointField(kPointsField))
    loaded.mesh.pointFields.push_back(coordinatesField(loaded.mesh));
  if (!scene.field.empty() && !loaded.mesh.findPointField(scene.field))
    throw InputError(scene.file, "key mesh.field",
                     concat("no field '", scene.field, "' in ", scene.meshDescription(), " (it has: ",
                            loaded.mesh.pointFieldNames(), ")"));
  // One policy for NaN scalars: a cell with a non-finite scalar of the
  // rendered field at any corner is left out, here, so that the GPU path
  // and both references see the same cells (each had its own: the linear
  // reference left out the tetrahedra at a NaN corner, the GPU path drew
  // something; 2.6e-2 / 0.88 apart on nan_scalars.vtk).
  if (const FieldArray* field = loaded.mesh.pointFieldOrFirst(scene.field)) {
    const std::vector<double> scalar = scalarFromField(*field, scene.component);
    // Compacted in place: a kept cell's ids and offset move down, never
    // past what is still to be read.
    Mesh& mesh = loaded.mesh;
    const size_t cells = mesh.cellCount();
    const bool hasSources = !mesh.sourceCells.empty();
    size_t kept = 0;
    uint32_t written = 0, begin = mesh.cellOffsets[0];
    for (size_t c = 0; c < cells; ++c) {
      const uint32_t end = mesh.cellOffsets[c + 1];
      bool finite = true;
      for (uint32_t k = begin; k < end; ++k) finite &= std::isfinite(scalar[mesh.connectivity[k]]);
      if (finite) {
        for (uint32_t k = begin; k < end; ++k) mesh.connectivity[written++] = mesh.connectivity[k];
        mesh.cellTypes[kept] = mesh.cellTypes[c];
        if (hasSources) mesh.sourceCells[kept] = mesh.sourceCells[c];
        mesh.cellOffsets[++kept] = written;
      }
      begin = end;
    }
    loaded.stats.droppedNonFinite = cells - kept;
    mesh.connectivity.resize(written);
    mesh.cellOffsets.resize(kept + 1);
    mesh.cellTypes.resize(kept);
    if (hasSources) mesh.sourceCells.resize(kept);
  }
  return loaded;
}

SceneMesh prepareSceneMesh(const Scene& scene, bool expensiveChecks) {
  SceneMesh result;
  result.loaded = loadSceneMesh(scene);
  result.topology = buildFaceTopology(result.loaded.mesh);
  CheckOptions options;
  options.expensive = expensiveChecks;
  result.report = checkGeometry(result.loaded.mesh, result.topology, options);
  return result;
}

std::string geometrySummary(const LoadedMesh& loaded, const GeometryReport& report) {
  static const char* kNames[4] = {"tetra", "pyramids", "wedges", "hexahedra"};
  std::string types;
  for (int t = 0; t < 4; ++t)
    if (report.cellsByType[t]) types += concat(types.empty() ? "" : ", ", report.cellsByType[t], " ", kNames[t]);
  std::string line = concat(loaded.mesh.cellCount(), " cells (", types.empty() ? "none" : types, ")");
  if (loaded.stats.skippedTotal()) line += concat(", ", loaded.stats.skippedTotal(), " skipped");
  // What the reader changed, said where it happened (cellproj check has the detail).
  uint64_t reduced = 0;
  for (const auto& [what, count] : loaded.stats.reduced) reduced += count;
  if (reduced) line += concat(", ", reduced, " degenerate reduced");
  if (loaded.stats.droppedFlat) line += concat(", ", loaded.stats.droppedFlat, " flat dropped");
  if (loaded.stats.reoriented) line += concat(", ", loaded.stats.reoriented, " left-handed reordered");
  for (const auto& [name, count] : loaded.stats.readAsCorners) line += concat(", ", count, " ", name, " read as corners");
  for (const auto& [name, count] : loaded.stats.extraIds)
    line += concat(", warning: ", count, " ", name, " cells list more ids than corners (read as the first, as ParaView does)");
  if (loaded.stats.droppedNonFinite)
    line += concat(", ", loaded.stats.droppedNonFinite, " with a NaN scalar at a corner left out");
  if (loaded.timeSteps) line += concat("; time step ", loaded.timeStep, " of ", loaded.timeSteps, " (t = ", loaded.time, ")");
  if (!loaded.displacement.empty()) line += concat("; displaced by ", loaded.displacement);
  for (const std::string& warning : loaded.warnings) line += concat("; warning: ", warning);
  line += concat("; ", report.warp.overTolerance, " of ", report.warp.quadFaces, " quads warped over ",
                 report.warp.tolerance, " (max ", report.warp.max, ")");
  line += concat("; ", report.invertedCells, " inverted, ", report.degenerateCells, " flat, ", report.nonConvexCells,
                 " non-convex at cell edges, ", report.nonManifoldFaces, " non-manifold faces");
  if (report.otherDiagonalQuads)
    line += concat("; ", report.otherDiagonalQuads,
                   " quads met by triangles along their other diagonal (not joined: a gap or overlap where warped)");
  if (report.expensiveRun)
    line += concat("; exterior ", report.exteriorClosed ? "closed" : "not closed", ", ", report.selfIntersections,
                   " self-intersecting exterior triangle pairs");
  return line;
}

}  // namespace cellproj
