// Tests of readVtu (engine/io/vtu_reader.cpp): the real data sets, small
// files written here in every encoding VTK uses, and one test per kind of
// bad input. The writer below follows VTK's vtkXMLWriter layout on its own
// (headers, zlib blocks, base64 streams), so a reader that misreads the
// layout disagrees with it.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
namespace {

// ---------------------------------------------------------------- files

std::string tempPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string testName = info ? concat(info->test_suite_name(), "_", info->name()) : "none";
  std::replace(testName.begin(), testName.end(), '/', '_');
  return concat(::testing::TempDir(), "vtu_test_", getpid(), "_", testName, "_", name);
}

std::string writeFile(const std::string& name, const std::string& contents) {
  const std::string path = tempPath(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), std::streamsize(contents.size()));
  EXPECT_TRUE(out.good()) << path;
  return path;
}

std::string dataFile(const std::string& relative) { return std::string(CELLPROJ_DATA_DIR) + "/" + relative; }

// ---------------------------------------------------------------- a grid to write

// Values are held as double and converted to `type` when written; every
// value below is exact in its type and in double.
struct TestArray {
  std::string name;
  std::string type;
  int components = 1;
  std::vector<double> values;
};

struct TestGrid {
  uint64_t numberOfPoints = 0, numberOfCells = 0;  // the attributes, as written
  TestArray points{"Points", "Float64", 3, {}};
  TestArray connectivity{"connectivity", "Int64", 1, {}};
  TestArray offsets{"offsets", "Int64", 1, {}};
  TestArray types{"types", "UInt8", 1, {}};
  std::vector<TestArray> extraCellArrays;  // faces, faceoffsets
  std::vector<TestArray> pointData, cellData;
};

// Point (i, j, k) of a 3 x 2 x 2 lattice is pointIndex i + 3 j + 6 k; point
// 12 hangs below the origin. Cells: two hexahedra, a tetrahedron that is
// left-handed as listed (so the assembler reorients it), a line (skipped as
// non-volume), and a copy of the second hexahedron marked hidden.
constexpr int kPoints = 13;
constexpr int kFileCells = 5;
const double kMaterial[kFileCells] = {7, 9, 11, 13, 15};

TestGrid referenceGrid(double shiftX = 0.0) {
  TestGrid grid;
  grid.numberOfPoints = kPoints;
  grid.numberOfCells = kFileCells;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) grid.points.values.insert(grid.points.values.end(), {i + shiftX, double(j), double(k)});
  grid.points.values.insert(grid.points.values.end(), {shiftX, 0.0, -1.0});

  const std::vector<std::vector<int>> cells = {
      {0, 1, 4, 3, 6, 7, 10, 9}, {1, 2, 5, 4, 7, 8, 11, 10}, {0, 1, 3, 12}, {0, 1}, {1, 2, 5, 4, 7, 8, 11, 10}};
  const int vtkTypes[kFileCells] = {12, 12, 10, 3, 12};
  for (int cellIndex = 0; cellIndex < kFileCells; ++cellIndex) {
    for (int id : cells[cellIndex]) grid.connectivity.values.push_back(id);
    grid.offsets.values.push_back(double(grid.connectivity.values.size()));
    grid.types.values.push_back(vtkTypes[cellIndex]);
  }

  auto perPoint = [](const char* name, const char* type, std::function<double(int)> value) {
    TestArray array{name, type, 1, {}};
    for (int pointIndex = 0; pointIndex < kPoints; ++pointIndex) array.values.push_back(value(pointIndex));
    return array;
  };
  grid.pointData.push_back(perPoint("temperature", "Float64", [](int p) { return 10.0 + 0.25 * p; }));
  TestArray velocity{"velocity", "Float32", 3, {}};
  for (int pointIndex = 0; pointIndex < kPoints; ++pointIndex)
    velocity.values.insert(velocity.values.end(), {double(pointIndex), -0.5 * pointIndex, 2.0});
  grid.pointData.push_back(velocity);
  grid.pointData.push_back(perPoint("small", "Int8", [](int p) { return p - 6.0; }));
  grid.pointData.push_back(perPoint("code", "UInt8", [](int p) { return 3.0 * p + 200; }));
  grid.pointData.push_back(perPoint("level", "Int16", [](int p) { return -300.0 * p; }));
  grid.pointData.push_back(perPoint("count", "UInt16", [](int p) { return 5000.0 * p; }));
  grid.pointData.push_back(perPoint("depth", "Int32", [](int p) { return -100000.0 * p; }));
  grid.pointData.push_back(perPoint("serial", "UInt32", [](int p) { return 4000000000.0 + p; }));
  grid.pointData.push_back(perPoint("stamp", "Int64", [](int p) { return -1099511627776.0 - p; }));
  grid.pointData.push_back(perPoint("ident", "UInt64", [](int p) { return 1099511627776.0 + p; }));

  grid.cellData.push_back({"material", "Int32", 1, {kMaterial, kMaterial + kFileCells}});
  // Bit 1 (DUPLICATECELL) alone must not hide a cell; bit 32 (HIDDENCELL) does.
  grid.cellData.push_back({"vtkGhostType", "UInt8", 1, {0, 0, 1, 0, 32}});
  return grid;
}

// ---------------------------------------------------------------- the writer

enum class Mode { Ascii, Inline, AppendedRaw, AppendedBase64 };

struct Encoding {
  std::string label;
  Mode mode = Mode::Ascii;
  bool zlib = false;
  bool header64 = false;
  bool bigEndian = false;
  size_t blockSize = 32768;
};

void PrintTo(const Encoding& encoding, std::ostream* out) { *out << encoding.label; }

// Deliberate damage, for the bad-input tests.
struct Damage {
  // Edits the header words of the named array before they are written.
  std::function<void(const std::string& arrayName, std::vector<uint64_t>& words)> header;
  int lastBlockExtraBytes = 0;  // the last zlib block is compressed from this many bytes more (or fewer)
  bool garbleZlib = false;      // break every zlib stream's header
  std::set<std::string> omit;   // arrays not written
};

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t at = 0; at < bytes.size(); at += 3) {
    uint32_t group = uint32_t(uint8_t(bytes[at])) << 16;
    if (at + 1 < bytes.size()) group |= uint32_t(uint8_t(bytes[at + 1])) << 8;
    if (at + 2 < bytes.size()) group |= uint32_t(uint8_t(bytes[at + 2]));
    out += kAlphabet[(group >> 18) & 63];
    out += kAlphabet[(group >> 12) & 63];
    out += at + 1 < bytes.size() ? kAlphabet[(group >> 6) & 63] : '=';
    out += at + 2 < bytes.size() ? kAlphabet[group & 63] : '=';
  }
  return out;
}

template <typename T>
void appendWord(std::string* out, T value, bool bigEndian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (bigEndian) std::reverse(raw, raw + sizeof(T));
  out->append(raw, sizeof(T));
}

std::string typedBytes(const TestArray& array, bool bigEndian) {
  std::string out;
  for (double value : array.values) {
    const std::string& t = array.type;
    if (t == "Int8") appendWord(&out, int8_t(value), bigEndian);
    else if (t == "UInt8") appendWord(&out, uint8_t(value), bigEndian);
    else if (t == "Int16") appendWord(&out, int16_t(value), bigEndian);
    else if (t == "UInt16") appendWord(&out, uint16_t(value), bigEndian);
    else if (t == "Int32") appendWord(&out, int32_t(value), bigEndian);
    else if (t == "UInt32") appendWord(&out, uint32_t(value), bigEndian);
    else if (t == "Int64") appendWord(&out, int64_t(value), bigEndian);
    else if (t == "UInt64") appendWord(&out, uint64_t(value), bigEndian);
    else if (t == "Float32") appendWord(&out, float(value), bigEndian);
    else if (t == "Float64") appendWord(&out, value, bigEndian);
    else ADD_FAILURE() << "test writer: no type " << t;
  }
  return out;
}

std::string asciiText(const TestArray& array) {
  std::string out;
  for (double value : array.values) {
    char text[64];
    std::to_chars_result result;
    if (array.type == "Float32")
      result = std::to_chars(text, text + sizeof text, float(value));
    else if (array.type == "Float64")
      result = std::to_chars(text, text + sizeof text, value);
    else if (array.type == "UInt64")
      result = std::to_chars(text, text + sizeof text, uint64_t(value));
    else
      result = std::to_chars(text, text + sizeof text, int64_t(value));
    out.append(text, result.ptr);
    out += ' ';
  }
  return out;
}

struct Payload {
  std::string header, data;
};

Payload binaryPayload(const TestArray& array, const Encoding& encoding, const Damage& damage) {
  const std::string bytes = typedBytes(array, encoding.bigEndian);
  Payload payload;
  std::vector<uint64_t> words;
  if (!encoding.zlib) {
    words = {bytes.size()};
    payload.data = bytes;
  } else {
    const size_t blockSize = encoding.blockSize;
    const size_t blockCount = (bytes.size() + blockSize - 1) / blockSize;
    words = {blockCount, blockSize, bytes.size() % blockSize};
    for (size_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
      std::string block = bytes.substr(blockIndex * blockSize, blockSize);
      if (blockIndex + 1 == blockCount) {
        if (damage.lastBlockExtraBytes > 0) block.append(size_t(damage.lastBlockExtraBytes), 'x');
        if (damage.lastBlockExtraBytes < 0) block.resize(block.size() - size_t(-damage.lastBlockExtraBytes));
      }
      std::string compressed(compressBound(uLong(block.size())), '\0');
      uLongf compressedSize = uLongf(compressed.size());
      EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(compressed.data()), &compressedSize,
                          reinterpret_cast<const Bytef*>(block.data()), uLong(block.size()), 6),
                Z_OK);
      compressed.resize(compressedSize);
      if (damage.garbleZlib) compressed[0] = char(0xff);
      words.push_back(compressedSize);
      payload.data += compressed;
    }
  }
  if (damage.header) damage.header(array.name, words);
  for (uint64_t word : words) {
    if (encoding.header64)
      appendWord(&payload.header, word, encoding.bigEndian);
    else
      appendWord(&payload.header, uint32_t(word), encoding.bigEndian);
  }
  return payload;
}

std::string writeVtuText(const std::vector<TestGrid>& pieces, const Encoding& encoding, const Damage& damage = {}) {
  std::string appended;
  auto dataArray = [&](const TestArray& array, const std::string& indent) -> std::string {
    if (damage.omit.count(array.name)) return "";
    std::string element = concat(indent, "<DataArray type=\"", array.type, "\" Name=\"", array.name, "\"");
    if (array.components != 1) element += concat(" NumberOfComponents=\"", array.components, "\"");
    switch (encoding.mode) {
      case Mode::Ascii:
        return element + concat(" format=\"ascii\">\n", indent, "  ", asciiText(array), "\n", indent, "</DataArray>\n");
      case Mode::Inline: {
        const Payload payload = binaryPayload(array, encoding, damage);
        // VTK: a compressed array's header and blocks are separate base64 streams.
        const std::string text =
            encoding.zlib ? base64(payload.header) + base64(payload.data) : base64(payload.header + payload.data);
        return element + concat(" format=\"binary\">\n", indent, "  ", text, "\n", indent, "</DataArray>\n");
      }
      case Mode::AppendedRaw:
      case Mode::AppendedBase64: {
        const Payload payload = binaryPayload(array, encoding, damage);
        const size_t offset = appended.size();
        if (encoding.mode == Mode::AppendedRaw)
          appended += payload.header + payload.data;
        else
          appended += encoding.zlib ? base64(payload.header) + base64(payload.data)
                                    : base64(payload.header + payload.data);
        return element + concat(" format=\"appended\" offset=\"", offset, "\"/>\n");
      }
    }
    return "";
  };

  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\"";
  xml += encoding.bigEndian ? " byte_order=\"BigEndian\"" : " byte_order=\"LittleEndian\"";
  xml += encoding.header64 ? " header_type=\"UInt64\"" : " header_type=\"UInt32\"";
  if (encoding.zlib && encoding.mode != Mode::Ascii) xml += " compressor=\"vtkZLibDataCompressor\"";
  xml += ">\n  <UnstructuredGrid>\n";
  for (const TestGrid& grid : pieces) {
    xml += concat("    <Piece NumberOfPoints=\"", grid.numberOfPoints, "\" NumberOfCells=\"", grid.numberOfCells, "\">\n");
    xml += "      <PointData>\n";
    for (const TestArray& array : grid.pointData) xml += dataArray(array, "        ");
    xml += "      </PointData>\n      <CellData>\n";
    for (const TestArray& array : grid.cellData) xml += dataArray(array, "        ");
    xml += "      </CellData>\n      <Points>\n" + dataArray(grid.points, "        ") + "      </Points>\n";
    xml += "      <Cells>\n";
    xml += dataArray(grid.connectivity, "        ") + dataArray(grid.offsets, "        ") + dataArray(grid.types, "        ");
    for (const TestArray& array : grid.extraCellArrays) xml += dataArray(array, "        ");
    xml += "      </Cells>\n    </Piece>\n";
  }
  xml += "  </UnstructuredGrid>\n";
  if (encoding.mode == Mode::AppendedRaw || encoding.mode == Mode::AppendedBase64) {
    xml += encoding.mode == Mode::AppendedRaw ? "  <AppendedData encoding=\"raw\">\n   _"
                                              : "  <AppendedData encoding=\"base64\">\n   _";
    xml += appended + "\n  </AppendedData>\n";
  }
  xml += "</VTKFile>\n";
  return xml;
}

std::string writeVtu(const std::string& name, const std::vector<TestGrid>& pieces, const Encoding& encoding,
                     const Damage& damage = {}) {
  return writeFile(name, writeVtuText(pieces, encoding, damage));
}

// ---------------------------------------------------------------- checks

const FieldArray* field(const Mesh& mesh, const std::string& name) {
  const FieldArray* found = mesh.findPointField(name);
  EXPECT_NE(found, nullptr) << "no point field " << name;
  return found;
}

std::pair<double, double> fieldRange(const FieldArray& array, int component) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (size_t at = size_t(component); at < array.values.size(); at += size_t(array.components)) {
    low = std::min(low, array.values[at]);
    high = std::max(high, array.values[at]);
  }
  return {low, high};
}

void expectSameMesh(const LoadedMesh& actual, const LoadedMesh& expected) {
  const Mesh& a = actual.mesh;
  const Mesh& e = expected.mesh;
  EXPECT_EQ(actual.format, "vtu");
  EXPECT_EQ(a.points, e.points);
  EXPECT_EQ(a.cellTypes, e.cellTypes);
  EXPECT_EQ(a.cellOffsets, e.cellOffsets);
  EXPECT_EQ(a.connectivity, e.connectivity);
  EXPECT_EQ(a.sourceCells, e.sourceCells);
  ASSERT_EQ(a.pointFields.size(), e.pointFields.size());
  for (size_t fieldIndex = 0; fieldIndex < e.pointFields.size(); ++fieldIndex) {
    EXPECT_EQ(a.pointFields[fieldIndex].name, e.pointFields[fieldIndex].name);
    EXPECT_EQ(a.pointFields[fieldIndex].components, e.pointFields[fieldIndex].components);
    EXPECT_EQ(a.pointFields[fieldIndex].values, e.pointFields[fieldIndex].values) << e.pointFields[fieldIndex].name;
  }
  EXPECT_EQ(actual.stats.fileCells, expected.stats.fileCells);
  EXPECT_EQ(actual.stats.filePoints, expected.stats.filePoints);
  EXPECT_EQ(actual.stats.skipped, expected.stats.skipped);
  EXPECT_EQ(actual.stats.reduced, expected.stats.reduced);
  EXPECT_EQ(actual.stats.reoriented, expected.stats.reoriented);
}

// Checks a mesh read from referenceGrid() against the grid itself.
void expectReferenceContents(const LoadedMesh& loaded) {
  const Mesh& mesh = loaded.mesh;
  const TestGrid grid = referenceGrid();
  ASSERT_EQ(mesh.pointCount(), size_t(kPoints));
  for (int pointIndex = 0; pointIndex < kPoints; ++pointIndex)
    EXPECT_EQ(mesh.points[pointIndex], Vec3(grid.points.values[3 * pointIndex], grid.points.values[3 * pointIndex + 1],
                                            grid.points.values[3 * pointIndex + 2]));
  EXPECT_EQ(loaded.stats.fileCells, uint64_t(kFileCells));
  EXPECT_EQ(loaded.stats.filePoints, uint64_t(kPoints));
  EXPECT_EQ(loaded.stats.skipped, (std::map<std::string, uint64_t>{{"VTK_LINE", 1}, {"hidden", 1}}));
  EXPECT_EQ(loaded.stats.reoriented, 1u);
  ASSERT_EQ(mesh.cellCount(), 3u);
  EXPECT_EQ(mesh.cellTypes, (std::vector<CellType>{CellType::Hexahedron, CellType::Hexahedron, CellType::Tetra}));
  EXPECT_EQ(mesh.sourceCells, (std::vector<uint32_t>{0, 1, 2}));
  auto firstHex = mesh.cellVertices(0);
  EXPECT_EQ(std::vector<uint32_t>(firstHex.begin(), firstHex.end()), (std::vector<uint32_t>{0, 1, 4, 3, 6, 7, 10, 9}));

  for (const TestArray& array : grid.pointData) {
    const FieldArray* loadedField = field(mesh, array.name);
    if (!loadedField) continue;
    EXPECT_EQ(loadedField->components, array.components) << array.name;
    EXPECT_EQ(loadedField->values, array.values) << array.name;
  }
  EXPECT_EQ(mesh.findPointField("vtkGhostType"), nullptr);
  // The cell field averaged over the volume cells at each point: the
  // hidden copy of the second hexahedron (15) and the line (13) take no part.
  const FieldArray* material = field(mesh, "material");
  ASSERT_NE(material, nullptr);
  EXPECT_EQ(material->values[6], 7.0);                    // first hexahedron only
  EXPECT_EQ(material->values[2], 9.0);                    // second hexahedron only
  EXPECT_EQ(material->values[12], 11.0);                  // tetrahedron only
  EXPECT_EQ(material->values[1], (7.0 + 9.0 + 11.0) / 3);  // all three
  EXPECT_EQ(material->values[0], (7.0 + 11.0) / 2);
}

// Runs the reader, expecting an InputError whose message names the file
// and contains `problem`; returns the message.
std::string expectInputError(const std::string& path, const std::string& problem) {
  try {
    readVtu(path);
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << "expected '" << problem << "' in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  } catch (const std::exception& other) {
    ADD_FAILURE() << "not an InputError: " << other.what();
    return "";
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

const Encoding kAscii{"Ascii", Mode::Ascii};
const Encoding kInline{"InlineBase64", Mode::Inline};
const Encoding kAppendedRaw{"AppendedRaw", Mode::AppendedRaw};
const Encoding kAppendedBase64{"AppendedBase64", Mode::AppendedBase64};
const Encoding kAppendedRawZlib{"AppendedRawZlib", Mode::AppendedRaw, true};

// ---------------------------------------------------------------- real data

TEST(VtuRealData, FireUgAppendedBase64Zlib) {
  const std::string path = dataFile("fire_ug/fire_ug.vtu");
  ASSERT_TRUE(std::ifstream(path).good()) << path;
  const LoadedMesh loaded = readVtu(path);
  const Mesh& mesh = loaded.mesh;
  EXPECT_EQ(loaded.format, "vtu");
  EXPECT_EQ(loaded.stats.filePoints, 12323u);
  EXPECT_EQ(loaded.stats.fileCells, 10462u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 0u);
  EXPECT_EQ(mesh.pointCount(), 12323u);
  EXPECT_EQ(mesh.countCells(CellType::Hexahedron) + loaded.stats.droppedFlat, 10462u);
  EXPECT_EQ(mesh.cellCount(), 10462u);

  const FieldArray* t = field(mesh, "t");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->components, 1);
  EXPECT_NEAR(fieldRange(*t, 0).first, 298.38, 0.01);
  EXPECT_NEAR(fieldRange(*t, 0).second, 692.24, 0.01);
  const FieldArray* mfrac = field(mesh, "mfrac");
  ASSERT_NE(mfrac, nullptr);
  EXPECT_EQ(fieldRange(*mfrac, 0).first, 0.0);
  EXPECT_NEAR(fieldRange(*mfrac, 0).second, 0.5156, 1e-4);

  // uvw is written beside its own components u, v, w: each must match.
  const FieldArray* uvw = field(mesh, "uvw");
  const FieldArray* u = field(mesh, "u");
  const FieldArray* v = field(mesh, "v");
  const FieldArray* w = field(mesh, "w");
  ASSERT_TRUE(uvw && u && v && w);
  ASSERT_EQ(uvw->components, 3);
  ASSERT_EQ(uvw->values.size(), 3 * mesh.pointCount());
  size_t mismatches = 0;
  for (size_t pointIndex = 0; pointIndex < mesh.pointCount(); ++pointIndex)
    mismatches += uvw->values[3 * pointIndex] != u->values[pointIndex] ||
                  uvw->values[3 * pointIndex + 1] != v->values[pointIndex] ||
                  uvw->values[3 * pointIndex + 2] != w->values[pointIndex];
  EXPECT_EQ(mismatches, 0u);
  EXPECT_NEAR(fieldRange(*v, 0).second, 3.8220, 1e-4);

  double low = 1e300, high = -1e300;
  for (const Vec3& p : mesh.points) {
    low = std::min({low, p.x, p.y, p.z});
    high = std::max({high, p.x, p.y, p.z});
  }
  EXPECT_EQ(low, 0.0);
  EXPECT_EQ(high, 6.0);
}

TEST(VtuRealData, UnisimInlineBase64ZlibWithHiddenCells) {
  const std::string path = dataFile("unisim_ii_d/UNISIM-II-D.vtu");
  ASSERT_TRUE(std::ifstream(path).good()) << path;
  const LoadedMesh loaded = readVtu(path);
  const Mesh& mesh = loaded.mesh;
  EXPECT_EQ(loaded.stats.filePoints, 58433u);
  EXPECT_EQ(loaded.stats.fileCells, 47610u);
  EXPECT_EQ(loaded.stats.skipped.at("hidden"), 14775u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 14775u);
  EXPECT_EQ(mesh.pointCount(), 58433u);
  // All cells are non-degenerate hexahedra; the visible ones are kept.
  const uint64_t visible = 47610u - 14775u;
  EXPECT_EQ(loaded.stats.droppedFlat, 0u);
  EXPECT_TRUE(loaded.stats.reduced.empty());
  EXPECT_EQ(mesh.cellCount(), visible);
  EXPECT_EQ(mesh.countCells(CellType::Hexahedron), visible);
  // Every kept cell comes from a distinct file cell.
  std::set<uint32_t> sources(mesh.sourceCells.begin(), mesh.sourceCells.end());
  EXPECT_EQ(sources.size(), visible);

  for (const char* name : {"BLOCK_I", "BLOCK_J", "BLOCK_K", "vtkOriginalCellIds"}) EXPECT_NE(mesh.findPointField(name), nullptr) << name;
  EXPECT_EQ(mesh.findPointField("vtkGhostType"), nullptr);
  // Averages of the cell values, so within the cell ranges the file states
  // (RangeMin/RangeMax attributes); points used by no visible cell get 0.
  const std::pair<const char*, double> maxima[] = {{"BLOCK_I", 45}, {"BLOCK_J", 68}, {"BLOCK_K", 14},
                                                   {"vtkOriginalCellIds", 47609}};
  for (auto [name, maximum] : maxima) {
    const FieldArray* blockField = mesh.findPointField(name);
    if (!blockField) continue;
    auto [low, high] = fieldRange(*blockField, 0);
    EXPECT_GE(low, 0.0) << name;
    EXPECT_LE(high, maximum) << name;
    EXPECT_GT(high, 0.8 * maximum) << name;
  }

  // The Points element states the range of |p| over all points.
  double lowMagnitude = 1e300, highMagnitude = 0;
  for (const Vec3& p : mesh.points) {
    lowMagnitude = std::min(lowMagnitude, glm::length(p));
    highMagnitude = std::max(highMagnitude, glm::length(p));
  }
  EXPECT_NEAR(lowMagnitude, 7484029.186245596, 1e-6);
  EXPECT_NEAR(highMagnitude, 7492517.019340163, 1e-6);
}

// ---------------------------------------------------------------- encodings

TEST(VtuEncodings, AsciiMatchesTheGridWritten) {
  expectReferenceContents(readVtu(writeVtu("grid.vtu", {referenceGrid()}, kAscii)));
}

class VtuEncodingsRoundTrip : public ::testing::TestWithParam<Encoding> {};

TEST_P(VtuEncodingsRoundTrip, ReadsBackAsTheAsciiFile) {
  const LoadedMesh reference = readVtu(writeVtu("ascii.vtu", {referenceGrid()}, kAscii));
  const LoadedMesh loaded = readVtu(writeVtu("grid.vtu", {referenceGrid()}, GetParam()));
  expectSameMesh(loaded, reference);
  expectReferenceContents(loaded);
}

INSTANTIATE_TEST_SUITE_P(
    VtuEncodings, VtuEncodingsRoundTrip,
    ::testing::Values(kInline, kAppendedRaw, kAppendedBase64, Encoding{"InlineZlib", Mode::Inline, true},
                      kAppendedRawZlib, Encoding{"AppendedBase64Zlib", Mode::AppendedBase64, true},
                      Encoding{"UInt64Header", Mode::AppendedRaw, false, true},
                      Encoding{"UInt64HeaderInlineZlib", Mode::Inline, true, true},
                      Encoding{"BigEndian", Mode::AppendedRaw, false, false, true},
                      Encoding{"BigEndianInline", Mode::Inline, false, false, true},
                      Encoding{"BigEndianUInt64Zlib", Mode::AppendedBase64, true, true, true},
                      // Several blocks, the last partial (no array here is a multiple of 40 bytes).
                      Encoding{"ZlibManyBlocks", Mode::AppendedRaw, true, false, false, 40},
                      // 8-byte arrays fill their last block exactly: lastblocksize 0.
                      Encoding{"ZlibFullLastBlock", Mode::Inline, true, false, false, 8}),
    [](const ::testing::TestParamInfo<Encoding>& info) { return info.param.label; });

TEST(VtuEncodings, ReadMeshFileRecognisesVtu) {
  const LoadedMesh loaded = readMeshFile(writeVtu("grid.vtu", {referenceGrid()}, kAppendedRawZlib));
  EXPECT_EQ(loaded.format, "vtu");
  expectReferenceContents(loaded);
}

TEST(VtuEncodings, LegacyTypeNames) {
  TestGrid grid = referenceGrid();
  std::string text = writeVtuText({grid}, kAscii);
  // "Float64" -> "Double" for temperature and Points; "Float32" -> "Float" for velocity.
  for (size_t at; (at = text.find("\"Float64\"")) != std::string::npos;) text.replace(at, 9, "\"Double\"");
  for (size_t at; (at = text.find("\"Float32\"")) != std::string::npos;) text.replace(at, 9, "\"Float\"");
  expectReferenceContents(readVtu(writeFile("legacy.vtu", text)));
}

TEST(VtuEncodings, MixedFormatsInOneFile) {
  // ParaView writes some arrays ascii beside appended ones; each element's
  // format attribute decides.
  std::string text = writeVtuText({referenceGrid()}, kAppendedRaw);
  const std::string asciiTypes = writeVtuText({referenceGrid()}, kAscii);
  const size_t typesAt = text.find("<DataArray type=\"UInt8\" Name=\"types\"");
  const size_t typesEnd = text.find("/>", typesAt) + 2;
  const size_t asciiAt = asciiTypes.find("<DataArray type=\"UInt8\" Name=\"types\"");
  const size_t asciiEnd = asciiTypes.find("</DataArray>", asciiAt) + 12;
  text.replace(typesAt, typesEnd - typesAt, asciiTypes.substr(asciiAt, asciiEnd - asciiAt));
  expectReferenceContents(readVtu(writeFile("mixed.vtu", text)));
}

TEST(VtuEncodings, ConnectivityAndOffsetsOfOtherIntegerTypes) {
  for (const char* type : {"Int32", "UInt32", "UInt16", "UInt8", "Int16"}) {
    TestGrid grid = referenceGrid();
    grid.connectivity.type = type;
    grid.offsets.type = type;
    expectReferenceContents(readVtu(writeVtu(concat(type, ".vtu"), {grid}, kAppendedBase64)));
  }
}

// ---------------------------------------------------------------- pieces and cells

TEST(VtuPieces, TwoPiecesAreConcatenated) {
  const LoadedMesh loaded =
      readVtu(writeVtu("pieces.vtu", {referenceGrid(), referenceGrid(10.0)}, Encoding{"", Mode::Inline, true}));
  const Mesh& mesh = loaded.mesh;
  ASSERT_EQ(mesh.pointCount(), size_t(2 * kPoints));
  EXPECT_EQ(mesh.points[kPoints], Vec3(10, 0, 0));
  EXPECT_EQ(loaded.stats.fileCells, uint64_t(2 * kFileCells));
  EXPECT_EQ(loaded.stats.skipped, (std::map<std::string, uint64_t>{{"VTK_LINE", 2}, {"hidden", 2}}));
  ASSERT_EQ(mesh.cellCount(), 6u);
  // The second piece's ids are offset by the first piece's 13 points.
  auto firstHexOfSecondPiece = mesh.cellVertices(3);
  EXPECT_EQ(std::vector<uint32_t>(firstHexOfSecondPiece.begin(), firstHexOfSecondPiece.end()),
            (std::vector<uint32_t>{13, 14, 17, 16, 19, 20, 23, 22}));
  EXPECT_EQ(mesh.sourceCells, (std::vector<uint32_t>{0, 1, 2, 5, 6, 7}));
  const FieldArray* temperature = field(mesh, "temperature");
  ASSERT_NE(temperature, nullptr);
  ASSERT_EQ(temperature->values.size(), size_t(2 * kPoints));
  EXPECT_EQ(temperature->values[kPoints + 4], 11.0);
  const FieldArray* material = field(mesh, "material");
  ASSERT_NE(material, nullptr);
  EXPECT_EQ(material->values[kPoints + 2], 9.0);
  EXPECT_EQ(material->values[kPoints + 12], 11.0);
}

TEST(VtuPieces, IdsAreLocalToTheirPiece) {
  TestGrid first = referenceGrid();
  first.connectivity.values[0] = kPoints;  // a point of the second piece, not of this one
  expectInputError(writeVtu("local.vtu", {first, referenceGrid(10.0)}, kAscii),
                   "cell 0: vertex id 13 out of range [0, 13) of Piece 0");
}

TEST(VtuPieces, PieceMissingAnArrayTheFirstHas) {
  TestGrid second = referenceGrid(10.0);
  second.pointData.erase(second.pointData.begin());
  expectInputError(writeVtu("missing.vtu", {referenceGrid(), second}, kAscii),
                   "Piece 1 has no point array 'temperature'");
}

TEST(VtuCells, PolyhedronIsSkippedAndItsFaceArraysIgnored) {
  TestGrid grid = referenceGrid();
  // The line becomes a polyhedron (a cube given by its 6 faces).
  const std::vector<double> cube = {0, 1, 4, 3, 6, 7, 10, 9};
  grid.connectivity.values.erase(grid.connectivity.values.begin() + 20, grid.connectivity.values.begin() + 22);
  grid.connectivity.values.insert(grid.connectivity.values.begin() + 20, cube.begin(), cube.end());
  grid.offsets.values = {8, 16, 20, 28, 36};
  grid.types.values[3] = 42;
  TestArray faces{"faces", "Int64", 1, {6, 4, 0, 3, 4, 1, 4, 6, 7, 10, 9, 4, 0, 1, 7, 6,
                                        4, 3, 9, 10, 4, 4, 0, 6, 9, 3, 4, 1, 4, 10, 7}};
  TestArray faceOffsets{"faceoffsets", "Int64", 1, {-1, -1, -1, double(faces.values.size()), -1}};
  grid.extraCellArrays = {faces, faceOffsets};
  const LoadedMesh loaded = readVtu(writeVtu("polyhedron.vtu", {grid}, kAppendedRawZlib));
  EXPECT_EQ(loaded.stats.skipped, (std::map<std::string, uint64_t>{{"VTK_POLYHEDRON", 1}, {"hidden", 1}}));
  EXPECT_EQ(loaded.mesh.cellCount(), 3u);
  EXPECT_EQ(loaded.mesh.findPointField("faces"), nullptr);
}

TEST(VtuCells, EmptyPieceIsAllowed) {
  TestGrid empty = referenceGrid();
  empty.numberOfPoints = empty.numberOfCells = 0;
  for (TestArray* array : {&empty.points, &empty.connectivity, &empty.offsets, &empty.types}) array->values.clear();
  for (TestArray& array : empty.pointData) array.values.clear();
  for (TestArray& array : empty.cellData) array.values.clear();
  const LoadedMesh loaded = readVtu(writeVtu("empty.vtu", {referenceGrid(), empty}, Encoding{"", Mode::Inline, true}));
  EXPECT_EQ(loaded.mesh.pointCount(), size_t(kPoints));
  EXPECT_EQ(loaded.stats.fileCells, uint64_t(kFileCells));
}

// ---------------------------------------------------------------- bad input

TEST(VtuBadInput, MissingFile) { expectInputError(tempPath("does_not_exist.vtu"), "cannot open"); }

TEST(VtuBadInput, TruncatedInlineFile) {
  const std::string text = writeVtuText({referenceGrid()}, kInline);
  expectInputError(writeFile("cut.vtu", text.substr(0, text.size() / 2)), "not well-formed XML");
}

// Where the Points array starts in the text of an appended file: the
// reader reads Points first.
size_t appendedPointsStart(const std::string& text) {
  const size_t element = text.find("Name=\"Points\"");
  const size_t offsetAt = text.find("offset=\"", element) + 8;
  const size_t dataStart = text.find('_', text.find("<AppendedData")) + 1;
  return dataStart + std::stoul(text.substr(offsetAt, text.find('"', offsetAt) - offsetAt));
}

TEST(VtuBadInput, TruncatedAppendedData) {
  const std::string text = writeVtuText({referenceGrid()}, kAppendedRaw);
  expectInputError(writeFile("cut.vtu", text.substr(0, appendedPointsStart(text) + 40)),
                   "file ends early: DataArray 'Points' (Piece 0 Points) needs 312 bytes, at most 36 left");
}

TEST(VtuBadInput, TruncatedAppendedBase64) {
  const std::string text = writeVtuText({referenceGrid()}, kAppendedBase64);
  expectInputError(
      writeFile("cut.vtu", text.substr(0, appendedPointsStart(text) + 100) + "\n</AppendedData></VTKFile>"),
      "file ends early");
}

TEST(VtuBadInput, Base64GarbageNamesItsByte) {
  std::string text = writeVtuText({referenceGrid()}, kInline);
  const size_t dataStart = text.find_first_not_of(" \n", text.find("format=\"binary\">") + 16);
  text[dataStart + 5] = '!';
  const std::string message = expectInputError(writeFile("garbage.vtu", text), "invalid base64 character '!'");
  EXPECT_NE(message.find(concat("byte ", dataStart + 5, ":")), std::string::npos) << message;
}

TEST(VtuFields, AnArrayThatDoesNotParseIsSkippedUnlessItIsTheScenes) {
  // The second point array (velocity) damaged: passed over with a warning
  // when the scene renders temperature; an error when it renders velocity
  // or takes the first field (ReadOptions::field).
  std::string text = writeVtuText({referenceGrid()}, kInline);
  const size_t velocity = text.find("Name=\"velocity\"");
  ASSERT_NE(velocity, std::string::npos);
  const size_t dataStart = text.find_first_not_of(" \n", text.find('>', velocity) + 1);
  text[dataStart + 5] = '!';
  const std::string path = writeFile("damaged_velocity.vtu", text);
  const LoadedMesh loaded = readVtu(path, ReadOptions{-1, "temperature"});
  EXPECT_EQ(loaded.mesh.findPointField("velocity"), nullptr);
  EXPECT_NE(loaded.mesh.findPointField("temperature"), nullptr);
  EXPECT_NE(loaded.mesh.findPointField("small"), nullptr);
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_NE(loaded.warnings[0].find("array 'velocity' skipped (invalid base64 character '!'"), std::string::npos)
      << loaded.warnings[0];
  expectInputError(path, "invalid base64 character '!'");
  EXPECT_THROW(readVtu(path, ReadOptions{-1, "velocity"}), InputError);
}

TEST(VtuBadInput, Base64EndsInsideAGroup) {
  std::string text = writeVtuText({referenceGrid()}, kInline);
  const size_t dataStart = text.find_first_not_of(" \n", text.find("format=\"binary\">") + 16);
  const size_t dataEnd = text.find_first_of(" \n", dataStart);
  text.erase(dataEnd - 3, 3);
  expectInputError(writeFile("short.vtu", text), "base64");
}

TEST(VtuBadInput, DecompressedLargerThanTheHeaderStates) {
  Damage damage;
  damage.lastBlockExtraBytes = 1;
  expectInputError(writeVtu("larger.vtu", {referenceGrid()}, kAppendedRawZlib, damage),
                   "decompresses to more than");
}

TEST(VtuBadInput, DecompressedSmallerThanTheHeaderStates) {
  Damage damage;
  damage.lastBlockExtraBytes = -1;
  expectInputError(writeVtu("smaller.vtu", {referenceGrid()}, Encoding{"", Mode::AppendedBase64, true}, damage),
                   "but the header states");
}

TEST(VtuBadInput, CorruptZlibStream) {
  Damage damage;
  damage.garbleZlib = true;
  expectInputError(writeVtu("corrupt.vtu", {referenceGrid()}, kAppendedRawZlib, damage), "is not valid zlib data");
}

TEST(VtuBadInput, ZlibBlockClaimsMoreThanDeflateCanExpand) {
  // Connectivity has no count to compare with, so only the expansion bound
  // stops a forged block size from being allocated.
  Damage damage;
  damage.header = [](const std::string& name, std::vector<uint64_t>& words) {
    if (name == "connectivity") words = {1, 4000000000u, 0, words[3]};
  };
  expectInputError(writeVtu("expand.vtu", {referenceGrid()}, kAppendedRawZlib, damage), "more than zlib can expand");
}

TEST(VtuBadInput, ZlibHeaderClaimsMoreBlocksThanTheFileHolds) {
  Damage damage;
  damage.header = [](const std::string& name, std::vector<uint64_t>& words) {
    if (name == "connectivity") words[0] = 3000000000u;
  };
  expectInputError(writeVtu("blocks.vtu", {referenceGrid()}, kAppendedRawZlib, damage),
                   "blocks, more than the file can hold");
}

TEST(VtuBadInput, UncompressedByteCountPastTheEnd) {
  Damage damage;
  damage.header = [](const std::string& name, std::vector<uint64_t>& words) {
    if (name == "connectivity") words[0] = 8000000000u;
  };
  expectInputError(writeVtu("past.vtu", {referenceGrid()}, Encoding{"", Mode::AppendedRaw, false, true}, damage),
                   "file ends early");
}

TEST(VtuBadInput, HeaderByteCountDisagreesWithNumberOfPoints) {
  Damage damage;
  damage.header = [](const std::string& name, std::vector<uint64_t>& words) {
    if (name == "temperature") words[0] -= 8;
  };
  expectInputError(writeVtu("header.vtu", {referenceGrid()}, kInline, damage),
                   "holds 12 values, but NumberOfPoints=13 x 1 components needs 13");
}

TEST(VtuBadInput, NumberOfPointsDisagreesWithThePoints) {
  TestGrid grid = referenceGrid();
  grid.numberOfPoints = 14;
  expectInputError(writeVtu("points.vtu", {grid}, kAscii), "holds 39 values, but NumberOfPoints=14 x 3 components needs 42");
}

TEST(VtuBadInput, NumberOfCellsDisagreesWithTheOffsets) {
  TestGrid grid = referenceGrid();
  grid.numberOfCells = 4;
  expectInputError(writeVtu("cells.vtu", {grid}, kAppendedBase64), "holds 5 values, but NumberOfCells=4 needs 4");
}

TEST(VtuBadInput, HugeNumberOfPointsIsNotAllocated) {
  TestGrid grid = referenceGrid();
  grid.numberOfPoints = 1000000000000ull;
  expectInputError(writeVtu("huge.vtu", {grid}, kAppendedRaw), "NumberOfPoints=1000000000000");
  expectInputError(writeVtu("huge_zlib.vtu", {grid}, kAppendedRawZlib), "NumberOfPoints=1000000000000");
  expectInputError(writeVtu("huge_ascii.vtu", {grid}, kAscii), "NumberOfPoints=1000000000000");
}

TEST(VtuBadInput, OffsetsDecrease) {
  TestGrid grid = referenceGrid();
  grid.offsets.values = {8, 20, 16, 22, 30};
  expectInputError(writeVtu("offsets.vtu", {grid}, kAscii), "decrease at cell 2 (16 after 20)");
}

TEST(VtuBadInput, OffsetPastTheEndOfConnectivity) {
  TestGrid grid = referenceGrid();
  grid.offsets.values.back() = 33;
  expectInputError(writeVtu("offsets.vtu", {grid}, kAppendedRaw), "is past the end of connectivity (30 ids)");
}

TEST(VtuBadInput, NegativeOffset) {
  TestGrid grid = referenceGrid();
  grid.offsets.type = "Int32";
  grid.offsets.values[0] = -8;
  expectInputError(writeVtu("negative.vtu", {grid}, kInline), "decrease at cell 0");
}

TEST(VtuBadInput, VertexIdOutOfRange) {
  TestGrid grid = referenceGrid();
  grid.connectivity.values[3] = 99;
  expectInputError(writeVtu("ids.vtu", {grid}, kAppendedRawZlib), "cell 0: vertex id 99 out of range [0, 13)");
}

TEST(VtuBadInput, UnknownCellType) {
  TestGrid grid = referenceGrid();
  grid.types.values[1] = 99;
  expectInputError(writeVtu("types.vtu", {grid}, kAscii), "cell 1: unknown cell type 99");
}

TEST(VtuBadInput, NonFiniteCoordinate) {
  TestGrid grid = referenceGrid();
  grid.points.values[7] = std::numeric_limits<double>::quiet_NaN();
  expectInputError(writeVtu("nan.vtu", {grid}, kAppendedRaw), "point 2 has a non-finite coordinate");
  grid.points.values[7] = std::numeric_limits<double>::infinity();
  expectInputError(writeVtu("inf.vtu", {grid}, kAscii), "point 2 has a non-finite coordinate");
}

TEST(VtuBadInput, MissingTypesArray) {
  Damage damage;
  damage.omit = {"types"};
  expectInputError(writeVtu("notypes.vtu", {referenceGrid()}, kAppendedRaw, damage),
                   "NumberOfCells=5 but no 'types' DataArray in <Cells>");
}

TEST(VtuBadInput, MissingConnectivityArray) {
  Damage damage;
  damage.omit = {"connectivity"};
  expectInputError(writeVtu("noconn.vtu", {referenceGrid()}, kAscii, damage), "no 'connectivity' DataArray");
}

TEST(VtuBadInput, MissingPoints) {
  Damage damage;
  damage.omit = {"Points"};
  expectInputError(writeVtu("nopoints.vtu", {referenceGrid()}, kInline, damage),
                   "NumberOfPoints=13 but no <Points> DataArray");
}

TEST(VtuBadInput, MissingNumberOfCells) {
  std::string text = writeVtuText({referenceGrid()}, kAscii);
  text.replace(text.find(" NumberOfCells=\"5\""), 18, "");
  expectInputError(writeFile("nocount.vtu", text), "line 4: <Piece> has no NumberOfCells attribute");
}

TEST(VtuBadInput, AsciiValueNotANumber) {
  std::string text = writeVtuText({referenceGrid()}, kAscii);
  const size_t at = text.find("10.25");  // temperature of point 1
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 5, "10.2x");
  expectInputError(writeFile("word.vtu", text), "line 7: DataArray 'temperature' (Piece 0 PointData): '10.2x' is not a number");
}

TEST(VtuBadInput, AsciiIntegerOutOfItsTypeRange) {
  std::string text = writeVtuText({referenceGrid()}, kAscii);
  const size_t at = text.find(" 236 ");  // code of point 12: 3 * 12 + 200
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 5, " 256 ");
  expectInputError(writeFile("range.vtu", text), "'256' is not in the range of UInt8");
}

TEST(VtuBadInput, FloatConnectivity) {
  TestGrid grid = referenceGrid();
  grid.connectivity.type = "Float32";
  expectInputError(writeVtu("float.vtu", {grid}, kAppendedRaw), "must have an integer type, not Float32");
}

TEST(VtuBadInput, AppendedOffsetPastTheEnd) {
  std::string text = writeVtuText({referenceGrid()}, kAppendedRaw);
  text.replace(text.find("offset=\"0\""), 10, "offset=\"999999\"");
  expectInputError(writeFile("offset.vtu", text), "offset 999999 is past the end of the appended data");
}

TEST(VtuBadInput, AppendedDataWithoutUnderscore) {
  std::string text = writeVtuText({referenceGrid()}, kAppendedBase64);
  text[text.find('_', text.find("<AppendedData"))] = 'A';
  expectInputError(writeFile("marker.vtu", text), "expected '_' where the appended data starts");
}

TEST(VtuBadInput, AppendedFormatWithoutAppendedData) {
  std::string text = writeVtuText({referenceGrid()}, kAppendedRaw);
  const size_t at = text.find("  <AppendedData");
  text = text.substr(0, at) + "</VTKFile>\n";
  expectInputError(writeFile("noappended.vtu", text), "is appended, but the file has no appended data");
}

TEST(VtuBadInput, UnsupportedCompressor) {
  std::string text = writeVtuText({referenceGrid()}, kAppendedRawZlib);
  text.replace(text.find("vtkZLibDataCompressor"), 21, "vtkLZ4DataCompressor");
  expectInputError(writeFile("lz4.vtu", text), "compressor 'vtkLZ4DataCompressor' is not supported");
}

TEST(VtuBadInput, UnknownHeaderType) {
  std::string text = writeVtuText({referenceGrid()}, kAppendedRaw);
  text.replace(text.find("header_type=\"UInt32\""), 20, "header_type=\"UInt16\"");
  expectInputError(writeFile("header.vtu", text), "unknown header_type 'UInt16'");
}

TEST(VtuBadInput, UnknownDataType) {
  std::string text = writeVtuText({referenceGrid()}, kInline);
  text.replace(text.find("type=\"Float64\""), 14, "type=\"Float65\"");
  expectInputError(writeFile("type.vtu", text), "has unknown type 'Float65'");
}

TEST(VtuBadInput, NotAnUnstructuredGrid) {
  std::string text = writeVtuText({referenceGrid()}, kAscii);
  text.replace(text.find("type=\"UnstructuredGrid\""), 23, "type=\"PolyData\"");
  expectInputError(writeFile("poly.vtu", text), "VTKFile type 'PolyData' is not supported");
}

// Every prefix of a file, and many single-byte corruptions, must end in a
// mesh or an InputError: never a crash, a sanitizer report or another exception.
TEST(VtuBadInput, TruncationsAndCorruptionsNeverCrash) {
  const Encoding encodings[] = {kAscii, kInline, kAppendedRaw, kAppendedBase64, kAppendedRawZlib,
                                Encoding{"", Mode::Inline, true, true, true}};
  for (const Encoding& encoding : encodings) {
    const std::string text = writeVtuText({referenceGrid()}, encoding);
    const std::string path = tempPath("fuzz.vtu");
    auto survive = [&](const std::string& contents, const std::string& what) {
      writeFile("fuzz.vtu", contents);
      try {
        readVtu(path);
      } catch (const InputError&) {
      } catch (const std::exception& other) {
        ADD_FAILURE() << what << ": " << other.what();
      }
    };
    for (size_t length = 0; length < text.size(); length += 7) survive(text.substr(0, length), concat("prefix ", length));
    const char replacements[] = {'\0', '9', '<', '=', char(0xff)};
    for (size_t at = 0; at < text.size(); at += 5) {
      std::string damaged = text;
      damaged[at] = replacements[at % sizeof replacements];
      survive(damaged, concat("byte ", at));
    }
  }
}

}  // namespace
}  // namespace cellproj
