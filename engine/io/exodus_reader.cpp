// Exodus II reader (.e, .exo, .ex2, .exii), through libexodusII (Debian's
// libexodusii-dev, over netCDF: classic and 64-bit offset; Debian builds it
// without netCDF-4, so readMeshFile never sends it an HDF5 file).
//
// What is read, as ParaView's Exodus reader reads it:
// - the nodes (2-D files have no volume cells and are refused);
// - every element block: HEX8/20/27, TETRA4/10/14/15, WEDGE6/15/18 and
//   PYRAMID5/13/14 as their corners (Exodus lists the corners first, in
//   VTK's order for every one of these); other topologies (shells, quads,
//   beams, spheres, n-sided) are skipped and counted by name;
// - nodal variables as point fields, element variables as cell fields
//   (NaN in the blocks the truth table leaves without them), at one time
//   step: ReadOptions::timeStep, the last by default; three variables
//   named P_X, P_Y, P_Z (or PX, PY, PZ) also make the vector P;
// - the displacement (the first such vector named DIS...) added to the
//   coordinates, as ParaView does by default (ReadOptions::applyDisplacements);
// - node sets, side sets, edge and face blocks, maps and globals are ignored.
//
// Counts come from the file's header. Before anything is allocated from
// one, it is held to what the file could store: a netCDF-3 file stores its
// arrays raw, so no array is larger than the file.
#include <exodusII.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

#include "engine/core/error.h"
#include "engine/io/bytes.h"
#include "engine/io/readers.h"

namespace cellproj {
namespace {

// The bytes a netCDF-3 file (CDF-1, CDF-2 or CDF-5) needs for the data its
// header declares: netCDF reads a file cut short as zeros without a word, so
// the reader checks the length itself. From the header layout of the
// netCDF classic format specification (all numbers big-endian):
//   magic numrecs dim_list gatt_list var_list, each list ABSENT or
//   tag nelems items; var = name ndims dimids vatt_list nc_type vsize begin.
// Returns 0 when the header cannot be walked (the library then decides).
uint64_t netcdfClassicExtent(const std::vector<uint8_t>& head, uint64_t* headerEnd) {
  cellproj::ByteCursor in("", head.data(), head.size());
  try {
    in.skip(3, "magic");
    const int version = in.read<uint8_t>(true, "version");
    const bool cdf5 = version == 5, offset64 = version != 1;
    auto count = [&]() -> uint64_t { return cdf5 ? in.read<uint64_t>(true, "count") : in.read<uint32_t>(true, "count"); };
    const uint64_t numrecs = count();
    const bool streaming = cdf5 ? numrecs == UINT64_MAX : numrecs == UINT32_MAX;
    auto padded = [](uint64_t n) { return (n + 3) / 4 * 4; };
    auto name = [&]() { in.skip(padded(count()), "name"); };
    auto typeSize = [](uint32_t type) -> uint64_t {
      switch (type) {
        case 1: case 2: case 7: return 1;
        case 3: case 8: return 2;
        case 4: case 5: case 9: return 4;
        case 6: case 10: case 11: return 8;
        default: return 0;
      }
    };
    auto attributes = [&]() {
      in.read<uint32_t>(true, "tag");
      const uint64_t n = count();
      for (uint64_t a = 0; a < n; ++a) {
        name();
        const uint64_t size = typeSize(in.read<uint32_t>(true, "type"));
        if (!size) throw std::runtime_error("type");
        in.skip(padded(count() * size), "values");
      }
    };
    in.read<uint32_t>(true, "tag");
    const uint64_t dims = count();
    std::vector<uint64_t> lengths;
    for (uint64_t d = 0; d < dims; ++d) {
      name();
      lengths.push_back(count());
      if (lengths.size() > head.size()) throw std::runtime_error("dims");
    }
    attributes();
    in.read<uint32_t>(true, "tag");
    const uint64_t vars = count();
    struct Var {
      bool record;
      uint64_t vsize, begin, type;
    };
    std::vector<Var> list;
    uint64_t recordSize = 0;
    for (uint64_t v = 0; v < vars; ++v) {
      name();
      const uint64_t ndims = count();
      bool record = false;
      for (uint64_t d = 0; d < ndims; ++d) {
        const uint64_t id = count();
        if (id >= lengths.size()) throw std::runtime_error("dimid");
        if (d == 0 && lengths[id] == 0) record = true;
      }
      attributes();
      const uint32_t type = in.read<uint32_t>(true, "type");
      const uint64_t vsize = cdf5 ? in.read<uint64_t>(true, "vsize") : in.read<uint32_t>(true, "vsize");
      const uint64_t begin = offset64 ? in.read<uint64_t>(true, "begin") : in.read<uint32_t>(true, "begin");
      list.push_back({record, vsize, begin, type});
      if (record) recordSize += vsize;
      if (list.size() > head.size()) throw std::runtime_error("vars");
    }
    *headerEnd = in.offset();
    size_t records = 0;
    for (const Var& v : list) records += v.record;
    uint64_t extent = in.offset();
    for (const Var& v : list) {
      if (!v.record) {
        extent = std::max(extent, v.begin + v.vsize);
      } else if (!streaming && numrecs > 0 && !(records == 1 && typeSize(uint32_t(v.type)) < 4)) {
        // (One record variable of a type under 4 bytes is stored unpadded: not checked.)
        extent = std::max(extent, v.begin + (numrecs - 1) * recordSize + v.vsize);
      }
    }
    // The last variable's padding may be missing.
    return extent > 3 ? extent - 3 : extent;
  } catch (const std::exception&) {
    return 0;
  }
}

class ExodusFile {
 public:
  ExodusFile(const std::string& path) : path_(path) {
    // Errors are reported here, not printed by the library nor fatal.
    ex_opts(0);
    int compWordSize = 8, ioWordSize = 0;
    float version = 0;
    id_ = ex_open(path.c_str(), EX_READ | EX_ALL_INT64_API, &compWordSize, &ioWordSize, &version);
    if (id_ < 0) throw InputError(path, "", "not an Exodus II file libexodusII can open");
    std::error_code error;
    const uint64_t size = std::filesystem::file_size(path, error);
    maxBytes_ = error ? 0 : size;
    if (error) return;
    // The header is at the start; 16 MB holds any Exodus file's.
    std::vector<uint8_t> head(size_t(std::min<uint64_t>(size, 16u << 20)));
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
      head.resize(std::fread(head.data(), 1, head.size(), f));
      std::fclose(f);
    }
    uint64_t headerEnd = 0;
    const uint64_t needed = netcdfClassicExtent(head, &headerEnd);
    if (needed > size)
      throw InputError(path, atByte(size), concat("file ends early: the header (", headerEnd,
                                                  " bytes) declares data to byte ", needed + 3, ", the file has ", size));
  }
  ~ExodusFile() {
    if (id_ >= 0) ex_close(id_);
  }
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;

  int id() const { return id_; }
  // A library call's status: negative is an error, named by `what`.
  void check(int status, const std::string& place, const std::string& what) const {
    if (status < 0) throw InputError(path_, place, concat("cannot read ", what, " (libexodusII error ", status, ")"));
  }
  // `count` values of `bytesEach` bytes: fail unless the file could hold them.
  size_t checkedCount(int64_t count, size_t bytesEach, const std::string& place, const std::string& what) const {
    if (count < 0 || uint64_t(count) > maxBytes_ / bytesEach)
      throw InputError(path_, place,
                       concat(what, ": ", count, " values, more than a file of ", maxBytes_, " bytes holds"));
    return size_t(count);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int id_ = -1;
  uint64_t maxBytes_ = 0;
};

// An Exodus topology name ("HEX8", "hex20", "TETRA10", "WEDGE", ...) as a
// zoo type and its node count when it is a volume cell.
bool zooTypeFromExodus(const std::string& topology, CellType* type) {
  std::string upper;
  for (char c : topology) upper += char(std::toupper(static_cast<unsigned char>(c)));
  auto starts = [&](const char* prefix) { return upper.rfind(prefix, 0) == 0; };
  if (starts("HEX")) *type = CellType::Hexahedron;
  else if (starts("TET")) *type = CellType::Tetra;
  else if (starts("WEDGE")) *type = CellType::Wedge;
  else if (starts("PYRA")) *type = CellType::Pyramid;
  else return false;
  return true;
}

std::string trimmed(const char* text) {
  std::string s(text);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

std::vector<std::string> variableNames(const ExodusFile& file, ex_entity_type type, int count, const char* what) {
  std::vector<std::vector<char>> storage(size_t(count), std::vector<char>(MAX_STR_LENGTH + 1, 0));
  std::vector<char*> pointers;
  for (auto& s : storage) pointers.push_back(s.data());
  if (count > 0) file.check(ex_get_variable_names(file.id(), type, count, pointers.data()), "", what);
  std::vector<std::string> names;
  for (auto& s : storage) names.push_back(trimmed(s.data()));
  return names;
}

// P_X, P_Y, P_Z (or PX, PY, PZ; any case) at `first`: the vector's name P.
bool vectorTriple(const std::vector<FieldArray>& fields, size_t first, std::string* name) {
  if (first + 3 > fields.size()) return false;
  const std::string& x = fields[first].name;
  if (x.size() < 2) return false;
  const std::string stem = x.substr(0, x.size() - 1);
  static const char kAxes[3] = {'X', 'Y', 'Z'};
  for (int c = 0; c < 3; ++c) {
    const std::string& n = fields[first + c].name;
    if (n.size() != x.size() || n.compare(0, stem.size(), stem) != 0 ||
        std::toupper(static_cast<unsigned char>(n.back())) != kAxes[c])
      return false;
  }
  *name = stem;
  if (!name->empty() && name->back() == '_') name->pop_back();
  return !name->empty();
}

// Adds P for each P_X, P_Y, P_Z among `fields` (the components stay too).
void addVectors(std::vector<FieldArray>* fields, size_t count) {
  std::vector<FieldArray> vectors;
  for (size_t k = 0; k + 3 <= fields->size(); ++k) {
    std::string name;
    if (!vectorTriple(*fields, k, &name)) continue;
    bool taken = false;
    for (const FieldArray& f : *fields) taken |= f.name == name;
    if (taken) continue;
    FieldArray v{name, 3, std::vector<double>(count * 3)};
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < 3; ++c) v.values[i * 3 + c] = (*fields)[k + c].values[i];
    vectors.push_back(std::move(v));
    k += 2;
  }
  for (FieldArray& v : vectors) fields->push_back(std::move(v));
}

}  // namespace

LoadedMesh readExodus(const std::string& path, const ReadOptions& options) {
  ExodusFile file(path);
  ex_init_params init{};
  file.check(ex_get_init_ext(file.id(), &init), "", "the header");
  if (init.num_dim != 3)
    throw InputError(path, "", concat("a ", init.num_dim, "-D Exodus mesh: no volume cells"));

  LoadedMesh loaded;
  loaded.format = "exodus";
  const int64_t steps = ex_inquire_int(file.id(), EX_INQ_TIME);
  loaded.timeSteps = uint64_t(std::max<int64_t>(steps, 0));
  int step = 0;  // 1-based for the library; 0: no time step
  const uint64_t index = timeStepIndex(path, options.timeStep, uint64_t(loaded.timeSteps));
  if (steps > 0) {
    step = int(index + 1);
    loaded.timeStep = index;
    double time = 0;
    if (ex_get_time(file.id(), step, &time) >= 0) loaded.time = time;
  }

  const size_t nodes = file.checkedCount(init.num_nodes, sizeof(float) * 3, "", "nodes");
  std::vector<double> x(nodes), y(nodes), z(nodes);
  file.check(ex_get_coord(file.id(), x.data(), y.data(), z.data()), "", "the node coordinates");
  std::vector<Vec3> points(nodes);
  for (size_t k = 0; k < nodes; ++k) points[k] = Vec3(x[k], y[k], z[k]);
  x = {}, y = {}, z = {};

  // Nodal variables first: a displacement moves the points before the
  // cells are made of them.
  std::vector<FieldArray> pointFields;
  if (step > 0) {
    int nodal = 0;
    file.check(ex_get_variable_param(file.id(), EX_NODAL, &nodal), "", "the nodal variables");
    file.checkedCount(nodal, 1, "", "nodal variables");
    int index = 0;
    for (const std::string& name : variableNames(file, EX_NODAL, nodal, "the nodal variable names")) {
      FieldArray field{name, 1, std::vector<double>(nodes)};
      if (ex_get_var(file.id(), step, EX_NODAL, ++index, 1, int64_t(nodes), field.values.data()) < 0) {
        // Only the scene's field must be read (ReadOptions::field).
        if (options.mustRead(name))
          file.check(-1, concat("nodal variable ", name), "its values");
        loaded.warnings.push_back(concat("nodal variable '", name, "' unreadable, skipped"));
        continue;
      }
      pointFields.push_back(std::move(field));
    }
    addVectors(&pointFields, nodes);
    // As ParaView's Exodus reader ("Apply Displacements", on by default):
    // the first vector whose name starts with "dis" (DISPL, DISP,
    // displacement) is added to the coordinates, so a deformed mesh is
    // seen deformed at its time step.
    if (options.applyDisplacements)
      for (const FieldArray& field : pointFields) {
        if (field.components != 3 || field.name.size() < 3) continue;
        std::string head = field.name.substr(0, 3);
        for (char& c : head) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (head != "dis") continue;
        for (size_t k = 0; k < nodes; ++k)
          points[k] += Vec3(field.values[3 * k], field.values[3 * k + 1], field.values[3 * k + 2]);
        loaded.displacement = field.name;
        break;
      }
  }
  MeshAssembler assembler(path);
  assembler.setPoints(std::move(points), Place{"node", 0});

  const size_t blockCount = file.checkedCount(init.num_elem_blk, sizeof(int), "", "element blocks");
  std::vector<int64_t> blockIds(blockCount);
  if (blockCount) file.check(ex_get_ids(file.id(), EX_ELEM_BLOCK, blockIds.data()), "", "the element block ids");
  std::vector<int64_t> blockSizes(blockCount, 0);
  std::vector<int64_t> ids;
  for (size_t b = 0; b < blockCount; ++b) {
    const std::string place = concat("element block ", blockIds[b]);
    char topology[MAX_STR_LENGTH + 1] = {};
    int64_t entries = 0, nodesPer = 0, edgesPer = 0, facesPer = 0, attributes = 0;
    file.check(ex_get_block(file.id(), EX_ELEM_BLOCK, blockIds[b], topology, &entries, &nodesPer, &edgesPer, &facesPer,
                            &attributes),
               place, "the block's parameters");
    const std::string name = trimmed(topology);
    if (entries < 0 || nodesPer < 0) throw InputError(path, place, "negative counts");
    blockSizes[b] = entries;
    CellType type;
    const bool volume = zooTypeFromExodus(name, &type);
    if (!volume || entries == 0) {
      file.checkedCount(entries, 1, place, "elements");
      for (int64_t e = 0; e < entries; ++e) assembler.skipCell(concat("Exodus ", name));
      continue;
    }
    const int corners = zoo(type).vertexCount;
    if (nodesPer < corners)
      throw InputError(path, place, concat(name, " elements with ", nodesPer, " nodes (at least ", corners, ")"));
    if (nodesPer > 64) throw InputError(path, place, concat(name, " elements with ", nodesPer, " nodes"));
    ids.resize(file.checkedCount(entries, sizeof(int) * size_t(nodesPer), place, "the connectivity") * size_t(nodesPer));
    file.check(ex_get_conn(file.id(), EX_ELEM_BLOCK, blockIds[b], ids.data(), nullptr, nullptr), place,
               "the connectivity");
    for (int64_t& id : ids) --id;  // Exodus numbers nodes from 1
    // The corners only: HEX20's mid-edge nodes and the like follow them.
    const std::string higher = nodesPer > corners ? name : std::string();
    // Exodus's wedge runs its triangles the other way round from VTK's
    // (VTK's base triangle faces away from the top one): mirrored here, so
    // that only cells inverted in the file count as reordered.
    static constexpr int kWedgeOrder[6] = {0, 2, 1, 3, 5, 4};
    int64_t corner[8];
    for (int64_t e = 0; e < entries; ++e) {
      const int64_t* element = ids.data() + e * nodesPer;
      for (int k = 0; k < corners; ++k) corner[k] = element[type == CellType::Wedge ? kWedgeOrder[k] : k];
      assembler.addCornerCell(type, std::span<const int64_t>(corner, size_t(corners)), higher,
                              Place{"element", uint64_t(e + 1)});
    }
  }
  ids = {};

  if (step > 0) {
    int element = 0;
    file.check(ex_get_variable_param(file.id(), EX_ELEM_BLOCK, &element), "", "the element variables");
    file.checkedCount(element, 1, "", "element variables");
    for (FieldArray& field : pointFields) assembler.addPointField(std::move(field), Place{"node", 0});

    std::vector<int> truth(size_t(element) * blockCount, 1);
    if (element > 0 && blockCount > 0)
      file.check(ex_get_truth_table(file.id(), EX_ELEM_BLOCK, int(blockCount), element, truth.data()), "",
                 "the element variable truth table");
    const uint64_t cells = assembler.fileCells();
    std::vector<FieldArray> cellFields;
    std::vector<double> values;
    int index = 0;
    for (const std::string& name : variableNames(file, EX_ELEM_BLOCK, element, "the element variable names")) {
      ++index;
      FieldArray field{name, 1, std::vector<double>(cells, std::numeric_limits<double>::quiet_NaN())};
      size_t first = 0;
      bool unreadable = false;
      for (size_t b = 0; b < blockCount; ++b) {
        const size_t count = size_t(blockSizes[b]);
        if (truth[b * size_t(element) + size_t(index - 1)] && count) {
          values.resize(count);
          if (ex_get_var(file.id(), step, EX_ELEM_BLOCK, index, blockIds[b], int64_t(count), values.data()) < 0) {
            if (options.mustRead(name))
              file.check(-1, concat("element variable ", name, ", block ", blockIds[b]), "its values");
            loaded.warnings.push_back(concat("element variable '", name, "' unreadable in block ", blockIds[b],
                                             ", skipped"));
            unreadable = true;
          } else {
            std::copy(values.begin(), values.end(), field.values.begin() + ptrdiff_t(first));
          }
        }
        first += count;
      }
      if (!unreadable) cellFields.push_back(std::move(field));
    }
    addVectors(&cellFields, cells);
    for (FieldArray& field : cellFields) assembler.addCellField(std::move(field), Place{"element", 0});
  }
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.blocks = blockCount;
  return loaded;
}

}  // namespace cellproj
