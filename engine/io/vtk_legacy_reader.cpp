// VTK legacy format reader (.vtk), as vtkDataReader / vtkUnstructuredGridReader
// read it: "# vtk DataFile Version x.y", a title line, ASCII or BINARY
// (binary numbers are big-endian), then a DATASET. UNSTRUCTURED_GRID with the
// classic CELLS layout (count, ids per cell) or the 5.1 layout
// (OFFSETS/CONNECTIVITY); STRUCTURED_GRID, RECTILINEAR_GRID and
// STRUCTURED_POINTS become hexahedra. POINT_DATA and CELL_DATA arrays
// (SCALARS, VECTORS, NORMALS, TENSORS, TEXTURE_COORDINATES, GLOBAL_IDS,
// FIELD) become fields; LOOKUP_TABLE, COLOR_SCALARS and METADATA are read
// past. A field whose values do not parse (strings, a bad number, a wrong
// tuple count) is passed over with a warning unless it is the scene's
// (ReadOptions::field). Places in messages are lines in ASCII files and byte offsets in
// BINARY ones (binary data makes line numbers meaningless after it).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>

#include "engine/core/error.h"
#include "engine/io/bytes.h"
#include "engine/io/readers.h"

namespace cellproj {

namespace {

enum class DataType { Bit, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

int dataTypeSize(DataType type) {
  switch (type) {
    case DataType::Bit: return 0;
    case DataType::Int8: case DataType::UInt8: return 1;
    case DataType::Int16: case DataType::UInt16: return 2;
    case DataType::Int32: case DataType::UInt32: case DataType::Float32: return 4;
    case DataType::Int64: case DataType::UInt64: case DataType::Float64: return 8;
  }
  return 0;
}

std::string upper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = char(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

class LegacyParser {
 public:
  LegacyParser(const std::string& file, const std::vector<uint8_t>& bytes) : file_(file), bytes_(bytes) {}

  void setBinary(bool binary) { binary_ = binary; }
  bool binary() const { return binary_; }

  // The place of the next unread byte: a line in ASCII, a byte offset in BINARY.
  std::string place() const { return binary_ ? atByte(pos_) : atLine(line_); }
  Place placeValue() const { return binary_ ? Place{"byte", pos_} : Place{"line", line_}; }

  [[noreturn]] void fail(const std::string& problem) const { throw InputError(file_, place(), problem); }

  // One line of text (without its end of line); false at the end of the file.
  bool readLine(std::string* text) {
    if (pos_ >= bytes_.size()) return false;
    size_t end = pos_;
    while (end < bytes_.size() && bytes_[end] != '\n') ++end;
    text->assign(reinterpret_cast<const char*>(bytes_.data() + pos_), end - pos_);
    if (!text->empty() && text->back() == '\r') text->pop_back();
    pos_ = std::min(end + 1, bytes_.size());
    ++line_;
    return true;
  }

  // The next whitespace-separated token, or "" at the end of the file.
  std::string_view token() {
    while (pos_ < bytes_.size() && std::isspace(bytes_[pos_])) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    const size_t start = pos_;
    while (pos_ < bytes_.size() && !std::isspace(bytes_[pos_])) ++pos_;
    return {reinterpret_cast<const char*>(bytes_.data() + start), pos_ - start};
  }

  std::string_view expectToken(const char* what) {
    std::string_view t = token();
    if (t.empty()) fail(concat("file ends early: expected ", what));
    return t;
  }

  // Peeks the next token without consuming it.
  std::string peekToken() {
    const size_t savedPos = pos_;
    const uint64_t savedLine = line_;
    std::string t(token());
    pos_ = savedPos;
    line_ = savedLine;
    return t;
  }

  int64_t expectCount(const char* what) {
    std::string_view t = expectToken(what);
    int64_t value = 0;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || end != t.data() + t.size() || value < 0)
      fail(concat("expected ", what, " (a non-negative integer), found '", t, "'"));
    return value;
  }

  DataType expectDataType() {
    const std::string t = upper(expectToken("a data type"));
    if (std::optional<DataType> type = dataTypeOf(t)) return *type;
    fail(concat("unknown data type '", t, "'"));
  }

  // A legacy data type by its (upper-case) name; nullopt for the ones that
  // are not numbers (string, utf8_string, variant) or not known.
  static std::optional<DataType> dataTypeOf(const std::string& t) {
    if (t == "BIT") return DataType::Bit;
    if (t == "CHAR" || t == "SIGNED_CHAR" || t == "VTKTYPEINT8") return DataType::Int8;
    if (t == "UNSIGNED_CHAR" || t == "VTKTYPEUINT8") return DataType::UInt8;
    if (t == "SHORT" || t == "VTKTYPEINT16") return DataType::Int16;
    if (t == "UNSIGNED_SHORT" || t == "VTKTYPEUINT16") return DataType::UInt16;
    if (t == "INT" || t == "VTKTYPEINT32" || t == "VTKIDTYPE") return DataType::Int32;
    if (t == "UNSIGNED_INT" || t == "VTKTYPEUINT32") return DataType::UInt32;
    if (t == "LONG" || t == "VTKTYPEINT64" || t == "LONG_LONG") return DataType::Int64;
    if (t == "UNSIGNED_LONG" || t == "VTKTYPEUINT64" || t == "UNSIGNED_LONG_LONG") return DataType::UInt64;
    if (t == "FLOAT" || t == "VTKTYPEFLOAT32") return DataType::Float32;
    if (t == "DOUBLE" || t == "VTKTYPEFLOAT64") return DataType::Float64;
    return std::nullopt;
  }

  // Where the parser is, to come back to (reset).
  struct Mark {
    size_t pos;
    uint64_t line;
  };
  Mark mark() const { return {pos_, line_}; }
  void reset(Mark m) { pos_ = m.pos, line_ = m.line; }

  // Passes over `count` values that need not parse: in ASCII `count`
  // tokens (VTK writes a string array's strings one token each, spaces
  // escaped), in BINARY their bytes; a BINARY type of unknown size
  // (strings) cannot be passed over and fails.
  void passOver(uint64_t count, std::optional<DataType> type, const char* what) {
    if (!binary_) {
      for (uint64_t k = 0; k < count; ++k) expectToken(what);
      return;
    }
    if (!type) fail(concat(what, ": values of a type whose size BINARY files do not state"));
    checkFits(count, *type, what);
    startBinaryData();
    const uint64_t bytes = *type == DataType::Bit ? (count + 7) / 8 : count * uint64_t(dataTypeSize(*type));
    ByteCursor cursor(file_, bytes_.data(), bytes_.size());
    cursor.seek(pos_);
    cursor.skip(bytes, what);
    pos_ = cursor.offset();
  }

  // a * b for counts from the file, failing instead of wrapping around.
  uint64_t product(uint64_t a, uint64_t b, const char* what) const {
    if (a != 0 && b > UINT64_MAX / a) fail(concat(what, ": count ", a, " x ", b, " is too large"));
    return a * b;
  }

  // Binary data starts after the end of the keyword line.
  void startBinaryData() {
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n') {
      if (!std::isspace(bytes_[pos_])) fail("unexpected text before binary data");
      ++pos_;
    }
    if (pos_ < bytes_.size()) ++pos_;
  }

  // Checks that `count` values of `type` can be present before anything is
  // allocated: in BINARY the exact bytes, in ASCII at least one character and
  // one separator per value.
  void checkFits(uint64_t count, DataType type, const char* what) {
    const uint64_t left = bytes_.size() - std::min(pos_, bytes_.size());
    // BINARY bits are packed eight to a byte.
    const bool fits = binary_ ? (type == DataType::Bit ? (count + 7) / 8 <= left
                                                       : count <= left / uint64_t(std::max(dataTypeSize(type), 1)))
                              : count <= (left + 1) / 2;
    if (!fits) fail(concat("file ends early: ", what, " needs ", count, " values"));
  }

  // `count` numbers of `type` as doubles (ASCII: "nan" and "inf" allowed).
  // `bit`: 0 or 1; in ASCII one token each, in BINARY packed eight to a
  // byte, the first in the high bit, as VTK's writer packs them.
  void readReals(uint64_t count, DataType type, const char* what, std::vector<double>* out) {
    checkFits(count, type, what);
    out->resize(size_t(count));
    if (binary_ && type == DataType::Bit) {
      startBinaryData();
      ByteCursor cursor(file_, bytes_.data(), bytes_.size());
      cursor.seek(pos_);
      cursor.need((count + 7) / 8, what);
      uint8_t byte = 0;
      for (uint64_t k = 0; k < count; ++k) {
        if (k % 8 == 0) byte = cursor.read<uint8_t>(true, what);
        (*out)[k] = double((byte >> (7 - k % 8)) & 1u);
      }
      pos_ = cursor.offset();
      return;
    }
    if (binary_) {
      startBinaryData();
      ByteCursor cursor(file_, bytes_.data(), bytes_.size());
      cursor.seek(pos_);
      cursor.need(count * uint64_t(dataTypeSize(type)), what);
      for (uint64_t k = 0; k < count; ++k) (*out)[k] = readBinary(cursor, type, what);
      pos_ = cursor.offset();
      return;
    }
    for (uint64_t k = 0; k < count; ++k) {
      std::string_view t = expectToken(what);
      double value;
      auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
      if (ec == std::errc::result_out_of_range) {
        value = std::strtod(std::string(t).c_str(), nullptr);  // denormals and overflow: as strtod says
      } else if (ec != std::errc() || end != t.data() + t.size()) {
        fail(concat(what, ": '", t, "' is not a number"));
      }
      if (type == DataType::Bit && value != 0.0 && value != 1.0) fail(concat(what, ": '", t, "' is not a bit (0 or 1)"));
      (*out)[k] = value;
    }
  }

  void readInts(uint64_t count, DataType type, const char* what, std::vector<int64_t>* out,
                std::vector<uint64_t>* places = nullptr) {
    if (type == DataType::Float32 || type == DataType::Float64 || type == DataType::Bit)
      fail(concat(what, " must be integers"));
    checkFits(count, type, what);
    out->resize(size_t(count));
    if (places) places->resize(size_t(count));
    if (binary_) {
      startBinaryData();
      ByteCursor cursor(file_, bytes_.data(), bytes_.size());
      cursor.seek(pos_);
      cursor.need(count * uint64_t(dataTypeSize(type)), what);
      for (uint64_t k = 0; k < count; ++k) {
        if (places) (*places)[k] = cursor.offset();
        (*out)[k] = int64_t(readBinary(cursor, type, what));
      }
      pos_ = cursor.offset();
      return;
    }
    for (uint64_t k = 0; k < count; ++k) {
      std::string_view t = expectToken(what);
      if (places) (*places)[k] = line_;
      int64_t value;
      auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
      if (ec != std::errc() || end != t.data() + t.size()) fail(concat(what, ": '", t, "' is not an integer"));
      (*out)[k] = value;
    }
  }

  void skipValues(uint64_t count, DataType type, const char* what) {
    std::vector<double> ignored;
    readReals(count, type, what, &ignored);
  }

  // Skips a METADATA block: lines up to the next empty line (VTK 9 writes it
  // after an array).
  void skipMetadata() {
    std::string text;
    readLine(&text);  // rest of the METADATA line
    while (readLine(&text)) {
      bool blank = std::all_of(text.begin(), text.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
      if (blank) return;
    }
  }

 private:
  double readBinary(ByteCursor& cursor, DataType type, const char* what) {
    switch (type) {
      case DataType::Int8: return cursor.read<int8_t>(true, what);
      case DataType::UInt8: return cursor.read<uint8_t>(true, what);
      case DataType::Int16: return cursor.read<int16_t>(true, what);
      case DataType::UInt16: return cursor.read<uint16_t>(true, what);
      case DataType::Int32: return cursor.read<int32_t>(true, what);
      case DataType::UInt32: return cursor.read<uint32_t>(true, what);
      case DataType::Int64: return double(cursor.read<int64_t>(true, what));
      case DataType::UInt64: return double(cursor.read<uint64_t>(true, what));
      case DataType::Float32: return cursor.read<float>(true, what);
      case DataType::Float64: return cursor.read<double>(true, what);
      case DataType::Bit: break;
    }
    return 0.0;
  }

  const std::string& file_;
  const std::vector<uint8_t>& bytes_;
  size_t pos_ = 0;
  uint64_t line_ = 1;
  bool binary_ = false;
};

struct CellList {
  std::vector<int64_t> offsets;       // cellCount + 1
  std::vector<int64_t> connectivity;
  std::vector<uint64_t> places;       // per cell: line or byte where its ids start
  bool present = false;
};

class LegacyReader {
 public:
  LegacyReader(const std::string& file, const std::vector<uint8_t>& bytes, const ReadOptions& options)
      : file_(file), parser_(file, bytes), assembler_(file), options_(options) {}

  LoadedMesh read() {
    std::string text;
    if (!parser_.readLine(&text) || text.rfind("# vtk DataFile Version", 0) != 0)
      throw InputError(file_, atLine(1), "not a VTK legacy file (no '# vtk DataFile Version' header)");
    if (!parser_.readLine(&text)) parser_.fail("file ends early: expected the title line");
    const std::string encoding = upper(parser_.expectToken("ASCII or BINARY"));
    if (encoding != "ASCII" && encoding != "BINARY") parser_.fail(concat("expected ASCII or BINARY, found '", encoding, "'"));
    if (upper(parser_.expectToken("DATASET")) != "DATASET") parser_.fail("expected DATASET");
    const std::string dataset = upper(parser_.expectToken("a dataset type"));
    // The binary flag only changes how data after a keyword line is read.
    parser_.setBinary(encoding == "BINARY");
    if (dataset == "UNSTRUCTURED_GRID")
      readUnstructured();
    else if (dataset == "STRUCTURED_GRID" || dataset == "RECTILINEAR_GRID" || dataset == "STRUCTURED_POINTS")
      readStructured(dataset);
    else
      parser_.fail(concat("dataset ", dataset, " has no volume cells (UNSTRUCTURED_GRID, STRUCTURED_GRID, "
                          "RECTILINEAR_GRID or STRUCTURED_POINTS expected)"));
    readAttributes();
    LoadedMesh loaded;
    loaded.mesh = assembler_.finish(&loaded.stats);
    loaded.format = parser_.binary() ? "vtk-legacy-binary" : "vtk-legacy-ascii";
    loaded.warnings = std::move(warnings_);
    return loaded;
  }

 private:
  void readPoints() {
    const uint64_t count = uint64_t(parser_.expectCount("the point count"));
    const DataType type = parser_.expectDataType();
    const Place where = parser_.placeValue();
    std::vector<double> xyz;
    parser_.readReals(parser_.product(count, 3, "POINTS"), type, "POINTS", &xyz);
    std::vector<Vec3> points(static_cast<size_t>(count));
    for (size_t pointIndex = 0; pointIndex < count; ++pointIndex)
      points[pointIndex] = {xyz[3 * pointIndex], xyz[3 * pointIndex + 1], xyz[3 * pointIndex + 2]};
    assembler_.setPoints(std::move(points), where);
    havePoints_ = true;
  }

  // FIELD data of the dataset itself (TIME, CYCLE, ...): read past.
  void readFieldArrays(uint64_t tuplesExpected, bool keep, bool pointData) {
    parser_.expectToken("the field name");
    const uint64_t arrays = uint64_t(parser_.expectCount("the array count"));
    for (uint64_t a = 0; a < arrays; ++a) {
      std::string name(parser_.expectToken("an array name"));
      if (upper(name) == "METADATA") {
        parser_.skipMetadata();
        --a;
        continue;
      }
      const uint64_t components = uint64_t(parser_.expectCount("the component count"));
      const uint64_t tuples = uint64_t(parser_.expectCount("the tuple count"));
      const std::string typeName = upper(parser_.expectToken("a data type"));
      if (components == 0 || components > 64) parser_.fail(concat("array '", name, "' has ", components, " components"));
      const uint64_t count = parser_.product(tuples, components, "FIELD array");
      std::string problem;
      if (keep && tuples != tuplesExpected) problem = concat("array '", name, "' has ", tuples, " tuples, expected ", tuplesExpected);
      // The dataset's own FIELD data (keep false) is never the scene's field.
      readField(FieldArray{name, int(components), {}}, count, typeName, "FIELD array", problem, keep, pointData);
    }
  }

  // The values of one field: stored, or, when they do not parse (or
  // `problem` says what is wrong with them) and the field is not the
  // scene's (ReadOptions::field), passed over with a warning.
  void readField(FieldArray field, uint64_t count, const std::string& typeName, const char* what,
                 const std::string& problem, bool keep, bool pointData) {
    const std::optional<DataType> type = LegacyParser::dataTypeOf(typeName);
    const LegacyParser::Mark start = parser_.mark();
    const Place where = parser_.placeValue();
    try {
      if (!type) parser_.fail(concat("unknown data type '", typeName, "'"));
      if (!problem.empty()) parser_.fail(problem);
      parser_.readReals(count, *type, what, &field.values);
    } catch (const InputError& error) {
      if (keep && options_.mustRead(field.name)) throw;
      parser_.reset(start);
      try {
        parser_.passOver(count, type, what);
      } catch (const InputError&) {
        throw error;  // what was wrong with the field, not that it cannot be passed over
      }
      if (keep) warnings_.push_back(concat(error.place(), ": '", field.name, "' skipped (", error.problem(), ")"));
      return;
    }
    if (keep) store(std::move(field), pointData, where);
  }

  void readUnstructured() {
    CellList cells;
    std::vector<int64_t> types;
    std::vector<uint64_t> typePlaces;
    for (;;) {
      std::string keyword = upper(parser_.peekToken());
      if (keyword == "POINTS") {
        parser_.token();
        readPoints();
      } else if (keyword == "FIELD") {
        parser_.token();
        readFieldArrays(0, false, false);
      } else if (keyword == "CELLS") {
        parser_.token();
        readCells(&cells);
      } else if (keyword == "CELL_TYPES") {
        parser_.token();
        const uint64_t count = uint64_t(parser_.expectCount("the cell type count"));
        parser_.readInts(count, parser_.binary() ? DataType::Int32 : DataType::Int64, "CELL_TYPES", &types, &typePlaces);
      } else if (keyword == "METADATA") {
        parser_.token();
        parser_.skipMetadata();
      } else {
        break;
      }
    }
    if (!havePoints_) parser_.fail("no POINTS section");
    if (!cells.present) parser_.fail("no CELLS section");
    const uint64_t cellCount = cells.offsets.size() - 1;
    if (types.size() != cellCount)
      parser_.fail(concat("CELL_TYPES lists ", types.size(), " cells, CELLS lists ", cellCount));
    const char* unit = parser_.binary() ? "byte" : "line";
    for (uint64_t cellIndex = 0; cellIndex < cellCount; ++cellIndex) {
      const int64_t vtkType = types[cellIndex];
      if (vtkType < 0 || vtkType > 255 || !isKnownVtkCellType(int(vtkType)))
        throw InputError(file_, concat(unit, " ", typePlaces[cellIndex]), concat("unknown cell type ", vtkType));
      std::span<const int64_t> ids(cells.connectivity.data() + cells.offsets[cellIndex],
                                   size_t(cells.offsets[cellIndex + 1] - cells.offsets[cellIndex]));
      assembler_.addVtkCell(int(vtkType), ids, {unit, cells.places[cellIndex]});
    }
  }

  void readCells(CellList* cells) {
    if (!havePoints_) parser_.fail("CELLS before POINTS");
    const uint64_t first = uint64_t(parser_.expectCount("the cell count"));
    const uint64_t second = uint64_t(parser_.expectCount("the cell list size"));
    cells->present = true;
    if (upper(parser_.peekToken()) == "OFFSETS") {
      // VTK 5.1 layout: CELLS nOffsets nConnectivity, then two arrays.
      parser_.token();
      const DataType offsetType = parser_.expectDataType();
      if (first == 0) parser_.fail("CELLS with OFFSETS needs at least one offset");
      parser_.readInts(first, offsetType, "OFFSETS", &cells->offsets, &cells->places);
      if (upper(parser_.expectToken("CONNECTIVITY")) != "CONNECTIVITY") parser_.fail("expected CONNECTIVITY");
      const DataType connectivityType = parser_.expectDataType();
      parser_.readInts(second, connectivityType, "CONNECTIVITY", &cells->connectivity);
      if (cells->offsets[0] != 0) parser_.fail(concat("OFFSETS must start at 0, found ", cells->offsets[0]));
      for (size_t k = 1; k < cells->offsets.size(); ++k)
        if (cells->offsets[k] < cells->offsets[k - 1] || uint64_t(cells->offsets[k]) > second)
          throw InputError(file_, concat(parser_.binary() ? "byte " : "line ", cells->places[k]),
                           concat("offset ", cells->offsets[k], " of cell ", k - 1, " is out of order or past the ",
                                  second, " connectivity entries"));
      if (uint64_t(cells->offsets.back()) != second)
        parser_.fail(concat("last offset ", cells->offsets.back(), " differs from the connectivity size ", second));
      cells->places.pop_back();
      return;
    }
    // Classic layout: per cell its vertex count and ids; `second` counts both.
    std::vector<int64_t> flat;
    std::vector<uint64_t> flatPlaces;
    parser_.readInts(second, DataType::Int32, "CELLS", &flat, &flatPlaces);
    cells->offsets.assign(1, 0);
    cells->offsets.reserve(size_t(std::min<uint64_t>(first, second)) + 1);
    cells->connectivity.reserve(flat.size());
    size_t at = 0;
    for (uint64_t cellIndex = 0; cellIndex < first; ++cellIndex) {
      if (at >= flat.size())
        parser_.fail(concat("CELLS promises ", first, " cells but its ", second, " entries hold only ", cellIndex));
      const int64_t count = flat[at];
      if (count < 0 || uint64_t(count) > flat.size() - at - 1)
        throw InputError(file_, concat(parser_.binary() ? "byte " : "line ", flatPlaces[at]),
                         concat("cell ", cellIndex, " has ", count, " vertices, more than the CELLS entries left"));
      cells->places.push_back(flatPlaces[at]);
      cells->connectivity.insert(cells->connectivity.end(), flat.begin() + at + 1, flat.begin() + at + 1 + count);
      cells->offsets.push_back(int64_t(cells->connectivity.size()));
      at += size_t(count) + 1;
    }
    if (at != flat.size()) parser_.fail(concat("CELLS size ", second, " does not match its ", first, " cells (", at, " used)"));
  }

  void readStructured(const std::string& dataset) {
    int64_t dims[3] = {-1, -1, -1};
    std::vector<double> axes[3];
    Vec3 origin{0.0}, spacing{1.0};
    for (;;) {
      std::string keyword = upper(parser_.peekToken());
      if (keyword == "DIMENSIONS") {
        parser_.token();
        for (int64_t& d : dims) d = parser_.expectCount("a dimension");
      } else if (keyword == "POINTS" && dataset == "STRUCTURED_GRID") {
        parser_.token();
        readPoints();
      } else if (keyword == "ORIGIN" || keyword == "SPACING" || keyword == "ASPECT_RATIO") {
        parser_.token();
        Vec3& target = keyword == "ORIGIN" ? origin : spacing;
        std::vector<double> values;
        const bool wasBinary = parser_.binary();
        parser_.setBinary(false);  // these are always text
        parser_.readReals(3, DataType::Float64, keyword.c_str(), &values);
        parser_.setBinary(wasBinary);
        target = {values[0], values[1], values[2]};
      } else if (keyword == "X_COORDINATES" || keyword == "Y_COORDINATES" || keyword == "Z_COORDINATES") {
        parser_.token();
        const int axis = keyword[0] - 'X';
        const uint64_t count = uint64_t(parser_.expectCount("the coordinate count"));
        const DataType type = parser_.expectDataType();
        parser_.readReals(count, type, keyword.c_str(), &axes[axis]);
      } else if (keyword == "FIELD") {
        parser_.token();
        readFieldArrays(0, false, false);
      } else {
        break;
      }
    }
    if (dims[0] < 0) parser_.fail("no DIMENSIONS");
    for (int64_t d : dims)
      if (d < 1) parser_.fail(concat("dimension ", d, " must be at least 1"));
    const uint64_t pointCount =
        parser_.product(parser_.product(uint64_t(dims[0]), uint64_t(dims[1]), "DIMENSIONS"), uint64_t(dims[2]), "DIMENSIONS");
    if (dataset == "STRUCTURED_GRID") {
      if (!havePoints_) parser_.fail("no POINTS section");
      if (assembler_.pointCount() != pointCount)
        parser_.fail(concat("POINTS has ", assembler_.pointCount(), " points, DIMENSIONS give ", pointCount));
    } else {
      if (dataset == "RECTILINEAR_GRID")
        for (int axis = 0; axis < 3; ++axis)
          if (int64_t(axes[axis].size()) != dims[axis])
            parser_.fail(concat("axis ", char('X' + axis), " has ", axes[axis].size(), " coordinates, DIMENSIONS give ",
                                dims[axis]));
      // Generated points: bounded by the file's own stated dimensions, so
      // refuse sizes no file of this length could describe data for.
      if (pointCount > 64ull * 1024 * 1024) parser_.fail(concat("DIMENSIONS give ", pointCount, " points, too many"));
      std::vector<Vec3> points;
      points.reserve(size_t(pointCount));
      for (int64_t k = 0; k < dims[2]; ++k)
        for (int64_t j = 0; j < dims[1]; ++j)
          for (int64_t i = 0; i < dims[0]; ++i)
            points.push_back(dataset == "RECTILINEAR_GRID"
                                 ? Vec3{axes[0][i], axes[1][j], axes[2][k]}
                                 : origin + Vec3{double(i), double(j), double(k)} * spacing);
      assembler_.setPoints(std::move(points), parser_.placeValue());
      havePoints_ = true;
    }
    assembler_.addStructuredBlock(dims, 0, {}, "");
  }

  void store(FieldArray field, bool pointData, Place where) {
    if (pointData)
      assembler_.addPointField(std::move(field), where);
    else
      assembler_.addCellField(std::move(field), where);
  }

  void readAttributes() {
    bool pointData = true;
    uint64_t tuples = 0;
    bool inSection = false;
    for (;;) {
      std::string keyword = upper(parser_.token());
      if (keyword.empty()) return;
      if (keyword == "POINT_DATA" || keyword == "CELL_DATA") {
        pointData = keyword == "POINT_DATA";
        tuples = uint64_t(parser_.expectCount("the tuple count"));
        const uint64_t expected = pointData ? assembler_.pointCount() : assembler_.fileCells();
        if (tuples != expected)
          parser_.fail(concat(keyword, " ", tuples, " does not match the ", expected, pointData ? " points" : " cells"));
        inSection = true;
        continue;
      }
      if (keyword == "METADATA") {
        parser_.skipMetadata();
        continue;
      }
      if (!inSection) parser_.fail(concat("unexpected '", keyword, "' (expected POINT_DATA or CELL_DATA)"));
      if (keyword == "FIELD") {
        readFieldArrays(tuples, true, pointData);
        continue;
      }
      if (keyword == "LOOKUP_TABLE") {
        parser_.expectToken("the table name");
        const uint64_t size = uint64_t(parser_.expectCount("the table size"));
        parser_.skipValues(parser_.product(size, 4, "LOOKUP_TABLE"), parser_.binary() ? DataType::UInt8 : DataType::Float64, "LOOKUP_TABLE");
        continue;
      }
      std::string name(parser_.expectToken("an array name"));
      int components = 1;
      std::string type = "FLOAT";
      if (keyword == "COLOR_SCALARS") {
        components = int(parser_.expectCount("the component count"));
        if (components < 1 || components > 4) parser_.fail("COLOR_SCALARS needs 1 to 4 components");
        parser_.skipValues(parser_.product(tuples, uint64_t(components), "COLOR_SCALARS"), parser_.binary() ? DataType::UInt8 : DataType::Float64,
                           "COLOR_SCALARS");
        continue;
      }
      if (keyword == "TEXTURE_COORDINATES") {
        components = int(parser_.expectCount("the dimension"));
        if (components < 1 || components > 3) parser_.fail("TEXTURE_COORDINATES needs 1 to 3 dimensions");
        type = upper(parser_.expectToken("a data type"));
      } else if (keyword == "SCALARS") {
        type = upper(parser_.expectToken("a data type"));
        // An optional component count may follow on the same line.
        std::string next = parser_.peekToken();
        if (!next.empty() && std::all_of(next.begin(), next.end(), ::isdigit) && upper(next) != "LOOKUP_TABLE") {
          components = int(parser_.expectCount("the component count"));
          if (components < 1 || components > 4) parser_.fail("SCALARS needs 1 to 4 components");
        }
        if (upper(parser_.peekToken()) == "LOOKUP_TABLE") {
          parser_.token();
          parser_.expectToken("the lookup table name");
        }
      } else if (keyword == "VECTORS" || keyword == "NORMALS") {
        components = 3;
        type = upper(parser_.expectToken("a data type"));
      } else if (keyword == "TENSORS" || keyword == "TENSORS6") {
        components = keyword == "TENSORS" ? 9 : 6;
        type = upper(parser_.expectToken("a data type"));
      } else if (keyword == "GLOBAL_IDS" || keyword == "PEDIGREE_IDS") {
        type = upper(parser_.expectToken("a data type"));
      } else {
        parser_.fail(concat("unknown keyword '", keyword, "'"));
      }
      readField(FieldArray{name, components, {}}, parser_.product(tuples, uint64_t(components), keyword.c_str()),
                type, keyword.c_str(), "", true, pointData);
    }
  }

  const std::string& file_;
  LegacyParser parser_;
  MeshAssembler assembler_;
  const ReadOptions& options_;
  std::vector<std::string> warnings_;  // fields passed over (readField)
  bool havePoints_ = false;
};

}  // namespace

LoadedMesh readVtkLegacy(const std::string& path, const ReadOptions& options) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  return LegacyReader(path, bytes, options).read();
}

}  // namespace cellproj
