// PLOT3D grid (.xyz) and solution (.q) reader: 3-D, whole-array storage
// (all X, then all Y, then all Z of a block, i fastest, then j, then k), as
// NASA's PLOT3D manual describes it and VTK's vtkMultiBlockPLOT3DReader
// accepts it.
//
// Layout detection. PLOT3D files carry no magic number, so the grid file's
// layout is deduced from its content. Every combination of
//   record markers (Fortran unformatted sequential: an int32 byte count
//     before and after each record) present or not,
//   byte order little or big,
//   single grid (no block count) or multi-grid (block count first),
//   float32 or float64,
//   IBLANK (one int32 per point after X, Y, Z) absent or present
// is tried, in that order of preference (markers first because they verify
// themselves; within each, the alternative named first is preferred). An
// attempt fits when its header is sane (block count and every dimension in
// [1, kMaxDim], points within what a Mesh can index), every record marker
// pair agrees and holds exactly what the layout implies, and the data it
// implies lie inside the file. Of the fitting attempts the one leaving the
// fewest trailing bytes wins (an exact fit first), ties going to the order
// above. Trailing bytes are accepted as padding only when they are all
// zero: a non-zero tail more likely means a layout was misread (a float64
// grid read as float32, an IBLANK array taken for padding), and the
// mismatch of sizes alone (12, 16, 24, 28 bytes a point) is what tells
// these layouts apart without markers.
//
// Record layout with markers: [nblocks] (multi-grid only), [all dims], then
// one record per block holding X, Y, Z and IBLANK together (as VTK expects;
// IBLANK in a record of its own is not read). Without markers the same
// fields follow each other directly. IBLANK values must be small integers
// (checkIblank), which keeps a solution file from passing for a grid.
//
// The solution file is read with the grid's byte order, record markers and
// single/multi-grid choice (both files come from one writer; VTK makes the
// same assumption); only its precision is detected, the grid's first. Per
// block it holds dims (in the header, as the grid), then fsmach, alpha, re,
// time, then the arrays rho, rho*u, rho*v, rho*w, e (with markers: one
// record for the four values and one for the five arrays, per block).
//
// When nothing fits, the error reported is the one of the attempt that got
// furthest (most record marker pairs verified, then the latest stage
// reached, then the most plausible dims), so that a truncated or corrupt
// file is named as such rather than as "not PLOT3D".
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <tuple>

#include "engine/core/error.h"
#include "engine/io/bytes.h"
#include "engine/io/readers.h"

namespace cellproj {

namespace {

// Ideal gas as VTK's PLOT3D reader models it: gamma 1.4 and gas constant
// R = 1 (VTK's default), so temperature is in the solution's own
// nondimensional units.
constexpr double kGamma = 1.4;
constexpr double kGasConstant = 1.0;

// Largest accepted block dimension and block count: beyond any real grid,
// small enough that products of three stay far from overflow.
constexpr int64_t kMaxDim = int64_t(1) << 24;
// Largest |IBLANK| accepted: far above any block number, far below the bit
// pattern of any normal float.
constexpr int32_t kMaxIblank = int32_t(1) << 20;
// Mesh connectivity holds uint32 point ids.
constexpr uint64_t kMaxPoints = UINT32_MAX;

struct Layout {
  bool markers = false;
  bool bigEndian = false;
  bool multiGrid = false;
  int realBytes = 4;  // 4: float32, 8: float64
  bool iblank = false;

  uint64_t gridBytesPerPoint() const { return 3 * uint64_t(realBytes) + (iblank ? 4 : 0); }
};

std::string describe(const Layout& layout) {
  return concat(layout.bigEndian ? "big-endian" : "little-endian", ", ",
                layout.markers ? "record markers" : "no record markers", ", ",
                layout.multiGrid ? "multi-grid" : "single grid", ", float", layout.realBytes * 8, ", ",
                layout.iblank ? "IBLANK" : "no IBLANK");
}

struct BlockExtent {
  int64_t dims[3] = {0, 0, 0};
  uint64_t points = 0;
  size_t dimsOffset = 0;  // byte of the block's first dimension word
  size_t dataOffset = 0;  // first byte of the block's X array (grid) or rho array (solution)
};

struct GridStructure {
  Layout layout;
  std::vector<BlockExtent> blocks;
  uint64_t totalPoints = 0;
  size_t dataEnd = 0;  // one past the last byte the layout explains
};

// How far one layout attempt got; compared to pick the most telling error.
struct Progress {
  int verifiedMarkers = 0;  // record marker pairs found equal
  int stage = 0;            // 1: header words read, 2: dims sane, 3: data inside the file, 4: IBLANK read
  int plausibleDims = 0;    // of the block whose dims failed, how many lay in [1, kMaxDim]

  auto key() const { return std::tuple(verifiedMarkers, stage, plausibleDims); }
};

struct Failure {
  std::string place, problem;
};

bool hostIsBigEndian() { return std::endian::native == std::endian::big; }

uint32_t load32(const uint8_t* at, bool bigEndian) {
  uint32_t bits;
  std::memcpy(&bits, at, 4);
  return bigEndian != hostIsBigEndian() ? __builtin_bswap32(bits) : bits;
}

uint64_t load64(const uint8_t* at, bool bigEndian) {
  uint64_t bits;
  std::memcpy(&bits, at, 8);
  return bigEndian != hostIsBigEndian() ? __builtin_bswap64(bits) : bits;
}

// `at` must hold realBytes bytes; the caller has checked the extent.
double realAt(const uint8_t* at, int realBytes, bool bigEndian) {
  if (realBytes == 4) return double(std::bit_cast<float>(load32(at, bigEndian)));
  return std::bit_cast<double>(load64(at, bigEndian));
}

// Record framing of one file under one layout. Without markers a record is
// only its payload, whose extent is checked against the file.
class Records {
 public:
  Records(ByteCursor& cursor, const Layout& layout, int* verifiedMarkers)
      : cursor_(cursor), layout_(layout), verifiedMarkers_(verifiedMarkers) {}

  // Opens a record that must hold exactly payloadBytes; throws InputError
  // unless those bytes (and both markers, which must agree) are in the file.
  void begin(uint64_t payloadBytes, const std::string& what) {
    if (!layout_.markers) {
      cursor_.need(payloadBytes, what.c_str());
      return;
    }
    const size_t start = cursor_.offset();
    const int32_t leading = int32_t(cursor_.read<uint32_t>(layout_.bigEndian, "record marker"));
    if (leading < 0)
      throw InputError(cursor_.file(), atByte(start), concat("negative record length ", leading, " before ", what));
    cursor_.need(uint64_t(leading) + 4, (what + " record").c_str());
    const size_t trailingAt = cursor_.offset() + size_t(leading);
    const int32_t trailing = int32_t(load32(cursor_.here() + leading, layout_.bigEndian));
    if (trailing != leading)
      throw InputError(cursor_.file(), atByte(start),
                       concat("record markers disagree: ", leading, " at byte ", start, ", ", trailing, " at byte ",
                              trailingAt, " (", what, ")"));
    ++*verifiedMarkers_;
    if (uint64_t(leading) != payloadBytes)
      throw InputError(cursor_.file(), atByte(start),
                       concat(what, " record holds ", leading, " bytes, this layout needs ", payloadBytes));
    recordEnd_ = trailingAt;
  }
  void end() {
    if (!layout_.markers) return;
    cursor_.seek(recordEnd_);
    cursor_.skip(4, "record marker");
  }

 private:
  ByteCursor& cursor_;
  const Layout& layout_;
  int* verifiedMarkers_;
  size_t recordEnd_ = 0;
};

bool plausibleDim(int64_t dim) { return dim >= 1 && dim <= kMaxDim; }

// Reads one block's three dimension words at the cursor and checks them.
BlockExtent readDims(ByteCursor& cursor, const Layout& layout, uint64_t blockIndex, Progress& progress) {
  BlockExtent block;
  block.dimsOffset = cursor.offset();
  for (int axis = 0; axis < 3; ++axis)
    block.dims[axis] = int32_t(cursor.read<uint32_t>(layout.bigEndian, "dimensions"));
  progress.stage = std::max(progress.stage, 1);
  const std::string name =
      concat("block ", blockIndex, " dims ", block.dims[0], " x ", block.dims[1], " x ", block.dims[2]);
  int plausible = 0;
  for (int64_t dim : block.dims) plausible += plausibleDim(dim);
  for (int64_t dim : block.dims) {
    const char* problem = dim < 0 ? "a dimension is negative" : dim == 0 ? "a dimension is zero" : nullptr;
    if (problem || dim > kMaxDim) {
      progress.plausibleDims = plausible;
      throw InputError(
          cursor.file(), atByte(block.dimsOffset),
          problem ? concat(name, ": ", problem) : concat(name, ": a dimension exceeds the limit of ", kMaxDim));
    }
  }
  block.points = uint64_t(block.dims[0]) * uint64_t(block.dims[1]) * uint64_t(block.dims[2]);
  if (block.points > kMaxPoints) {
    progress.plausibleDims = plausible;
    throw InputError(cursor.file(), atByte(block.dimsOffset),
                     concat(name, ": ", block.points, " points, more than the ", kMaxPoints, " a mesh can index"));
  }
  return block;
}

// IBLANK values are small integers (0 hole, 1 in use, 2 or a negative block
// number at overset boundaries). Anything beyond kMaxIblank is the bit
// pattern of a float: the layout is wrong (a solution file whose last arrays
// happen to be zero fits "float32 grid with IBLANK" by size alone).
void checkIblank(const ByteCursor& cursor, const Layout& layout, const BlockExtent& block, uint64_t blockIndex,
                 Progress& progress) {
  const uint8_t* fileStart = cursor.here() - cursor.offset();
  const size_t iblankOffset = block.dataOffset + 3 * size_t(block.points) * size_t(layout.realBytes);
  for (size_t pointInBlock = 0; pointInBlock < block.points; ++pointInBlock) {
    const size_t at = iblankOffset + 4 * pointInBlock;
    const int32_t value = int32_t(load32(fileStart + at, layout.bigEndian));
    if (value < -kMaxIblank || value > kMaxIblank) {
      progress.stage = 4;  // the structure fitted; only a value is implausible
      throw InputError(cursor.file(), atByte(at),
                       concat("block ", blockIndex, " point ", pointInBlock, ": IBLANK ", value,
                              " is not a blanking value (|IBLANK| <= ", kMaxIblank, ")"));
    }
  }
}

// The structure of a grid file under `layout` (nothing decoded yet), or
// InputError. Every extent is checked against the file before it is used,
// so no count from the file sizes anything before the bytes are known to be
// there.
GridStructure readGridStructure(ByteCursor& cursor, const Layout& layout, Progress& progress) {
  Records records(cursor, layout, &progress.verifiedMarkers);
  GridStructure grid;
  grid.layout = layout;
  uint64_t blockCount = 1;
  if (layout.multiGrid) {
    records.begin(4, "block count");
    const size_t countAt = cursor.offset();
    const int32_t count = int32_t(cursor.read<uint32_t>(layout.bigEndian, "block count"));
    if (count < 1 || count > kMaxDim)
      throw InputError(cursor.file(), atByte(countAt), concat("block count ", count, " is not in [1, ", kMaxDim, "]"));
    records.end();
    blockCount = uint64_t(count);
  }
  records.begin(12 * blockCount, "dimensions");
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    grid.blocks.push_back(readDims(cursor, layout, blockIndex, progress));
    grid.totalPoints += grid.blocks.back().points;
    if (grid.totalPoints > kMaxPoints)
      throw InputError(cursor.file(), atByte(grid.blocks.back().dimsOffset),
                       concat("the blocks up to block ", blockIndex, " hold ", grid.totalPoints,
                              " points, more than the ", kMaxPoints, " a mesh can index"));
  }
  records.end();
  progress.stage = 2;
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    BlockExtent& block = grid.blocks[size_t(blockIndex)];
    const uint64_t bytes = block.points * layout.gridBytesPerPoint();
    const std::string what =
        concat("block ", blockIndex, " coordinates (", block.dims[0], " x ", block.dims[1], " x ", block.dims[2],
               " points, float", layout.realBytes * 8, layout.iblank ? ", IBLANK" : "", ")");
    records.begin(bytes, what);
    block.dataOffset = cursor.offset();
    cursor.skip(bytes, what.c_str());
    records.end();
    if (layout.iblank) checkIblank(cursor, layout, block, blockIndex, progress);
  }
  progress.stage = 3;
  grid.dataEnd = cursor.offset();
  return grid;
}

bool allZero(const uint8_t* begin, const uint8_t* end) {
  return std::all_of(begin, end, [](uint8_t byte) { return byte == 0; });
}

std::string trailingProblem(size_t trailing, const char* what, const Layout& layout) {
  return concat("the ", trailing, " bytes after the ", what, " (", describe(layout),
                ") are not zero padding: a layout this reader does not know, or a damaged file");
}

std::string firstWords(const std::vector<uint8_t>& bytes, bool bigEndian) {
  std::string words;
  for (size_t at = 0; at + 4 <= bytes.size() && at < 16; at += 4)
    words += concat(words.empty() ? "" : " ", int32_t(load32(bytes.data() + at, bigEndian)));
  return words;
}

GridStructure detectGrid(const std::string& file, const std::vector<uint8_t>& bytes) {
  if (bytes.empty()) throw InputError(file, atByte(0), "not a PLOT3D grid: the file is empty");
  struct Attempt {
    Layout layout;
    std::optional<GridStructure> grid;
    size_t trailing = 0;
    Progress progress;
    Failure failure;
  };
  std::vector<Attempt> attempts;
  for (bool markers : {true, false})
    for (bool bigEndian : {false, true})
      for (bool multiGrid : {false, true})
        for (int realBytes : {4, 8})
          for (bool iblank : {false, true}) {
            Attempt attempt;
            attempt.layout = {markers, bigEndian, multiGrid, realBytes, iblank};
            ByteCursor cursor(file, bytes.data(), bytes.size());
            try {
              GridStructure grid = readGridStructure(cursor, attempt.layout, attempt.progress);
              attempt.trailing = bytes.size() - grid.dataEnd;
              if (allZero(bytes.data() + grid.dataEnd, bytes.data() + bytes.size()))
                attempt.grid = std::move(grid);
              else
                attempt.failure = {atByte(grid.dataEnd),
                                   trailingProblem(attempt.trailing, "grid data", attempt.layout)};
            } catch (const InputError& error) {
              attempt.failure = {error.place(), error.problem()};
            }
            attempts.push_back(std::move(attempt));
          }

  const Attempt* best = nullptr;
  for (const Attempt& attempt : attempts)
    if (attempt.grid && (!best || attempt.trailing < best->trailing)) best = &attempt;
  if (best) return *best->grid;

  for (const Attempt& attempt : attempts)
    if (!best || attempt.progress.key() > best->progress.key()) best = &attempt;
  const Progress& progress = best->progress;
  // A header that is insane under every layout (no marker pair, fewer than
  // two plausible dims) says "not PLOT3D" more truly than any one layout's
  // complaint about it.
  if (progress.verifiedMarkers == 0 && (progress.stage == 0 || (progress.stage == 1 && progress.plausibleDims < 2)))
    throw InputError(file, atByte(0),
                     concat("not a PLOT3D grid: no layout fits (record markers or none, either byte order, single or "
                            "multi-grid, float32 or float64, with or without IBLANK); the file has ",
                            bytes.size(), " bytes, its first words read [", firstWords(bytes, false),
                            "] little-endian, [", firstWords(bytes, true), "] big-endian"));
  throw InputError(file, best->failure.place, best->failure.problem);
}

struct SolutionStructure {
  int realBytes = 4;
  std::vector<size_t> blockDataOffset;  // first byte of each block's rho array
  size_t dataEnd = 0;
};

SolutionStructure readSolutionStructure(ByteCursor& cursor, const GridStructure& grid, int realBytes,
                                        int* verifiedMarkers) {
  Layout layout = grid.layout;
  layout.realBytes = realBytes;
  Records records(cursor, layout, verifiedMarkers);
  const uint64_t blockCount = grid.blocks.size();
  if (layout.multiGrid) {
    records.begin(4, "block count");
    const size_t countAt = cursor.offset();
    const int32_t count = int32_t(cursor.read<uint32_t>(layout.bigEndian, "block count"));
    if (count < 0 || uint64_t(count) != blockCount)
      throw InputError(cursor.file(), atByte(countAt),
                       concat("solution has ", count, " blocks, the grid has ", blockCount));
    records.end();
  }
  records.begin(12 * blockCount, "dimensions");
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    const BlockExtent& gridBlock = grid.blocks[size_t(blockIndex)];
    const size_t dimsAt = cursor.offset();
    int64_t dims[3];
    for (int axis = 0; axis < 3; ++axis) dims[axis] = int32_t(cursor.read<uint32_t>(layout.bigEndian, "dimensions"));
    if (!std::equal(dims, dims + 3, gridBlock.dims))
      throw InputError(
          cursor.file(), atByte(dimsAt),
          concat("solution block ", blockIndex, " dims ", dims[0], " x ", dims[1], " x ", dims[2],
                 " do not match the grid's ", gridBlock.dims[0], " x ", gridBlock.dims[1], " x ", gridBlock.dims[2]));
  }
  records.end();
  SolutionStructure solution;
  solution.realBytes = realBytes;
  for (uint64_t blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    const std::string conditions = concat("block ", blockIndex, " fsmach, alpha, re, time (float", realBytes * 8, ")");
    records.begin(4 * uint64_t(realBytes), conditions);
    cursor.skip(4 * uint64_t(realBytes), conditions.c_str());
    records.end();
    const uint64_t bytes = 5 * grid.blocks[size_t(blockIndex)].points * uint64_t(realBytes);
    const std::string arrays = concat("block ", blockIndex, " rho, rho*u, rho*v, rho*w, e (float", realBytes * 8, ")");
    records.begin(bytes, arrays);
    solution.blockDataOffset.push_back(cursor.offset());
    cursor.skip(bytes, arrays.c_str());
    records.end();
  }
  solution.dataEnd = cursor.offset();
  return solution;
}

SolutionStructure detectSolution(const std::string& file, const std::vector<uint8_t>& bytes,
                                 const GridStructure& grid) {
  struct Attempt {
    std::optional<SolutionStructure> solution;
    size_t trailing = 0;
    int verifiedMarkers = 0;  // with markers, how far the attempt got
    Failure failure;
  };
  std::vector<Attempt> attempts;
  const int gridRealBytes = grid.layout.realBytes;
  for (int realBytes : {gridRealBytes, gridRealBytes == 4 ? 8 : 4}) {
    Attempt attempt;
    ByteCursor cursor(file, bytes.data(), bytes.size());
    try {
      SolutionStructure solution = readSolutionStructure(cursor, grid, realBytes, &attempt.verifiedMarkers);
      attempt.trailing = bytes.size() - solution.dataEnd;
      Layout layout = grid.layout;
      layout.realBytes = realBytes;
      if (allZero(bytes.data() + solution.dataEnd, bytes.data() + bytes.size()))
        attempt.solution = std::move(solution);
      else
        attempt.failure = {atByte(solution.dataEnd), trailingProblem(attempt.trailing, "solution data", layout)};
    } catch (const InputError& error) {
      attempt.failure = {error.place(), error.problem()};
    }
    attempts.push_back(std::move(attempt));
  }
  const Attempt* best = nullptr;
  for (const Attempt& attempt : attempts)
    if (attempt.solution && (!best || attempt.trailing < best->trailing)) best = &attempt;
  if (best) return *best->solution;
  // Without markers both attempts fail alike and the grid's precision speaks;
  // with markers the one whose records held up longer does.
  for (const Attempt& attempt : attempts)
    if (!best || attempt.verifiedMarkers > best->verifiedMarkers) best = &attempt;
  throw InputError(file, best->failure.place, best->failure.problem);
}

const char* const kAxisName[3] = {"X", "Y", "Z"};

// Decodes the coordinates of every block, concatenated in block order.
// Non-finite coordinates are refused here, where the byte is known
// (MeshAssembler::setPoints would refuse them too, but only by point index).
std::vector<Vec3> decodePoints(const std::string& file, const std::vector<uint8_t>& bytes, const GridStructure& grid) {
  const Layout& layout = grid.layout;
  std::vector<Vec3> points(size_t(grid.totalPoints));
  size_t firstPoint = 0;
  for (size_t blockIndex = 0; blockIndex < grid.blocks.size(); ++blockIndex) {
    const BlockExtent& block = grid.blocks[blockIndex];
    for (int axis = 0; axis < 3; ++axis) {
      const size_t arrayOffset = block.dataOffset + size_t(axis) * size_t(block.points) * size_t(layout.realBytes);
      for (size_t pointInBlock = 0; pointInBlock < block.points; ++pointInBlock) {
        const size_t at = arrayOffset + pointInBlock * size_t(layout.realBytes);
        const double value = realAt(bytes.data() + at, layout.realBytes, layout.bigEndian);
        if (!std::isfinite(value))
          throw InputError(file, atByte(at),
                           concat("block ", blockIndex, " point ", pointInBlock, ": ", kAxisName[axis],
                                  " coordinate is ", value, " (coordinates must be finite)"));
        points[firstPoint + pointInBlock][axis] = value;
      }
    }
    firstPoint += size_t(block.points);
  }
  return points;
}

// One byte per cell of the block, 0 for every cell with a corner whose
// IBLANK is 0 (PLOT3D: 0 = hole, any other value = a point in use, negative
// values naming the overlapping block).
std::vector<uint8_t> keepFromIblank(const std::vector<uint8_t>& bytes, const Layout& layout, const BlockExtent& block) {
  const size_t iblankOffset = block.dataOffset + 3 * size_t(block.points) * size_t(layout.realBytes);
  const int64_t ni = block.dims[0], nj = block.dims[1], nk = block.dims[2];
  auto used = [&](int64_t i, int64_t j, int64_t k) {
    const size_t pointInBlock = size_t(i + ni * (j + nj * k));
    return load32(bytes.data() + iblankOffset + 4 * pointInBlock, layout.bigEndian) != 0;
  };
  std::vector<uint8_t> keep;
  if (ni < 2 || nj < 2 || nk < 2) return keep;
  keep.reserve(size_t((ni - 1) * (nj - 1) * (nk - 1)));
  for (int64_t k = 0; k + 1 < nk; ++k)
    for (int64_t j = 0; j + 1 < nj; ++j)
      for (int64_t i = 0; i + 1 < ni; ++i) {
        bool all = true;
        for (int corner = 0; corner < 8 && all; ++corner)
          all = used(i + (corner & 1), j + ((corner >> 1) & 1), k + ((corner >> 2) & 1));
        keep.push_back(all ? 1 : 0);
      }
  return keep;
}

// The solution's point fields, concatenated over blocks like the points,
// with the derived quantities of an ideal gas (gamma = kGamma, R =
// kGasConstant). NaN in the file is kept and propagates; where density is 0
// the velocity (and so temperature and mach) is 0 rather than a division by
// zero; mach is 0 where pressure or density is not positive, as the speed of
// sound is not real there.
void addSolutionFields(MeshAssembler& assembler, const std::vector<uint8_t>& bytes, const GridStructure& grid,
                       const SolutionStructure& solution) {
  const size_t pointCount = size_t(grid.totalPoints);
  FieldArray density{"density", 1, std::vector<double>(pointCount)};
  FieldArray momentum{"momentum", 3, std::vector<double>(3 * pointCount)};
  FieldArray energy{"energy", 1, std::vector<double>(pointCount)};
  FieldArray velocity{"velocity", 3, std::vector<double>(3 * pointCount)};
  FieldArray speed{"velocity_magnitude", 1, std::vector<double>(pointCount)};
  FieldArray pressure{"pressure", 1, std::vector<double>(pointCount)};
  FieldArray temperature{"temperature", 1, std::vector<double>(pointCount)};
  FieldArray mach{"mach", 1, std::vector<double>(pointCount)};
  const int realBytes = solution.realBytes;
  const bool bigEndian = grid.layout.bigEndian;
  size_t firstPoint = 0;
  for (size_t blockIndex = 0; blockIndex < grid.blocks.size(); ++blockIndex) {
    const size_t blockPoints = size_t(grid.blocks[blockIndex].points);
    const uint8_t* arrays = bytes.data() + solution.blockDataOffset[blockIndex];
    auto value = [&](int arrayIndex, size_t pointInBlock) {
      return realAt(arrays + (size_t(arrayIndex) * blockPoints + pointInBlock) * size_t(realBytes), realBytes,
                    bigEndian);
    };
    for (size_t pointInBlock = 0; pointInBlock < blockPoints; ++pointInBlock) {
      const size_t pointIndex = firstPoint + pointInBlock;
      const double rho = value(0, pointInBlock);
      const double m[3] = {value(1, pointInBlock), value(2, pointInBlock), value(3, pointInBlock)};
      const double e = value(4, pointInBlock);
      density.values[pointIndex] = rho;
      energy.values[pointIndex] = e;
      double v2 = 0.0;
      for (int axis = 0; axis < 3; ++axis) {
        const double v = rho == 0.0 ? 0.0 : m[axis] / rho;
        momentum.values[3 * pointIndex + axis] = m[axis];
        velocity.values[3 * pointIndex + axis] = v;
        v2 += v * v;
      }
      const double p = (kGamma - 1.0) * (e - 0.5 * rho * v2);
      speed.values[pointIndex] = std::sqrt(v2);
      pressure.values[pointIndex] = p;
      temperature.values[pointIndex] = rho == 0.0 ? 0.0 : p / (rho * kGasConstant);
      mach.values[pointIndex] = (p <= 0.0 || rho <= 0.0) ? 0.0 : std::sqrt(v2) / std::sqrt(kGamma * p / rho);
    }
    firstPoint += blockPoints;
  }
  const Place where{"byte", solution.blockDataOffset.empty() ? 0 : solution.blockDataOffset[0]};
  for (FieldArray* field : {&density, &momentum, &energy, &velocity, &speed, &pressure, &temperature, &mach})
    assembler.addPointField(std::move(*field), where);
}

}  // namespace

LoadedMesh readPlot3d(const std::string& gridPath, const std::string& solutionPath) {
  const std::vector<uint8_t> gridBytes = readFileBytes(gridPath);
  const GridStructure grid = detectGrid(gridPath, gridBytes);

  std::vector<uint8_t> solutionBytes;
  std::optional<SolutionStructure> solution;
  if (!solutionPath.empty()) {
    solutionBytes = readFileBytes(solutionPath);
    solution = detectSolution(solutionPath, solutionBytes, grid);
  }

  MeshAssembler assembler(gridPath);
  assembler.setPoints(decodePoints(gridPath, gridBytes, grid), Place{"byte", grid.blocks[0].dataOffset});
  uint64_t firstPoint = 0;
  for (const BlockExtent& block : grid.blocks) {
    const std::vector<uint8_t> keep =
        grid.layout.iblank ? keepFromIblank(gridBytes, grid.layout, block) : std::vector<uint8_t>();
    assembler.addStructuredBlock(block.dims, firstPoint, keep, "blanked");
    firstPoint += block.points;
  }
  if (solution) addSolutionFields(assembler, solutionBytes, grid, *solution);

  LoadedMesh loaded;
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.format = "plot3d";
  loaded.blocks = grid.blocks.size();
  return loaded;
}

}  // namespace cellproj
