// SILO reader, through libsilo (Debian's libsilo-dev: the PDB Lite and HDF5
// drivers), as VisIt's Silo plugin reads what cellproj can draw:
// - the mesh: the first multimesh of the directory, else its first 3-D ucd
//   mesh, else its first 3-D quad mesh (curvilinear or rectilinear, as its
//   hexahedra); a multimesh's blocks in the same file are read one after
//   the other (blocks in other files, and empty ones, are named and
//   refused, or skipped);
// - ucd zones: tetrahedra, pyramids, prisms and hexahedra, with SILO's
//   node orders turned into VTK's (the tables below, as VisIt turns them);
//   other shapes (polygons, beams, polyhedra) are skipped and counted;
// - node and zone variables of that mesh (or multivars over its blocks),
//   every component; zone variables become cell fields (averaged to the
//   points as VTK's files are);
// - time states: a file whose top directory holds no mesh but whose
//   subdirectories do (z1plt's state00 ... state11) takes them, sorted by
//   name, as its time steps: ReadOptions::timeStep picks one, the last by
//   default;
// - materials are listed (LoadedMesh::materials), not used.
//
// libsilo allocates what it reads itself; every index this reader takes
// from it (node lists, shape counts, dimensions) is checked against the
// arrays it came with before it is used.
#include <silo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
namespace {

class SiloFile {
 public:
  explicit SiloFile(const std::string& path) : path_(path) {
    DBShowErrors(DB_NONE, nullptr);
    db_ = DBOpen(path.c_str(), DB_UNKNOWN, DB_READ);
  }
  ~SiloFile() {
    if (db_) DBClose(db_);
  }
  SiloFile(const SiloFile&) = delete;
  SiloFile& operator=(const SiloFile&) = delete;
  DBfile* db() const { return db_; }
  explicit operator bool() const { return db_ != nullptr; }

 private:
  std::string path_;
  DBfile* db_ = nullptr;
};

template <typename T, void (*Free)(T*)>
struct Owned {
  T* p;
  explicit Owned(T* pointer) : p(pointer) {}
  ~Owned() {
    if (p) Free(p);
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Owned(Owned&& other) noexcept : p(std::exchange(other.p, nullptr)) {}
  T* operator->() const { return p; }
  explicit operator bool() const { return p != nullptr; }
};
using UcdMesh = Owned<DBucdmesh, DBFreeUcdmesh>;
using QuadMesh = Owned<DBquadmesh, DBFreeQuadmesh>;
using UcdVar = Owned<DBucdvar, DBFreeUcdvar>;
using QuadVar = Owned<DBquadvar, DBFreeQuadvar>;
using MultiMesh = Owned<DBmultimesh, DBFreeMultimesh>;
using MultiVar = Owned<DBmultivar, DBFreeMultivar>;
using Material = Owned<DBmaterial, DBFreeMaterial>;

// Element k of a SILO array of `datatype`; false for a type it does not
// store numbers as.
bool valueAt(const void* data, int datatype, size_t k, double* value) {
  switch (datatype) {
    case DB_FLOAT: *value = static_cast<const float*>(data)[k]; return true;
    case DB_DOUBLE: *value = static_cast<const double*>(data)[k]; return true;
    case DB_INT: *value = static_cast<const int*>(data)[k]; return true;
    case DB_SHORT: *value = static_cast<const short*>(data)[k]; return true;
    case DB_LONG: *value = double(static_cast<const long*>(data)[k]); return true;
    case DB_LONG_LONG: *value = double(static_cast<const long long*>(data)[k]); return true;
    case DB_CHAR: *value = static_cast<const signed char*>(data)[k]; return true;
    default: return false;
  }
}

struct NameList {
  std::vector<std::string> names;
  NameList(char** list, int count) {
    for (int k = 0; list && k < count; ++k)
      if (list[k]) names.emplace_back(list[k]);
  }
};

// The directory's table of contents, copied (DBSetDir invalidates it).
struct Toc {
  std::vector<std::string> multimeshes, ucdmeshes, quadmeshes, multivars, ucdvars, quadvars, materials, dirs;
  explicit Toc(DBfile* db) {
    const DBtoc* toc = DBGetToc(db);
    if (!toc) return;
    multimeshes = NameList(toc->multimesh_names, toc->nmultimesh).names;
    ucdmeshes = NameList(toc->ucdmesh_names, toc->nucdmesh).names;
    quadmeshes = NameList(toc->qmesh_names, toc->nqmesh).names;
    multivars = NameList(toc->multivar_names, toc->nmultivar).names;
    ucdvars = NameList(toc->ucdvar_names, toc->nucdvar).names;
    quadvars = NameList(toc->qvar_names, toc->nqvar).names;
    materials = NameList(toc->mat_names, toc->nmat).names;
    dirs = NameList(toc->dir_names, toc->ndir).names;
  }
  bool hasMesh() const { return !multimeshes.empty() || !ucdmeshes.empty() || !quadmeshes.empty(); }
};

// SILO's node order for each zoo shape, as VTK's: vtk[k] = silo[order[k]]
// (VisIt's avtSiloFileFormat tables). SILO's prism lists its base quad then
// its ridge; its pyramid's base runs the other way; its tetrahedra are
// mirrored. Hexahedra agree.
constexpr int kTetOrder[4] = {1, 0, 2, 3};
constexpr int kPyramidOrder[5] = {0, 3, 2, 1, 4};
constexpr int kPrismOrder[6] = {2, 1, 5, 3, 0, 4};

// The mesh gathered from its blocks, before assembly: cells by VTK code.
struct Gathered {
  std::vector<Vec3> points;
  std::vector<int> cellTypes;
  std::vector<uint64_t> cellOffsets{0};
  std::vector<int64_t> ids;
  // Fields by name: values per point (or per zone), NaN in blocks without it.
  std::vector<FieldArray> pointFields, cellFields;
  std::vector<size_t> blockPoints{0}, blockCells{0};  // running totals per block
};

class SiloReader {
 public:
  SiloReader(const std::string& path, DBfile* db, const ReadOptions& options, LoadedMesh* loaded)
      : path_(path), db_(db), options_(options), loaded_(loaded) {}

  [[noreturn]] void fail(const std::string& place, const std::string& problem) const {
    throw InputError(path_, place, problem);
  }

  // A mesh block (ucd or quad) by its path in the file.
  void addBlock(const std::string& name, int type) {
    if (type == DB_UCDMESH)
      addUcdBlock(name, UcdMesh(DBGetUcdmesh(db_, name.c_str())));
    else if (type == DB_QUADMESH || type == DB_QUAD_CURV || type == DB_QUAD_RECT)
      addQuadBlock(name, QuadMesh(DBGetQuadmesh(db_, name.c_str())));
    else
      fail(concat("mesh ", name), concat("a SILO object of type ", type, ", not a ucd or quad mesh"));
  }

  // Each block, once read (DBGetUcdmesh or DBGetQuadmesh), is gathered and
  // its extent noted.
  void endBlock(const std::string& name, bool quad) {
    gathered_.blockPoints.push_back(gathered_.points.size());
    gathered_.blockCells.push_back(gathered_.cellTypes.size());
    blockNames_.push_back(name);
    blockIsQuad_.push_back(quad);
  }

  void addUcdBlock(const std::string& name, UcdMesh mesh) {
    const std::string place = concat("ucd mesh ", name);
    if (!mesh) fail(place, "cannot read it");
    if (mesh->ndims != 3) fail(place, concat("a ", mesh->ndims, "-D mesh: no volume cells"));
    if (blockNames_.empty()) loaded_->time = mesh->dtime != 0 ? mesh->dtime : double(mesh->time);
    const DBzonelist* zones = mesh->zones;
    if (!zones) fail(place, "no zone list");
    const size_t base = gathered_.points.size();
    const size_t nodes = size_t(std::max(mesh->nnodes, 0));
    for (int d = 0; d < 3; ++d)
      if (nodes && !mesh->coords[d]) fail(place, "coordinates missing");
    for (size_t k = 0; k < nodes; ++k) {
      Vec3 p;
      for (int d = 0; d < 3; ++d)
        if (!valueAt(mesh->coords[d], mesh->datatype, k, &p[d]))
          fail(place, concat("coordinates of data type ", mesh->datatype));
      gathered_.points.push_back(p);
    }
    if (zones->nshapes < 0 || zones->lnodelist < 0 || (zones->nshapes && (!zones->shapecnt || !zones->shapesize)))
      fail(place, "a zone list without its shapes");
    const int origin = zones->origin;
    size_t at = 0;
    for (int s = 0; s < zones->nshapes; ++s) {
      const int count = zones->shapecnt[s], size = zones->shapesize[s];
      const int shape = zones->shapetype ? zones->shapetype[s] : 0;
      if (count < 0 || size < 0 || size > 64) fail(place, concat("shape ", s, ": ", count, " zones of ", size, " nodes"));
      if (uint64_t(count) * uint64_t(size) > uint64_t(zones->lnodelist) - at)
        fail(place, concat("shape ", s, ": ", count, " zones of ", size, " nodes overrun the node list of ",
                           zones->lnodelist));
      // SILO's shape code, or for files without shape types, the shape its node count implies.
      int vtk = 0;
      const int* order = nullptr;
      const int kind = shape ? shape
                             : (size == 4 ? DB_ZONETYPE_TET
                                          : size == 5 ? DB_ZONETYPE_PYRAMID
                                                      : size == 6 ? DB_ZONETYPE_PRISM : size == 8 ? DB_ZONETYPE_HEX : 0);
      switch (kind) {
        case DB_ZONETYPE_TET: vtk = 10, order = kTetOrder; break;
        case DB_ZONETYPE_PYRAMID: vtk = 14, order = kPyramidOrder; break;
        case DB_ZONETYPE_PRISM: vtk = 13, order = kPrismOrder; break;
        case DB_ZONETYPE_HEX: vtk = 12; break;
        case DB_ZONETYPE_TRIANGLE: vtk = 5; break;
        case DB_ZONETYPE_QUAD: vtk = 9; break;
        case DB_ZONETYPE_POLYGON: vtk = 7; break;
        case DB_ZONETYPE_BEAM: vtk = 3; break;
        case DB_ZONETYPE_POLYHEDRON: vtk = 42; break;
        default: fail(place, concat("shape ", s, ": unknown zone type ", shape));
      }
      CellType zooType;
      const int expected = zooTypeFromVtk(vtk, &zooType) ? zoo(zooType).vertexCount : size;
      if (size != expected) fail(place, concat("shape ", s, ": ", size, " nodes a zone (", expected, " expected)"));
      for (int z = 0; z < count; ++z, at += size_t(size)) {
        gathered_.cellTypes.push_back(vtk);
        for (int k = 0; k < size; ++k) {
          const int local = zones->nodelist[at + size_t(order ? order[k] : k)] - origin;
          if (local < 0 || size_t(local) >= nodes)
            fail(place, concat("zone ", gathered_.cellTypes.size() - 1, ": node ", local + origin, " out of range"));
          gathered_.ids.push_back(int64_t(base + size_t(local)));
        }
        gathered_.cellOffsets.push_back(gathered_.ids.size());
      }
    }
    endBlock(name, false);
  }

  void addQuadBlock(const std::string& name, QuadMesh mesh) {
    const std::string place = concat("quad mesh ", name);
    if (!mesh) fail(place, "cannot read it");
    if (mesh->ndims != 3) fail(place, concat("a ", mesh->ndims, "-D mesh: no volume cells"));
    if (blockNames_.empty()) loaded_->time = mesh->dtime != 0 ? mesh->dtime : double(mesh->time);
    int64_t dims[3];
    for (int d = 0; d < 3; ++d) {
      dims[d] = mesh->dims[d];
      if (dims[d] < 1 || !mesh->coords[d]) fail(place, concat("dimension ", d, " of ", dims[d], " nodes"));
    }
    const bool curvilinear = mesh->coordtype == DB_QUAD_CURV;
    const int64_t nodes = dims[0] * dims[1] * dims[2];
    if (curvilinear && nodes != mesh->nnodes) fail(place, concat(nodes, " nodes by its dimensions, ", mesh->nnodes, " stored"));
    const size_t base = gathered_.points.size();
    // Point (i, j, k) at i + nx (j + ny k): SILO's row-major order (x
    // fastest); column-major files are read through their transpose.
    const bool columnMajor = mesh->major_order == DB_COLMAJOR;
    for (int64_t k = 0; k < dims[2]; ++k)
      for (int64_t j = 0; j < dims[1]; ++j)
        for (int64_t i = 0; i < dims[0]; ++i) {
          const int64_t index = columnMajor ? k + dims[2] * (j + dims[1] * i) : i + dims[0] * (j + dims[1] * k);
          const int64_t axis[3] = {i, j, k};
          Vec3 p;
          for (int d = 0; d < 3; ++d)
            if (!valueAt(mesh->coords[d], mesh->datatype, size_t(curvilinear ? index : axis[d]), &p[d]))
              fail(place, concat("coordinates of data type ", mesh->datatype));
          gathered_.points.push_back(p);
        }
    // Hexahedra of the block, i fastest, in VTK's corner order.
    for (int64_t k = 0; k + 1 < dims[2]; ++k)
      for (int64_t j = 0; j + 1 < dims[1]; ++j)
        for (int64_t i = 0; i + 1 < dims[0]; ++i) {
          auto at = [&](int64_t di, int64_t dj, int64_t dk) {
            return int64_t(base) + (i + di) + dims[0] * ((j + dj) + dims[1] * (k + dk));
          };
          const int64_t hex[8] = {at(0, 0, 0), at(1, 0, 0), at(1, 1, 0), at(0, 1, 0),
                                  at(0, 0, 1), at(1, 0, 1), at(1, 1, 1), at(0, 1, 1)};
          gathered_.cellTypes.push_back(12);
          gathered_.ids.insert(gathered_.ids.end(), hex, hex + 8);
          gathered_.cellOffsets.push_back(gathered_.ids.size());
        }
    quadDims_.push_back({dims[0], dims[1], dims[2], columnMajor ? 1 : 0});
    endBlock(name, true);
  }

  // A variable of block `block`, as `components` arrays of `count` values
  // each; kept as a point field when it has one value per node of the
  // block, a cell field per zone.
  void addVariable(const std::string& fieldName, size_t block, void** vals, int nvals, int count, int datatype,
                   bool quad, const std::string& place) {
    const size_t points = gathered_.blockPoints[block + 1] - gathered_.blockPoints[block];
    const size_t cells = gathered_.blockCells[block + 1] - gathered_.blockCells[block];
    if (nvals < 1 || nvals > 9 || !vals) fail(place, concat(nvals, " components"));
    bool perPoint;
    if (size_t(count) == points && count > 0)
      perPoint = true;
    else if (size_t(count) == cells && count > 0)
      perPoint = false;
    else
      fail(place, concat(count, " values for ", points, " nodes and ", cells, " zones"));
    std::vector<FieldArray>& fields = perPoint ? gathered_.pointFields : gathered_.cellFields;
    const size_t total = perPoint ? gathered_.points.size() : gathered_.cellTypes.size();
    FieldArray* field = nullptr;
    for (FieldArray& f : fields)
      if (f.name == fieldName) field = &f;
    if (!field) {
      fields.push_back(FieldArray{fieldName, nvals, std::vector<double>(total * size_t(nvals),
                                                                         std::numeric_limits<double>::quiet_NaN())});
      field = &fields.back();
    }
    if (field->components != nvals) fail(place, concat(nvals, " components, ", field->components, " in other blocks"));
    const size_t first = perPoint ? gathered_.blockPoints[block] : gathered_.blockCells[block];
    const std::array<int64_t, 4>* dims = quad ? &quadDims_[quadBlockIndex(block)] : nullptr;
    for (int c = 0; c < nvals; ++c) {
      if (!vals[c]) fail(place, "values missing");
      for (size_t e = 0; e < size_t(count); ++e) {
        // Quad variables in column-major files are transposed as the points were.
        size_t from = e;
        if (dims && (*dims)[3]) {
          const int64_t n[3] = {(*dims)[0] - (perPoint ? 0 : 1), (*dims)[1] - (perPoint ? 0 : 1),
                                (*dims)[2] - (perPoint ? 0 : 1)};
          const int64_t i = int64_t(e) % n[0], j = (int64_t(e) / n[0]) % n[1], k = int64_t(e) / (n[0] * n[1]);
          from = size_t(k + n[2] * (j + n[1] * i));
        }
        double v;
        if (!valueAt(vals[c], datatype, from, &v)) fail(place, concat("values of data type ", datatype));
        field->values[(first + e) * size_t(nvals) + size_t(c)] = v;
      }
    }
  }

  // The variable `name` (a ucd or quad var) of block `block`; a variable that
  // will not read is an error when it is the scene's field, a warning otherwise.
  void readVariable(const std::string& name, const std::string& fieldName, size_t block, bool quad) {
    const std::string place = concat(quad ? "quad var " : "ucd var ", name);
    try {
      if (quad) {
        QuadVar var(DBGetQuadvar(db_, name.c_str()));
        if (!var) fail(place, "cannot read it");
        addVariable(fieldName, block, var->vals, var->nvals, var->nels, var->datatype, true, place);
      } else {
        UcdVar var(DBGetUcdvar(db_, name.c_str()));
        if (!var) fail(place, "cannot read it");
        addVariable(fieldName, block, var->vals, var->nvals, var->nels, var->datatype, false, place);
      }
    } catch (const InputError& error) {
      if (options_.mustRead(fieldName)) throw;
      loaded_->warnings.push_back(concat(place, ": ", error.problem(), ", skipped"));
    }
  }

  size_t quadBlockIndex(size_t block) const {
    size_t quads = 0;
    for (size_t b = 0; b < block; ++b) quads += blockIsQuad_[b];
    return quads;
  }

  void readDirectory() {
    Toc toc(db_);
    // Time states: no mesh here, meshes in the subdirectories.
    if (!toc.hasMesh() && !toc.dirs.empty()) {
      std::vector<std::string> states;
      std::sort(toc.dirs.begin(), toc.dirs.end());
      for (const std::string& dir : toc.dirs) {
        if (DBSetDir(db_, dir.c_str()) < 0) continue;
        if (Toc(db_).hasMesh()) states.push_back(dir);
        DBSetDir(db_, "..");
      }
      if (states.empty()) fail("", "no mesh in the file or its directories");
      const uint64_t index = timeStepIndex(path_, options_.timeStep, states.size());
      loaded_->timeSteps = states.size();
      loaded_->timeStep = index;
      if (DBSetDir(db_, states[size_t(index)].c_str()) < 0) fail(states[size_t(index)], "cannot enter the directory");
      toc = Toc(db_);
    } else {
      timeStepIndex(path_, options_.timeStep, 0);
    }
    for (const std::string& name : toc.materials) {
      Material material(DBGetMaterial(db_, name.c_str()));
      if (!material) continue;
      std::string text = concat(name, " (");
      for (int m = 0; m < material->nmat; ++m) {
        if (m) text += ", ";
        text += material->matnames && material->matnames[m] ? std::string(material->matnames[m])
                                                             : concat(material->matnos ? material->matnos[m] : m);
      }
      loaded_->materials.push_back(text + ")");
    }

    if (!toc.multimeshes.empty()) {
      const std::string& name = toc.multimeshes.front();
      MultiMesh multi(DBGetMultimesh(db_, name.c_str()));
      if (!multi) fail(concat("multimesh ", name), "cannot read it");
      std::vector<int> blockOf(size_t(std::max(multi->nblocks, 0)), -1);  // multimesh block -> gathered block
      for (int b = 0; b < multi->nblocks; ++b) {
        const std::string block = multi->meshnames && multi->meshnames[b] ? multi->meshnames[b] : "";
        if (block.empty() || block == "EMPTY") continue;
        if (block.find(':') != std::string::npos)
          fail(concat("multimesh ", name), concat("block ", b, " is in another file (", block, "): not read yet"));
        const int type = multi->meshtypes ? multi->meshtypes[b] : int(DBInqVarType(db_, block.c_str()));
        blockOf[size_t(b)] = int(blockNames_.size());
        addBlock(block, type);
      }
      loaded_->blocks = blockNames_.size();
      for (const std::string& varName : toc.multivars) {
        MultiVar var(DBGetMultivar(db_, varName.c_str()));
        if (!var || var->nvars != multi->nblocks) continue;
        for (int b = 0; b < var->nvars; ++b) {
          if (blockOf[size_t(b)] < 0 || !var->varnames || !var->varnames[b]) continue;
          const std::string block = var->varnames[b];
          if (block == "EMPTY" || block.find(':') != std::string::npos) continue;
          const int type = var->vartypes ? var->vartypes[b] : int(DBInqVarType(db_, block.c_str()));
          if (type != DB_UCDVAR && type != DB_QUADVAR) break;
          readVariable(block, varName, size_t(blockOf[size_t(b)]), type == DB_QUADVAR);
        }
      }
      return;
    }
    // One mesh: the first 3-D ucd mesh, else the first 3-D quad mesh (each
    // read once: the one found is the one gathered).
    std::string mesh;
    bool quad = false;
    for (const std::string& name : toc.ucdmeshes) {
      UcdMesh m(DBGetUcdmesh(db_, name.c_str()));
      if (m && m->ndims == 3) {
        addUcdBlock(name, std::move(m));
        mesh = name;
        break;
      }
    }
    if (mesh.empty())
      for (const std::string& name : toc.quadmeshes) {
        QuadMesh m(DBGetQuadmesh(db_, name.c_str()));
        if (m && m->ndims == 3) {
          addQuadBlock(name, std::move(m));
          mesh = name, quad = true;
          break;
        }
      }
    if (mesh.empty()) fail("", "no 3-D ucd or quad mesh");
    char meshOfVar[1024];
    for (const std::string& name : quad ? toc.quadvars : toc.ucdvars) {
      if (DBInqMeshname(db_, name.c_str(), meshOfVar) < 0) continue;
      std::string owner(meshOfVar);
      if (owner.rfind('/') != std::string::npos) owner = owner.substr(owner.rfind('/') + 1);
      if (owner != mesh) continue;
      readVariable(name, name, 0, quad);
    }
  }

  void assemble() {
    MeshAssembler assembler(path_);
    assembler.setPoints(std::move(gathered_.points), Place{"node", 0});
    const size_t cells = gathered_.cellTypes.size();
    for (size_t c = 0; c < cells; ++c)
      assembler.addVtkCell(gathered_.cellTypes[c],
                           std::span<const int64_t>(gathered_.ids.data() + gathered_.cellOffsets[c],
                                                    gathered_.cellOffsets[c + 1] - gathered_.cellOffsets[c]),
                           Place{"zone", c});
    for (FieldArray& field : gathered_.pointFields) assembler.addPointField(std::move(field), Place{"node", 0});
    for (FieldArray& field : gathered_.cellFields) assembler.addCellField(std::move(field), Place{"zone", 0});
    loaded_->mesh = assembler.finish(&loaded_->stats);
  }

 private:
  std::string path_;
  DBfile* db_;
  const ReadOptions& options_;
  LoadedMesh* loaded_;
  Gathered gathered_;
  std::vector<std::string> blockNames_;
  std::vector<bool> blockIsQuad_;
  std::vector<std::array<int64_t, 4>> quadDims_;  // per quad block: nx, ny, nz, column-major
};

}  // namespace

LoadedMesh readSilo(const std::string& path, const ReadOptions& options) {
  SiloFile file(path);
  if (!file) {
    // An HDF5 file may also be netCDF-4, which Debian's libexodusII cannot open.
    std::FILE* f = std::fopen(path.c_str(), "rb");
    char magic[8] = {};
    const bool hdf5 = f && std::fread(magic, 1, 8, f) == 8 && std::memcmp(magic, "\x89HDF\r\n\x1a\n", 8) == 0;
    if (f) std::fclose(f);
    throw InputError(path, "",
                     hdf5 ? "an HDF5 file libsilo cannot open: a damaged SILO file, or netCDF-4 (Exodus II files in "
                            "netCDF-4 form are not read: Debian's libexodusII lacks it; nccopy -k classic converts them)"
                          : "not a SILO file libsilo can open");
  }
  LoadedMesh loaded;
  loaded.format = "silo";
  SiloReader reader(path, file.db(), options, &loaded);
  reader.readDirectory();
  reader.assemble();
  return loaded;
}

}  // namespace cellproj
