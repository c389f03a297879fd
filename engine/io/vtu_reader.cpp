// VTK XML UnstructuredGrid reader (.vtu).
//
// The XML part is parsed by pugixml. Appended data may be raw binary, which
// is not XML, so when the file has an <AppendedData> element the buffer is
// cut there: pugixml parses the part before it, with the AppendedData
// element closed on the spot, and the bytes after its '_' marker are read
// here, every read bounds-checked.
//
// Binary layout of one DataArray (VTK's vtkXMLWriter); every header word is
// of header_type (UInt32 or UInt64) and, like the data, in byte_order:
//   uncompressed:           [byte count] [bytes]
//   vtkZLibDataCompressor:  [nblocks] [blocksize] [lastblocksize]
//                           [compressed size of each block] [zlib streams]
// lastblocksize 0 means the last block is full. Inline binary is base64 text
// inside the element; appended data starts `offset` after the '_' (bytes
// when raw, characters when base64). VTK encodes a compressed array's header
// and its blocks as two base64 streams (the header padded with '='), an
// uncompressed array as one; the decoder accepts padding mid-text, so both
// read as one byte sequence.
//
// Every count the file states is checked against the bytes that could hold
// it before anything is allocated from it (readers.h).
#include <pugixml.hpp>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <type_traits>

#include "engine/core/error.h"
#include "engine/io/bytes.h"
#include "engine/io/readers.h"

namespace cellproj {
namespace {

// Deflate cannot expand data by more than about 1032:1 (zlib's technical
// notes); a block claiming more is corrupt, and rejecting it keeps a forged
// header from making us allocate. The slack covers tiny streams, whose
// fixed overhead dominates.
constexpr uint64_t kMaxZlibExpansion = 1032;
constexpr uint64_t kZlibSlack = 64;

// vtkDataSetAttributes::HIDDENCELL: ParaView does not render such cells.
constexpr int64_t kHiddenCellBit = 32;

enum class Scalar : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

struct ScalarInfo {
  Scalar scalar;
  const char* name;
  unsigned size;  // bytes
  bool integer;
  bool isSigned;
};

constexpr ScalarInfo kScalars[] = {
    {Scalar::Int8, "Int8", 1, true, true},         {Scalar::UInt8, "UInt8", 1, true, false},
    {Scalar::Int16, "Int16", 2, true, true},       {Scalar::UInt16, "UInt16", 2, true, false},
    {Scalar::Int32, "Int32", 4, true, true},       {Scalar::UInt32, "UInt32", 4, true, false},
    {Scalar::Int64, "Int64", 8, true, true},       {Scalar::UInt64, "UInt64", 8, true, false},
    {Scalar::Float32, "Float32", 4, false, true},  {Scalar::Float64, "Float64", 8, false, true},
};

const ScalarInfo& scalarInfo(Scalar scalar) { return kScalars[size_t(scalar)]; }

// VTK's type names, and the older C-style names its reader still accepts.
std::optional<ScalarInfo> scalarFromName(std::string_view name) {
  for (const ScalarInfo& info : kScalars)
    if (name == info.name) return info;
  static const std::pair<std::string_view, Scalar> kLegacy[] = {
      {"Char", Scalar::Int8},   {"UnsignedChar", Scalar::UInt8}, {"Short", Scalar::Int16},
      {"UnsignedShort", Scalar::UInt16}, {"Int", Scalar::Int32}, {"UnsignedInt", Scalar::UInt32},
      {"Float", Scalar::Float32}, {"Double", Scalar::Float64},
  };
  for (auto& [legacyName, scalar] : kLegacy)
    if (name == legacyName) return scalarInfo(scalar);
  return std::nullopt;
}

std::string_view trim(std::string_view text) {
  const char* space = " \t\r\n";
  const size_t first = text.find_first_not_of(space);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

std::string describeChar(char c) {
  if (c > ' ' && c < 127) return concat("'", c, "'");
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", unsigned(uint8_t(c)));
  return hex;
}

uint64_t decodeUnsigned(const uint8_t* raw, unsigned size, bool bigEndian) {
  uint64_t value = 0;
  for (unsigned k = 0; k < size; ++k) {
    const unsigned byteIndex = bigEndian ? k : size - 1 - k;
    value = (value << 8) | raw[byteIndex];
  }
  return value;
}

bool mulOverflows(uint64_t a, uint64_t b, uint64_t* product) { return __builtin_mul_overflow(a, b, product); }
bool addOverflows(uint64_t a, uint64_t b, uint64_t* sum) { return __builtin_add_overflow(a, b, sum); }

// Values of one DataArray in native byte order, `count` of `type`.
struct Values {
  ScalarInfo type;
  uint64_t count = 0;
  std::vector<uint8_t> bytes;
};

template <typename Visit>
void forEachValue(const Values& values, Visit&& visit) {
  auto run = [&](auto zero) {
    using T = decltype(zero);
    const uint8_t* data = values.bytes.data();
    for (uint64_t valueIndex = 0; valueIndex < values.count; ++valueIndex) {
      T value;
      std::memcpy(&value, data + valueIndex * sizeof(T), sizeof(T));
      visit(value);
    }
  };
  switch (values.type.scalar) {
    case Scalar::Int8: run(int8_t{}); break;
    case Scalar::UInt8: run(uint8_t{}); break;
    case Scalar::Int16: run(int16_t{}); break;
    case Scalar::UInt16: run(uint16_t{}); break;
    case Scalar::Int32: run(int32_t{}); break;
    case Scalar::UInt32: run(uint32_t{}); break;
    case Scalar::Int64: run(int64_t{}); break;
    case Scalar::UInt64: run(uint64_t{}); break;
    case Scalar::Float32: run(float{}); break;
    case Scalar::Float64: run(double{}); break;
  }
}

std::vector<double> toDoubles(const Values& values) {
  std::vector<double> out;
  out.reserve(values.count);
  forEachValue(values, [&](auto value) { out.push_back(double(value)); });
  return out;
}

// What the element counts say an array must hold; `values` is unset when
// they do not fix it (connectivity).
struct Expectation {
  std::optional<uint64_t> values;
  std::string reason;  // "NumberOfPoints=12 x 3 components"
};

// The bytes of one binary DataArray, in order: straight from the file (raw
// appended data) or decoded from base64 text. Reads text[begin, end);
// text[k] lies at file offset fileBase + k, for messages.
class PayloadReader {
 public:
  PayloadReader(const std::string& file, const char* text, size_t begin, size_t end, size_t fileBase, bool base64)
      : file_(file), text_(text), size_(end), position_(begin), fileBase_(fileBase), base64_(base64) {}

  size_t fileOffset() const { return fileBase_ + position_; }
  bool base64() const { return base64_; }

  // An upper bound on the bytes still readable: what a stated size is
  // checked against before anything is allocated from it.
  uint64_t maxRemaining() const {
    const uint64_t left = size_ - position_;
    if (!base64_) return left;
    return (left + 3) / 4 * 3 + (pendingCount_ - pendingUsed_);
  }

  void read(uint8_t* out, uint64_t count, const std::string& what) {
    if (count == 0) return;  // `out` may be the null data() of an empty vector
    if (!base64_) {
      if (count > size_ - position_)
        throw InputError(file_, atByte(fileOffset()), concat("file ends early: ", what, " needs ", count,
                                                             " bytes, ", size_ - position_, " left"));
      std::memcpy(out, text_ + position_, size_t(count));
      position_ += size_t(count);
      return;
    }
    for (uint64_t produced = 0; produced < count;) {
      if (pendingUsed_ == pendingCount_) decodeQuantum(what, count - produced);
      const uint64_t take = std::min<uint64_t>(count - produced, pendingCount_ - pendingUsed_);
      std::memcpy(out + produced, pending_ + pendingUsed_, size_t(take));
      pendingUsed_ += unsigned(take);
      produced += take;
    }
  }

 private:
  static int sextet(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  }

  // One group of 4 characters (whitespace between them ignored) into 1 to 3
  // bytes; '=' padding may end a group anywhere, not only at the end.
  void decodeQuantum(const std::string& what, uint64_t stillNeeded) {
    uint32_t bits = 0;
    int got = 0, padding = 0;
    size_t groupStart = position_;
    while (got < 4) {
      if (position_ == size_) {
        if (got == 0)
          throw InputError(file_, atByte(fileOffset()),
                           concat("file ends early: ", what, " needs ", stillNeeded, " more bytes of base64 data"));
        throw InputError(file_, atByte(fileBase_ + groupStart), "base64 text ends inside a 4-character group");
      }
      const char c = text_[position_];
      if (isSpace(c)) {
        ++position_;
        continue;
      }
      if (got == 0) groupStart = position_;
      if (c == '=') {
        if (got < 2) throw InputError(file_, atByte(fileOffset()), "misplaced '=' in base64 data");
        ++padding;
        bits <<= 6;
      } else {
        const int value = sextet(c);
        if (value < 0)
          throw InputError(file_, atByte(fileOffset()), concat("invalid base64 character ", describeChar(c)));
        if (padding > 0) throw InputError(file_, atByte(fileOffset()), "base64 data continues after '=' in a group");
        bits = (bits << 6) | uint32_t(value);
      }
      ++got;
      ++position_;
    }
    pending_[0] = uint8_t(bits >> 16);
    pending_[1] = uint8_t(bits >> 8);
    pending_[2] = uint8_t(bits);
    pendingCount_ = unsigned(3 - padding);
    pendingUsed_ = 0;
  }

  const std::string& file_;
  const char* text_;
  size_t size_;  // end of the readable text
  size_t position_;
  size_t fileBase_;
  bool base64_;
  uint8_t pending_[3] = {};
  unsigned pendingCount_ = 0, pendingUsed_ = 0;
};

// One <DataArray> element's attributes.
struct ArrayRef {
  pugi::xml_node node;
  std::string name;
  std::string description;  // "DataArray 'uvw' (Piece 0 PointData)"
  std::optional<ScalarInfo> type;
  std::string typeName;
  uint64_t components = 1;
  uint64_t line = 0;
};

class VtuParser {
 public:
  VtuParser(const std::string& path, const std::vector<uint8_t>& bytes, const ReadOptions& options)
      : path_(path), bytes_(bytes), options_(options) {}

  LoadedMesh read();

 private:
  struct NamedField {
    FieldArray field;
    uint64_t line;
  };
  struct Piece {
    uint64_t pointCount = 0, cellCount = 0;
    uint64_t line = 0, pointsLine = 0;
    std::vector<double> coordinates;  // 3 per point
    std::vector<int64_t> connectivity, offsets, types;
    std::vector<uint8_t> hidden;  // per cell, empty when the piece has no vtkGhostType
    std::vector<NamedField> pointFields, cellFields;
  };

  void parseXml();
  uint64_t lineAt(ptrdiff_t offset) const;
  uint64_t lineOf(pugi::xml_node node) const { return lineAt(node.offset_debug()); }
  [[noreturn]] void failAt(pugi::xml_node node, const std::string& problem) const {
    throw InputError(path_, atLine(lineOf(node)), problem);
  }
  uint64_t countAttribute(pugi::xml_node node, const char* name, std::optional<uint64_t> fallback) const;
  ArrayRef arrayRef(pugi::xml_node node, const std::string& where) const;
  Values readValues(const ArrayRef& array, const Expectation& expected) const;
  Values parseAscii(const ArrayRef& array, const Expectation& expected) const;
  std::vector<uint8_t> readPayload(PayloadReader& in, const ArrayRef& array, const Expectation& expected) const;
  void checkCount(const ArrayRef& array, uint64_t values, const Expectation& expected, const std::string& place) const;
  std::vector<int64_t> readIntegers(const ArrayRef& array, const Expectation& expected) const;
  Piece readPiece(pugi::xml_node pieceNode, size_t pieceIndex) const;
  void readFields(pugi::xml_node section, const std::string& where, uint64_t tupleCount, const char* countName,
                  std::vector<NamedField>* fields, std::vector<uint8_t>* hidden) const;
  void checkOffsets(const Piece& piece, const ArrayRef& offsetsArray) const;

  const std::string& path_;
  const std::vector<uint8_t>& bytes_;
  const ReadOptions& options_;
  // Arrays passed over (readFields), for LoadedMesh::warnings.
  mutable std::vector<std::string> warnings_;
  pugi::xml_document document_;
  std::vector<size_t> newlines_;  // file offsets of '\n' in the XML part
  bool bigEndian_ = false;
  unsigned headerBytes_ = 4;
  bool zlib_ = false;
  bool haveAppended_ = false;
  bool appendedBase64_ = false;
  size_t appendedBegin_ = 0, appendedEnd_ = 0;  // [first byte after '_', end of the appended data)
};

uint64_t VtuParser::lineAt(ptrdiff_t offset) const {
  if (offset < 0) return 0;
  return uint64_t(std::upper_bound(newlines_.begin(), newlines_.end(), size_t(offset)) - newlines_.begin()) + 1;
}

void VtuParser::parseXml() {
  static constexpr std::string_view kAppendedTag = "<AppendedData";
  const char* begin = reinterpret_cast<const char*>(bytes_.data());
  const std::string_view file(begin, bytes_.size());
  const size_t appendedAt = file.find(kAppendedTag);
  size_t xmlEnd = file.size();
  std::string xmlText;
  if (appendedAt != std::string_view::npos) {
    const size_t tagClose = file.find('>', appendedAt);
    if (tagClose == std::string_view::npos)
      throw InputError(path_, atByte(appendedAt), "the <AppendedData> tag is not closed");
    const bool selfClosed = file[tagClose - 1] == '/';
    xmlEnd = selfClosed ? tagClose - 1 : tagClose;
    // The part before the appended data, the AppendedData element closed
    // empty and VTKFile closed after it (its only parent in VTK's layout).
    xmlText.assign(file.substr(0, xmlEnd));
    xmlText += "/></VTKFile>";
    if (!selfClosed) {
      size_t marker = tagClose + 1;
      while (marker < file.size() && isSpace(file[marker])) ++marker;
      if (marker == file.size() || file[marker] != '_')
        throw InputError(path_, atByte(marker), "expected '_' where the appended data starts");
      haveAppended_ = true;
      appendedBegin_ = marker + 1;
    }
  }
  for (size_t offset = 0; offset < xmlEnd; ++offset)
    if (file[offset] == '\n') newlines_.push_back(offset);

  // No end-of-line normalisation, so pugixml's offsets are file offsets.
  const unsigned options = pugi::parse_default & ~pugi::parse_eol;
  const pugi::xml_parse_result result =
      xmlText.empty() ? document_.load_buffer(begin, file.size(), options, pugi::encoding_utf8)
                      : document_.load_buffer(xmlText.data(), xmlText.size(), options, pugi::encoding_utf8);
  if (!result) {
    const std::string place = size_t(result.offset) < xmlEnd ? atLine(lineAt(result.offset)) : atByte(appendedAt);
    throw InputError(path_, place,
                     concat("not well-formed XML (", result.description(), "); the file may be truncated"));
  }

  const pugi::xml_node root = document_.child("VTKFile");
  if (!root) throw InputError(path_, "", "no <VTKFile> element");
  const std::string_view type = root.attribute("type").as_string();
  if (type != "UnstructuredGrid")
    failAt(root, concat("VTKFile type '", type, "' is not supported (only UnstructuredGrid)"));
  const std::string_view byteOrder = root.attribute("byte_order").as_string("LittleEndian");
  if (byteOrder == "BigEndian")
    bigEndian_ = true;
  else if (byteOrder != "LittleEndian")
    failAt(root, concat("unknown byte_order '", byteOrder, "'"));
  const std::string_view headerType = root.attribute("header_type").as_string("UInt32");
  if (headerType == "UInt64")
    headerBytes_ = 8;
  else if (headerType != "UInt32")
    failAt(root, concat("unknown header_type '", headerType, "' (UInt32 or UInt64)"));
  const std::string_view compressor = root.attribute("compressor").as_string();
  if (compressor == "vtkZLibDataCompressor")
    zlib_ = true;
  else if (!compressor.empty())
    failAt(root, concat("compressor '", compressor, "' is not supported (only vtkZLibDataCompressor)"));

  if (haveAppended_) {
    const pugi::xml_node appended = root.child("AppendedData");
    if (!appended) throw InputError(path_, atByte(appendedAt), "<AppendedData> is not a child of <VTKFile>");
    const std::string_view encoding = appended.attribute("encoding").as_string("raw");
    if (encoding == "base64") {
      appendedBase64_ = true;
      // Base64 text ends where </AppendedData> begins.
      appendedEnd_ = std::min(file.find('<', appendedBegin_), file.size());
    } else if (encoding == "raw") {
      appendedEnd_ = file.size();
    } else {
      throw InputError(path_, atLine(lineAt(ptrdiff_t(appendedAt))),
                       concat("unknown AppendedData encoding '", encoding, "' (raw or base64)"));
    }
  }
}

uint64_t VtuParser::countAttribute(pugi::xml_node node, const char* name, std::optional<uint64_t> fallback) const {
  const pugi::xml_attribute attribute = node.attribute(name);
  if (!attribute) {
    if (fallback) return *fallback;
    failAt(node, concat("<", node.name(), "> has no ", name, " attribute"));
  }
  const std::string_view text = trim(attribute.value());
  uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size())
    failAt(node, concat(name, "=\"", attribute.value(), "\" is not a non-negative integer"));
  return value;
}

ArrayRef VtuParser::arrayRef(pugi::xml_node node, const std::string& where) const {
  ArrayRef array;
  array.node = node;
  array.line = lineOf(node);
  array.name = node.attribute("Name").as_string();
  array.description = concat("DataArray '", array.name, "' (", where, ")");
  array.typeName = node.attribute("type").as_string();
  if (array.typeName.empty()) failAt(node, concat(array.description, " has no type attribute"));
  array.type = scalarFromName(array.typeName);
  array.components = countAttribute(node, "NumberOfComponents", 1);
  // A bound far above any real field, so that the component count stays an int.
  if (array.components == 0 || array.components > (1u << 20))
    failAt(node, concat(array.description, " has NumberOfComponents=", array.components));
  return array;
}

void VtuParser::checkCount(const ArrayRef& array, uint64_t values, const Expectation& expected,
                           const std::string& place) const {
  if (expected.values && values != *expected.values)
    throw InputError(path_, place, concat(array.description, " holds ", values, " values, but ", expected.reason,
                                          " needs ", *expected.values));
}

Values VtuParser::readValues(const ArrayRef& array, const Expectation& expected) const {
  if (!array.type) failAt(array.node, concat(array.description, " has unknown type '", array.typeName, "'"));
  const std::string_view format = array.node.attribute("format").as_string();
  if (format == "ascii") return parseAscii(array, expected);

  std::optional<PayloadReader> in;
  if (format == "binary") {
    pugi::xml_node text = array.node.first_child();
    while (text && text.type() != pugi::node_pcdata && text.type() != pugi::node_cdata) text = text.next_sibling();
    const char* chars = text ? text.value() : "";
    const size_t fileBase = text ? size_t(std::max<ptrdiff_t>(text.offset_debug(), 0)) : 0;
    in.emplace(path_, chars, 0, std::strlen(chars), fileBase, true);
  } else if (format == "appended") {
    if (!haveAppended_) failAt(array.node, concat(array.description, " is appended, but the file has no appended data"));
    const uint64_t offset = countAttribute(array.node, "offset", std::nullopt);
    if (offset > appendedEnd_ - appendedBegin_)
      failAt(array.node, concat(array.description, " offset ", offset, " is past the end of the appended data (",
                                appendedEnd_ - appendedBegin_, appendedBase64_ ? " characters)" : " bytes)"));
    in.emplace(path_, reinterpret_cast<const char*>(bytes_.data()), appendedBegin_ + size_t(offset), appendedEnd_, 0,
               appendedBase64_);
  } else {
    failAt(array.node, concat(array.description, " has format '", format, "' (ascii, binary or appended)"));
  }

  Values values;
  values.type = *array.type;
  values.bytes = readPayload(*in, array, expected);
  values.count = values.bytes.size() / values.type.size;
  const unsigned size = values.type.size;
  if (bigEndian_ != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__) && size > 1)
    for (size_t at = 0; at < values.bytes.size(); at += size) std::reverse(&values.bytes[at], &values.bytes[at] + size);
  return values;
}

std::vector<uint8_t> VtuParser::readPayload(PayloadReader& in, const ArrayRef& array,
                                            const Expectation& expected) const {
  const unsigned valueSize = array.type->size;
  const size_t headerAt = in.fileOffset();
  auto readWord = [&](const char* what) {
    uint8_t raw[8];
    in.read(raw, headerBytes_, concat(array.description, " ", what));
    return decodeUnsigned(raw, headerBytes_, bigEndian_);
  };
  // Sizes are checked in values first, so that a mismatch with the element
  // counts reads as such rather than as a short file.
  auto checkSize = [&](uint64_t byteCount) {
    if (byteCount % valueSize != 0)
      throw InputError(path_, atByte(headerAt), concat(array.description, " header states ", byteCount,
                                                       " bytes, not a whole number of ", valueSize, "-byte ",
                                                       array.type->name, " values"));
    checkCount(array, byteCount / valueSize, expected, atByte(headerAt));
  };

  if (!zlib_) {
    const uint64_t byteCount = readWord("byte count");
    checkSize(byteCount);
    if (byteCount > in.maxRemaining())
      throw InputError(path_, atByte(in.fileOffset()), concat("file ends early: ", array.description, " needs ",
                                                              byteCount, " bytes, at most ", in.maxRemaining(),
                                                              " left"));
    std::vector<uint8_t> out(static_cast<size_t>(byteCount));
    in.read(out.data(), byteCount, array.description);
    return out;
  }

  const uint64_t blockCount = readWord("compression header");
  const uint64_t blockSize = readWord("compression header");
  const uint64_t lastBlockSize = readWord("compression header");
  if (blockCount > in.maxRemaining() / headerBytes_)
    throw InputError(path_, atByte(headerAt), concat(array.description, " compression header claims ", blockCount,
                                                     " blocks, more than the file can hold"));
  std::vector<uint64_t> compressedSizes(static_cast<size_t>(blockCount));
  for (uint64_t& compressedSize : compressedSizes) compressedSize = readWord("compression header");
  if (blockCount > 0 && blockSize == 0)
    throw InputError(path_, atByte(headerAt), concat(array.description, " compression header has block size 0"));
  if (lastBlockSize > blockSize)
    throw InputError(path_, atByte(headerAt), concat(array.description, " compression header: last block size ",
                                                     lastBlockSize, " exceeds the block size ", blockSize));
  auto blockBytes = [&](uint64_t blockIndex) {
    return blockIndex + 1 == blockCount && lastBlockSize != 0 ? lastBlockSize : blockSize;
  };
  uint64_t totalBytes = 0, compressedTotal = 0;
  if (blockCount > 0 &&
      (mulOverflows(blockCount - 1, blockSize, &totalBytes) || addOverflows(totalBytes, blockBytes(blockCount - 1), &totalBytes)))
    throw InputError(path_, atByte(headerAt), concat(array.description, " compression header states more than 2^64 bytes"));
  checkSize(totalBytes);
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    const uint64_t compressedSize = compressedSizes[blockIndex];
    if (compressedSize == 0 && blockBytes(blockIndex) > 0)
      throw InputError(path_, atByte(headerAt),
                       concat(array.description, " block ", blockIndex, " has compressed size 0"));
    uint64_t bound = 0;
    if (!mulOverflows(compressedSize, kMaxZlibExpansion, &bound) && blockBytes(blockIndex) > bound + kZlibSlack)
      throw InputError(path_, atByte(headerAt),
                       concat(array.description, " block ", blockIndex, " claims ", blockBytes(blockIndex),
                              " bytes from ", compressedSize, " compressed bytes, more than zlib can expand"));
    if (addOverflows(compressedTotal, compressedSize, &compressedTotal) || compressedTotal > in.maxRemaining())
      throw InputError(path_, atByte(in.fileOffset()),
                       concat("file ends early: ", array.description, " compressed blocks need more than the ",
                              in.maxRemaining(), " bytes left"));
  }

  const size_t dataAt = in.fileOffset();
  std::vector<uint8_t> compressed(static_cast<size_t>(compressedTotal));
  in.read(compressed.data(), compressedTotal, concat(array.description, " compressed data"));
  std::vector<uint8_t> out(static_cast<size_t>(totalBytes));
  uint64_t readAt = 0, writeAt = 0;
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    const uint64_t compressedSize = compressedSizes[blockIndex];
    const uint64_t expectedBytes = blockBytes(blockIndex);
    // Raw data gives the block's exact offset; base64 only where its text starts.
    const size_t place = in.base64() ? dataAt : dataAt + size_t(readAt);
    uLongf produced = uLongf(expectedBytes);
    const int status = uncompress(out.data() + writeAt, &produced, compressed.data() + readAt, uLong(compressedSize));
    if (status == Z_BUF_ERROR)
      throw InputError(path_, atByte(place), concat(array.description, " block ", blockIndex,
                                                    " decompresses to more than the ", expectedBytes,
                                                    " bytes the header states"));
    if (status == Z_MEM_ERROR) throw std::bad_alloc();
    if (status != Z_OK)
      throw InputError(path_, atByte(place),
                       concat(array.description, " block ", blockIndex, " is not valid zlib data (", zError(status), ")"));
    if (produced != expectedBytes)
      throw InputError(path_, atByte(place), concat(array.description, " block ", blockIndex, " decompresses to ",
                                                    uint64_t(produced), " bytes, but the header states ",
                                                    expectedBytes));
    readAt += compressedSize;
    writeAt += expectedBytes;
  }
  return out;
}

Values VtuParser::parseAscii(const ArrayRef& array, const Expectation& expected) const {
  pugi::xml_node textNode = array.node.first_child();
  while (textNode && textNode.type() != pugi::node_pcdata && textNode.type() != pugi::node_cdata)
    textNode = textNode.next_sibling();
  const std::string_view text = textNode ? textNode.value() : "";
  const ptrdiff_t fileBase = textNode ? textNode.offset_debug() : array.node.offset_debug();

  Values values;
  values.type = *array.type;
  const ScalarInfo& type = values.type;
  auto store = [&](auto value) {
    uint8_t raw[sizeof(value)];
    std::memcpy(raw, &value, sizeof(value));
    values.bytes.insert(values.bytes.end(), raw, raw + sizeof(value));
  };
  size_t at = 0;
  while (true) {
    while (at < text.size() && isSpace(text[at])) ++at;
    if (at == text.size()) break;
    const size_t tokenStart = at;
    while (at < text.size() && !isSpace(text[at])) ++at;
    const char* first = text.data() + tokenStart;
    const char* last = text.data() + at;
    auto bad = [&](const char* what) {
      throw InputError(path_, atLine(lineAt(fileBase + ptrdiff_t(tokenStart))),
                       concat(array.description, ": '", std::string_view(first, size_t(last - first)), "' is not ",
                              what));
    };
    if (*first == '+') ++first;
    if (type.integer && type.isSigned) {
      int64_t value = 0;
      const auto [end, error] = std::from_chars(first, last, value);
      if (error != std::errc() || end != last) bad(concat("an ", type.name, " value").c_str());
      const int64_t limit = type.size == 8 ? std::numeric_limits<int64_t>::max() : (int64_t(1) << (8 * type.size - 1)) - 1;
      if (value > limit || value < -limit - 1) bad(concat("in the range of ", type.name).c_str());
      switch (type.size) {
        case 1: store(int8_t(value)); break;
        case 2: store(int16_t(value)); break;
        case 4: store(int32_t(value)); break;
        default: store(value); break;
      }
    } else if (type.integer) {
      uint64_t value = 0;
      const auto [end, error] = std::from_chars(first, last, value);
      if (error != std::errc() || end != last) bad(concat("a ", type.name, " value").c_str());
      if (type.size < 8 && value >= (uint64_t(1) << (8 * type.size))) bad(concat("in the range of ", type.name).c_str());
      switch (type.size) {
        case 1: store(uint8_t(value)); break;
        case 2: store(uint16_t(value)); break;
        case 4: store(uint32_t(value)); break;
        default: store(value); break;
      }
    } else {
      double value = 0;
      const auto [end, error] = std::from_chars(first, last, value);
      // Out-of-range magnitudes become infinities, as a C parser would make them.
      if (error == std::errc::result_out_of_range)
        value = *first == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      else if (error != std::errc() || end != last)
        bad("a number");
      if (type.size == 4)
        store(float(value));
      else
        store(value);
    }
    ++values.count;
  }
  checkCount(array, values.count, expected, atLine(array.line));
  return values;
}

std::vector<int64_t> VtuParser::readIntegers(const ArrayRef& array, const Expectation& expected) const {
  const Values values = readValues(array, expected);
  if (!values.type.integer)
    failAt(array.node, concat(array.description, " must have an integer type, not ", values.type.name));
  std::vector<int64_t> out;
  out.reserve(values.count);
  forEachValue(values, [&](auto value) {
    if constexpr (std::is_same_v<decltype(value), uint64_t>)
      if (value > uint64_t(std::numeric_limits<int64_t>::max()))
        failAt(array.node, concat(array.description, " holds ", value, ", too large for an id"));
    out.push_back(int64_t(value));
  });
  return out;
}

void VtuParser::readFields(pugi::xml_node section, const std::string& where, uint64_t tupleCount,
                           const char* countName, std::vector<NamedField>* fields,
                           std::vector<uint8_t>* hidden) const {
  for (pugi::xml_node node : section.children("DataArray")) {
    const ArrayRef array = arrayRef(node, where);
    // Text and bit arrays carry nothing a volume renderer can draw.
    if (array.typeName == "String" || array.typeName == "Bit") continue;
    uint64_t expectedValues = 0;
    if (mulOverflows(tupleCount, array.components, &expectedValues))
      failAt(node, concat(array.description, ": ", countName, "=", tupleCount, " x ", array.components,
                          " components overflows"));
    const Expectation expected{expectedValues, concat(countName, "=", tupleCount, " x ", array.components,
                                                      " components")};
    if (array.name == "vtkGhostType") {
      // Ghost flags decide which cells are drawn; they are not a field.
      if (!hidden) continue;
      if (array.components != 1) failAt(node, concat(array.description, " must have 1 component"));
      const std::vector<int64_t> flags = readIntegers(array, expected);
      hidden->resize(flags.size());
      for (size_t cellIndex = 0; cellIndex < flags.size(); ++cellIndex)
        (*hidden)[cellIndex] = (flags[cellIndex] & kHiddenCellBit) != 0;
      continue;
    }
    const std::string name = array.name.empty() ? concat(where, " array ", fields->size()) : array.name;
    // Each array is found by its own element or offset, so one that does not
    // parse can be passed over; the scene's field cannot (ReadOptions).
    try {
      const Values values = readValues(array, expected);
      fields->push_back({FieldArray{name, int(array.components), toDoubles(values)}, array.line});
    } catch (const InputError& error) {
      if (options_.mustRead(name)) throw;
      warnings_.push_back(concat(error.place(), ": array '", name, "' skipped (", error.problem(), ")"));
    }
  }
}

void VtuParser::checkOffsets(const Piece& piece, const ArrayRef& offsetsArray) const {
  int64_t previous = 0;
  for (size_t cellIndex = 0; cellIndex < piece.offsets.size(); ++cellIndex) {
    const int64_t offset = piece.offsets[cellIndex];
    if (offset < previous)
      failAt(offsetsArray.node, concat(offsetsArray.description, " decrease at cell ", cellIndex, " (", offset,
                                       " after ", previous, ")"));
    if (uint64_t(offset) > piece.connectivity.size())
      failAt(offsetsArray.node, concat(offsetsArray.description, ": offset ", offset, " of cell ", cellIndex,
                                       " is past the end of connectivity (", piece.connectivity.size(), " ids)"));
    previous = offset;
  }
}

VtuParser::Piece VtuParser::readPiece(pugi::xml_node pieceNode, size_t pieceIndex) const {
  Piece piece;
  piece.line = lineOf(pieceNode);
  piece.pointCount = countAttribute(pieceNode, "NumberOfPoints", std::nullopt);
  piece.cellCount = countAttribute(pieceNode, "NumberOfCells", std::nullopt);
  const std::string where = concat("Piece ", pieceIndex);

  const pugi::xml_node pointsArray = pieceNode.child("Points").child("DataArray");
  if (!pointsArray) {
    if (piece.pointCount > 0)
      failAt(pieceNode, concat(where, " has NumberOfPoints=", piece.pointCount, " but no <Points> DataArray"));
  } else {
    const ArrayRef array = arrayRef(pointsArray, where + " Points");
    if (array.components != 3)
      failAt(pointsArray, concat(array.description, " has NumberOfComponents=", array.components, " (expected 3)"));
    uint64_t expectedValues = 0;
    if (mulOverflows(piece.pointCount, 3, &expectedValues))
      failAt(pieceNode, concat("NumberOfPoints=", piece.pointCount, " is too large"));
    piece.coordinates = toDoubles(readValues(array, {expectedValues, concat("NumberOfPoints=", piece.pointCount,
                                                                            " x 3 components")}));
    piece.pointsLine = array.line;
  }

  const pugi::xml_node cells = pieceNode.child("Cells");
  std::optional<ArrayRef> connectivity, offsets, types;
  for (pugi::xml_node node : cells.children("DataArray")) {
    const std::string_view name = node.attribute("Name").as_string();
    // faces/faceoffsets describe VTK_POLYHEDRON cells, which are skipped.
    if (name == "connectivity")
      connectivity = arrayRef(node, where + " Cells");
    else if (name == "offsets")
      offsets = arrayRef(node, where + " Cells");
    else if (name == "types")
      types = arrayRef(node, where + " Cells");
  }
  if (piece.cellCount > 0) {
    const std::pair<const std::optional<ArrayRef>*, const char*> required[] = {
        {&connectivity, "connectivity"}, {&offsets, "offsets"}, {&types, "types"}};
    for (auto [array, name] : required)
      if (!*array)
        failAt(cells ? cells : pieceNode, concat(where, " has NumberOfCells=", piece.cellCount, " but no '", name,
                                                 "' DataArray in <Cells>"));
  }
  const Expectation perCell{piece.cellCount, concat("NumberOfCells=", piece.cellCount)};
  if (connectivity) piece.connectivity = readIntegers(*connectivity, {});
  if (offsets) piece.offsets = readIntegers(*offsets, perCell);
  if (types) piece.types = readIntegers(*types, perCell);
  if (offsets) checkOffsets(piece, *offsets);

  readFields(pieceNode.child("PointData"), where + " PointData", piece.pointCount, "NumberOfPoints",
             &piece.pointFields, nullptr);
  readFields(pieceNode.child("CellData"), where + " CellData", piece.cellCount, "NumberOfCells", &piece.cellFields,
             &piece.hidden);
  return piece;
}

// One field for the whole mesh: each piece's array of that name, in piece
// order (the order of the points and cells).
FieldArray mergeField(const std::string& path, const std::vector<std::vector<FieldArray>*>& perPiece,
                      const std::vector<uint64_t>& pieceLines, const FieldArray& first, const char* kind) {
  FieldArray merged{first.name, first.components, {}};
  for (size_t pieceIndex = 0; pieceIndex < perPiece.size(); ++pieceIndex) {
    const FieldArray* match = nullptr;
    for (const FieldArray& field : *perPiece[pieceIndex])
      if (field.name == first.name) match = &field;
    if (!match)
      throw InputError(path, atLine(pieceLines[pieceIndex]),
                       concat("Piece ", pieceIndex, " has no ", kind, " array '", first.name, "' that Piece 0 has"));
    if (match->components != first.components)
      throw InputError(path, atLine(pieceLines[pieceIndex]),
                       concat("Piece ", pieceIndex, " ", kind, " array '", first.name, "' has ", match->components,
                              " components, Piece 0 has ", first.components));
    merged.values.insert(merged.values.end(), match->values.begin(), match->values.end());
  }
  return merged;
}

LoadedMesh VtuParser::read() {
  parseXml();
  const pugi::xml_node grid = document_.child("VTKFile").child("UnstructuredGrid");
  if (!grid) failAt(document_.child("VTKFile"), "no <UnstructuredGrid> element in <VTKFile>");
  std::vector<Piece> pieces;
  for (pugi::xml_node pieceNode : grid.children("Piece")) pieces.push_back(readPiece(pieceNode, pieces.size()));
  if (pieces.empty()) failAt(grid, "<UnstructuredGrid> has no <Piece>");

  uint64_t totalPoints = 0;
  for (const Piece& piece : pieces) totalPoints += piece.pointCount;
  if (totalPoints > std::numeric_limits<uint32_t>::max())
    throw InputError(path_, atLine(pieces[0].line), concat(totalPoints, " points are more than cellproj's 32-bit ids hold"));
  std::vector<Vec3> points;
  points.reserve(size_t(totalPoints));
  for (const Piece& piece : pieces)
    for (size_t pointIndex = 0; pointIndex < piece.pointCount; ++pointIndex)
      points.emplace_back(piece.coordinates[3 * pointIndex], piece.coordinates[3 * pointIndex + 1],
                          piece.coordinates[3 * pointIndex + 2]);

  MeshAssembler assembler(path_);
  assembler.setPoints(std::move(points), Place{"line", pieces[0].pointsLine ? pieces[0].pointsLine : pieces[0].line});
  uint64_t pointBase = 0, fileCellIndex = 0;
  std::vector<int64_t> ids;
  for (size_t pieceIndex = 0; pieceIndex < pieces.size(); ++pieceIndex) {
    const Piece& piece = pieces[pieceIndex];
    for (size_t cellIndex = 0; cellIndex < piece.cellCount; ++cellIndex, ++fileCellIndex) {
      if (!piece.hidden.empty() && piece.hidden[cellIndex]) {
        assembler.skipCell("hidden");
        continue;
      }
      const Place where{"cell", fileCellIndex};
      const int64_t start = cellIndex == 0 ? 0 : piece.offsets[cellIndex - 1];
      const int64_t end = piece.offsets[cellIndex];
      ids.clear();
      // Ids are local to their piece: checked against it here, because
      // past the piece they would silently name another piece's points.
      for (int64_t connectivityIndex = start; connectivityIndex < end; ++connectivityIndex) {
        const int64_t id = piece.connectivity[size_t(connectivityIndex)];
        if (id < 0 || uint64_t(id) >= piece.pointCount)
          throw InputError(path_, where.str(),
                           concat("vertex id ", id, " out of range [0, ", piece.pointCount, ")",
                                  pieces.size() > 1 ? concat(" of Piece ", pieceIndex) : std::string()));
        ids.push_back(id + int64_t(pointBase));
      }
      const int64_t type = piece.types[cellIndex];
      if (type < 0 || type > 255) throw InputError(path_, where.str(), concat("unknown cell type ", type));
      assembler.addVtkCell(int(type), ids, where);
    }
    pointBase += piece.pointCount;
  }

  std::vector<uint64_t> pieceLines;
  std::vector<std::vector<FieldArray>> pointFields(pieces.size()), cellFields(pieces.size());
  std::vector<std::vector<FieldArray>*> pointFieldRefs, cellFieldRefs;
  for (size_t pieceIndex = 0; pieceIndex < pieces.size(); ++pieceIndex) {
    pieceLines.push_back(pieces[pieceIndex].line);
    for (NamedField& named : pieces[pieceIndex].pointFields) pointFields[pieceIndex].push_back(std::move(named.field));
    for (NamedField& named : pieces[pieceIndex].cellFields) cellFields[pieceIndex].push_back(std::move(named.field));
    pointFieldRefs.push_back(&pointFields[pieceIndex]);
    cellFieldRefs.push_back(&cellFields[pieceIndex]);
  }
  // A field the pieces disagree on is passed over like one that does not
  // parse, unless it is the scene's.
  auto merged = [&](const std::vector<std::vector<FieldArray>*>& refs, const FieldArray& first, const char* kind,
                    std::optional<FieldArray>* out) {
    try {
      *out = mergeField(path_, refs, pieceLines, first, kind);
    } catch (const InputError& error) {
      if (options_.mustRead(first.name)) throw;
      warnings_.push_back(concat(error.place(), ": array '", first.name, "' skipped (", error.problem(), ")"));
    }
  };
  std::optional<FieldArray> field;
  for (size_t fieldIndex = 0; fieldIndex < pointFields[0].size(); ++fieldIndex) {
    merged(pointFieldRefs, pointFields[0][fieldIndex], "point", &field);
    if (field) assembler.addPointField(std::move(*field), Place{"line", pieces[0].pointFields[fieldIndex].line});
    field.reset();
  }
  for (size_t fieldIndex = 0; fieldIndex < cellFields[0].size(); ++fieldIndex) {
    merged(cellFieldRefs, cellFields[0][fieldIndex], "cell", &field);
    if (field) assembler.addCellField(std::move(*field), Place{"line", pieces[0].cellFields[fieldIndex].line});
    field.reset();
  }

  LoadedMesh loaded;
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.format = "vtu";
  loaded.warnings = std::move(warnings_);
  return loaded;
}

}  // namespace

LoadedMesh readVtu(const std::string& path, const ReadOptions& options) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  VtuParser parser(path, bytes, options);
  return parser.read();
}

}  // namespace cellproj
