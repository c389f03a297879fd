// PLOT3D reader: the three real data sets of shared/data (numbers from
// SOURCES.md, and for the multi-block set from a separate Python read of
// the layout SOURCES.md states), synthetic files in every layout the reader
// detects, and bad input that must fail with one clear InputError.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <set>
#include <tuple>

#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
namespace {

std::string dataFile(const std::string& relative) { return std::string(CELLPROJ_DATA_DIR) + "/" + relative; }

// Unique per process and test: ctest runs tests in parallel in one temp dir.
std::string tempFile(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string testName = test ? std::string(test->test_suite_name()) + "_" + test->name() : "none";
  for (char& c : testName)
    if (c == '/') c = '_';
  return testing::TempDir() + "plot3d_test_" + std::to_string(getpid()) + "_" + testName + "_" + name;
}

// ---- A small PLOT3D writer, independent of the reader --------------------

struct SyntheticLayout {
  bool markers = false;
  bool bigEndian = false;
  bool multiGrid = false;
  int realBytes = 4;
  bool iblank = false;
};

std::string layoutName(const SyntheticLayout& layout) {
  return std::string(layout.markers ? "Markers" : "Raw") + (layout.bigEndian ? "Big" : "Little") +
         (layout.multiGrid ? "Multi" : "Single") + (layout.realBytes == 4 ? "F32" : "F64") +
         (layout.iblank ? "Iblank" : "");
}

struct SyntheticBlock {
  int32_t dims[3] = {0, 0, 0};
  std::vector<double> coords[3];  // X, Y, Z arrays, i fastest
  std::vector<int32_t> iblank;    // empty: all 1
  double conditions[4] = {0.5, 0.0, 1.0e6, 2.0};
  std::vector<double> q[5];  // rho, rho*u, rho*v, rho*w, e
  size_t points() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
};

// A sheared box (positive Jacobian) shifted along x by `xShift`, with a
// flow of constant velocity (0.5, 0.25, -0.125) and density and energy
// growing with the global point index. All values are exact in float32.
SyntheticBlock makeBlock(int ni, int nj, int nk, double xShift, size_t firstPoint) {
  SyntheticBlock block;
  block.dims[0] = ni, block.dims[1] = nj, block.dims[2] = nk;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const size_t pointIndex = firstPoint + block.coords[0].size();
        block.coords[0].push_back(xShift + i + 0.25 * j);
        block.coords[1].push_back(2.0 * j);
        block.coords[2].push_back(0.5 * k + 0.125 * i);
        const double rho = 1.0 + 0.125 * double(pointIndex);
        block.q[0].push_back(rho);
        block.q[1].push_back(rho * 0.5);
        block.q[2].push_back(rho * 0.25);
        block.q[3].push_back(rho * -0.125);
        block.q[4].push_back(10.0 + 0.5 * double(pointIndex));
      }
  return block;
}

std::vector<SyntheticBlock> makeBlocks(int blockCount) {
  std::vector<SyntheticBlock> blocks;
  size_t firstPoint = 0;
  for (int blockIndex = 0; blockIndex < blockCount; ++blockIndex) {
    blocks.push_back(makeBlock(4 + blockIndex, 3, 2 + blockIndex, 100.0 * blockIndex, firstPoint));
    firstPoint += blocks.back().points();
  }
  return blocks;
}

class Writer {
 public:
  explicit Writer(const SyntheticLayout& layout) : layout_(layout) {}

  void word(uint32_t bits) {
    for (int byteIndex = 0; byteIndex < 4; ++byteIndex) {
      const int shift = layout_.bigEndian ? 8 * (3 - byteIndex) : 8 * byteIndex;
      bytes.push_back(uint8_t(bits >> shift));
    }
  }
  void int32(int32_t value) { word(uint32_t(value)); }
  void real(double value) {
    if (layout_.realBytes == 4) {
      word(std::bit_cast<uint32_t>(float(value)));
      return;
    }
    const uint64_t bits = std::bit_cast<uint64_t>(value);
    const uint32_t high = uint32_t(bits >> 32), low = uint32_t(bits);
    word(layout_.bigEndian ? high : low);
    word(layout_.bigEndian ? low : high);
  }
  // One Fortran record when the layout has markers; the body alone otherwise.
  void record(const std::function<void()>& body) {
    if (!layout_.markers) return body();
    const size_t markerAt = bytes.size();
    word(0);
    body();
    const uint32_t length = uint32_t(bytes.size() - markerAt - 4);
    std::vector<uint8_t> saved(bytes.begin() + long(markerAt) + 4, bytes.end());
    bytes.resize(markerAt);
    word(length);
    bytes.insert(bytes.end(), saved.begin(), saved.end());
    word(length);
  }

  std::vector<uint8_t> bytes;

 private:
  SyntheticLayout layout_;
};

void writeHeader(Writer& writer, const SyntheticLayout& layout, const std::vector<SyntheticBlock>& blocks) {
  if (layout.multiGrid) writer.record([&] { writer.int32(int32_t(blocks.size())); });
  writer.record([&] {
    for (const SyntheticBlock& block : blocks)
      for (int32_t dim : block.dims) writer.int32(dim);
  });
}

std::vector<uint8_t> gridBytes(const SyntheticLayout& layout, const std::vector<SyntheticBlock>& blocks) {
  Writer writer(layout);
  writeHeader(writer, layout, blocks);
  for (const SyntheticBlock& block : blocks)
    writer.record([&] {
      for (const auto& array : block.coords)
        for (double value : array) writer.real(value);
      if (layout.iblank)
        for (size_t pointInBlock = 0; pointInBlock < block.points(); ++pointInBlock)
          writer.int32(block.iblank.empty() ? 1 : block.iblank[pointInBlock]);
    });
  return writer.bytes;
}

std::vector<uint8_t> solutionBytes(const SyntheticLayout& layout, const std::vector<SyntheticBlock>& blocks) {
  Writer writer(layout);
  writeHeader(writer, layout, blocks);
  for (const SyntheticBlock& block : blocks) {
    writer.record([&] {
      for (double value : block.conditions) writer.real(value);
    });
    writer.record([&] {
      for (const auto& array : block.q)
        for (double value : array) writer.real(value);
    });
  }
  return writer.bytes;
}

std::string writeFile(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string path = tempFile(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  EXPECT_TRUE(out.good()) << path;
  return path;
}

// The what() of the InputError `read` throws; a test failure if it throws
// nothing or something else.
std::string messageOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << "message must be one line";
    return error.what();
  } catch (const std::exception& other) {
    ADD_FAILURE() << "not an InputError: " << other.what();
    return "";
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

void expectMessage(const std::string& message, const std::string& file, const std::vector<std::string>& parts) {
  EXPECT_EQ(message.rfind(file + ": ", 0), 0u) << message;
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

std::pair<double, double> fieldRange(const Mesh& mesh, const std::string& name, int component = 0) {
  const FieldArray* field = mesh.findPointField(name);
  EXPECT_NE(field, nullptr) << name;
  if (!field) return {0.0, 0.0};
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (size_t pointIndex = 0; pointIndex < mesh.pointCount(); ++pointIndex) {
    const double value = field->values[pointIndex * size_t(field->components) + size_t(component)];
    low = std::min(low, value);
    high = std::max(high, value);
  }
  return {low, high};
}

double maxMagnitude(const Mesh& mesh, const std::string& name) {
  const FieldArray* field = mesh.findPointField(name);
  EXPECT_NE(field, nullptr) << name;
  if (!field) return 0.0;
  double high = 0.0;
  for (double value : scalarFromField(*field, -1)) high = std::max(high, value);
  return high;
}

size_t countNonFinite(const FieldArray& field) {
  return size_t(std::count_if(field.values.begin(), field.values.end(), [](double v) { return !std::isfinite(v); }));
}

// Grid edges (between i, j or k neighbours) whose end points coincide.
int zeroLengthEdges(const Mesh& mesh, const int64_t dims[3]) {
  int edges = 0;
  auto at = [&](int64_t i, int64_t j, int64_t k) { return mesh.points[size_t(i + dims[0] * (j + dims[1] * k))]; };
  for (int64_t k = 0; k < dims[2]; ++k)
    for (int64_t j = 0; j < dims[1]; ++j)
      for (int64_t i = 0; i < dims[0]; ++i) {
        if (i + 1 < dims[0] && at(i, j, k) == at(i + 1, j, k)) ++edges;
        if (j + 1 < dims[1] && at(i, j, k) == at(i, j + 1, k)) ++edges;
        if (k + 1 < dims[2] && at(i, j, k) == at(i, j, k + 1)) ++edges;
      }
  return edges;
}

// ---- Real data ------------------------------------------------------------

TEST(Plot3dRealData, Combustor) {
  const LoadedMesh loaded =
      readPlot3d(dataFile("combustor_plot3d/combxyz.bin"), dataFile("combustor_plot3d/combq.bin"));
  EXPECT_EQ(loaded.format, "plot3d");
  EXPECT_EQ(loaded.blocks, 1u);
  EXPECT_EQ(loaded.mesh.pointCount(), 47025u);
  EXPECT_EQ(loaded.stats.filePoints, 47025u);
  EXPECT_EQ(loaded.stats.fileCells, 43008u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 43008u);  // no collapsed edges
  EXPECT_EQ(loaded.stats.skippedTotal(), 0u);
  const auto [densityLow, densityHigh] = fieldRange(loaded.mesh, "density");
  EXPECT_NEAR(densityLow, 0.1978, 1e-4);
  EXPECT_NEAR(densityHigh, 0.7104, 1e-4);
  EXPECT_NEAR(maxMagnitude(loaded.mesh, "momentum"), 446.7, 0.05);
  const auto [energyLow, energyHigh] = fieldRange(loaded.mesh, "energy");
  EXPECT_EQ(energyLow, 0.0);
  EXPECT_EQ(energyHigh, 0.0);
  // Energy 0 makes the pressure negative everywhere: mach falls back to 0.
  const auto [machLow, machHigh] = fieldRange(loaded.mesh, "mach");
  EXPECT_EQ(machLow, 0.0);
  EXPECT_EQ(machHigh, 0.0);
  for (const FieldArray& field : loaded.mesh.pointFields) EXPECT_EQ(countNonFinite(field), 0u) << field.name;
}

TEST(Plot3dRealData, CombustorGridOnly) {
  const LoadedMesh loaded = readPlot3d(dataFile("combustor_plot3d/combxyz.bin"), "");
  EXPECT_EQ(loaded.mesh.pointCount(), 47025u);
  EXPECT_EQ(loaded.stats.fileCells, 43008u);
  EXPECT_TRUE(loaded.mesh.pointFields.empty());
}

TEST(Plot3dRealData, Bluntfin) {
  const LoadedMesh loaded =
      readPlot3d(dataFile("bluntfin_plot3d/bluntfinxyz.bin"), dataFile("bluntfin_plot3d/bluntfinq.bin"));
  EXPECT_EQ(loaded.blocks, 1u);
  EXPECT_EQ(loaded.mesh.pointCount(), 40960u);
  EXPECT_EQ(loaded.stats.fileCells, 37479u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 0u);
  const int64_t dims[3] = {40, 32, 32};
  EXPECT_EQ(zeroLengthEdges(loaded.mesh, dims), 39);
  const auto [densityLow, densityHigh] = fieldRange(loaded.mesh, "density");
  EXPECT_NEAR(densityLow, 0.1926, 1e-4);
  EXPECT_NEAR(densityHigh, 4.977, 1e-3);
  const auto [energyLow, energyHigh] = fieldRange(loaded.mesh, "energy");
  EXPECT_NEAR(energyLow, 0.769, 1e-3);
  EXPECT_NEAR(energyHigh, 25.16, 1e-2);
  EXPECT_LE(maxMagnitude(loaded.mesh, "momentum"), 6.2565);
  for (const FieldArray& field : loaded.mesh.pointFields) EXPECT_EQ(countNonFinite(field), 0u) << field.name;
  // What the assembler made of the degenerate hexahedra, for the record.
  std::string reduced;
  for (const auto& [change, count] : loaded.stats.reduced) reduced += change + "=" + std::to_string(count) + " ";
  std::cout << "bluntfin: cells " << loaded.mesh.cellCount() << ", reduced {" << reduced << "}, droppedFlat "
            << loaded.stats.droppedFlat << ", reoriented " << loaded.stats.reoriented << "\n";
  RecordProperty("reduced", reduced);
}

TEST(Plot3dRealData, BluntfinMultiblock) {
  const LoadedMesh loaded = readPlot3d(dataFile("bluntfin_multiblock_plot3d/multi-bin.xyz"),
                                       dataFile("bluntfin_multiblock_plot3d/multi-bin.q"));
  EXPECT_EQ(loaded.blocks, 2u);
  EXPECT_EQ(loaded.mesh.pointCount(), 2u * 1152u);
  EXPECT_EQ(loaded.stats.fileCells, 2u * 847u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 0u);
  // Block 0 min 0.29036, max 4.8283; block 1 min 0.19896, max 3.1799.
  const auto [densityLow, densityHigh] = fieldRange(loaded.mesh, "density");
  EXPECT_NEAR(densityLow, 0.19896000623703003, 1e-12);
  EXPECT_NEAR(densityHigh, 4.8282999992370605, 1e-12);
  const auto [xLow, xHigh] = std::minmax_element(loaded.mesh.points.begin(), loaded.mesh.points.begin() + 1152,
                                                 [](const Vec3& a, const Vec3& b) { return a.x < b.x; });
  EXPECT_NEAR(xLow->x, -7.815747261047363, 1e-12);
  EXPECT_NEAR(xHigh->x, 0.4439176619052887, 1e-12);
}

// ---- Every layout ---------------------------------------------------------

class Plot3dLayout : public testing::TestWithParam<std::tuple<bool, bool, bool, int, bool>> {
 protected:
  SyntheticLayout layout() const {
    const auto [markers, bigEndian, multiGrid, realBytes, iblank] = GetParam();
    return {markers, bigEndian, multiGrid, realBytes, iblank};
  }
};

TEST_P(Plot3dLayout, ReadsPointsCellsAndFields) {
  const SyntheticLayout layout = this->layout();
  std::vector<SyntheticBlock> blocks = makeBlocks(layout.multiGrid ? 2 : 1);
  // Point (1, 1, 0) of block 0 is blanked: it touches the 4 cells (0..1, 0..1, 0).
  if (layout.iblank) {
    blocks[0].iblank.assign(blocks[0].points(), 1);
    blocks[0].iblank[1 + 4 * 1] = 0;
  }
  const std::string name = layoutName(layout);
  const LoadedMesh loaded = readPlot3d(writeFile(name + ".xyz", gridBytes(layout, blocks)),
                                       writeFile(name + ".q", solutionBytes(layout, blocks)));
  EXPECT_EQ(loaded.blocks, blocks.size());
  size_t pointCount = 0, cellCount = 0;
  for (const SyntheticBlock& block : blocks) {
    pointCount += block.points();
    cellCount += size_t(block.dims[0] - 1) * size_t(block.dims[1] - 1) * size_t(block.dims[2] - 1);
  }
  ASSERT_EQ(loaded.mesh.pointCount(), pointCount);
  EXPECT_EQ(loaded.stats.fileCells, cellCount);
  const uint64_t blanked = layout.iblank ? 4 : 0;
  EXPECT_EQ(loaded.stats.skippedTotal(), blanked);
  EXPECT_EQ(loaded.mesh.cellCount(), cellCount - blanked);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), cellCount - blanked);
  EXPECT_EQ(loaded.stats.reoriented, 0u);

  const FieldArray* density = loaded.mesh.findPointField("density");
  const FieldArray* momentum = loaded.mesh.findPointField("momentum");
  const FieldArray* energy = loaded.mesh.findPointField("energy");
  const FieldArray* velocity = loaded.mesh.findPointField("velocity");
  const FieldArray* speed = loaded.mesh.findPointField("velocity_magnitude");
  const FieldArray* pressure = loaded.mesh.findPointField("pressure");
  const FieldArray* temperature = loaded.mesh.findPointField("temperature");
  const FieldArray* mach = loaded.mesh.findPointField("mach");
  ASSERT_TRUE(density && momentum && energy && velocity && speed && pressure && temperature && mach);
  EXPECT_EQ(momentum->components, 3);
  EXPECT_EQ(velocity->components, 3);
  size_t pointIndex = 0;
  const double expectedVelocity[3] = {0.5, 0.25, -0.125};
  const double v2 = 0.25 + 0.0625 + 0.015625;
  for (const SyntheticBlock& block : blocks)
    for (size_t pointInBlock = 0; pointInBlock < block.points(); ++pointInBlock, ++pointIndex) {
      const Vec3& point = loaded.mesh.points[pointIndex];
      ASSERT_EQ(point.x, block.coords[0][pointInBlock]) << pointIndex;
      ASSERT_EQ(point.y, block.coords[1][pointInBlock]) << pointIndex;
      ASSERT_EQ(point.z, block.coords[2][pointInBlock]) << pointIndex;
      const double rho = block.q[0][pointInBlock], e = block.q[4][pointInBlock];
      ASSERT_EQ(density->values[pointIndex], rho);
      ASSERT_EQ(energy->values[pointIndex], e);
      for (int axis = 0; axis < 3; ++axis) {
        ASSERT_EQ(momentum->values[3 * pointIndex + axis], block.q[1 + axis][pointInBlock]);
        ASSERT_DOUBLE_EQ(velocity->values[3 * pointIndex + axis], expectedVelocity[axis]);
      }
      const double p = 0.4 * (e - 0.5 * rho * v2);
      ASSERT_DOUBLE_EQ(speed->values[pointIndex], std::sqrt(v2));
      ASSERT_NEAR(pressure->values[pointIndex], p, 1e-12 * e);
      ASSERT_NEAR(temperature->values[pointIndex], p / rho, 1e-12 * e);
      ASSERT_NEAR(mach->values[pointIndex], std::sqrt(v2) / std::sqrt(1.4 * p / rho), 1e-12);
    }
}

std::string layoutTestName(const testing::TestParamInfo<Plot3dLayout::ParamType>& info) {
  const auto [markers, bigEndian, multiGrid, realBytes, iblank] = info.param;
  return layoutName({markers, bigEndian, multiGrid, realBytes, iblank});
}

INSTANTIATE_TEST_SUITE_P(Plot3dAllLayouts, Plot3dLayout,
                         testing::Combine(testing::Bool(), testing::Bool(), testing::Bool(), testing::Values(4, 8),
                                          testing::Bool()),
                         layoutTestName);

// ---- Details of the format ------------------------------------------------

TEST(Plot3dSynthetic, BlankedCellsAreExactlyThoseTouchingABlankedPoint) {
  const SyntheticLayout layout{false, false, false, 4, true};
  std::vector<SyntheticBlock> blocks{makeBlock(5, 4, 4, 0.0, 0)};
  SyntheticBlock& block = blocks[0];
  block.iblank.assign(block.points(), 1);
  auto pointAt = [&](int i, int j, int k) { return size_t(i + 5 * (j + 4 * k)); };
  const std::set<size_t> holes{pointAt(2, 1, 1), pointAt(0, 0, 0), pointAt(4, 3, 3), pointAt(3, 2, 1)};
  for (size_t hole : holes) block.iblank[hole] = 0;
  // Non-zero IBLANK values other than 1 (overset interfaces) are points in use.
  block.iblank[pointAt(1, 2, 2)] = -2;
  block.iblank[pointAt(2, 2, 2)] = 2;
  const LoadedMesh loaded = readPlot3d(writeFile("blanked.xyz", gridBytes(layout, blocks)), "");

  uint64_t touching = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        bool touches = false;
        for (int corner = 0; corner < 8; ++corner)
          touches |= holes.count(pointAt(i + (corner & 1), j + ((corner >> 1) & 1), k + ((corner >> 2) & 1))) > 0;
        touching += touches;
      }
  // Interior points touch 8 cells, corners 1; (2,1,1) and (3,2,1) share 2.
  EXPECT_EQ(touching, 8u + 1u + 1u + 8u - 2u);
  EXPECT_EQ(loaded.stats.fileCells, 36u);
  EXPECT_EQ(loaded.stats.skipped.at("blanked"), touching);
  EXPECT_EQ(loaded.stats.skippedTotal(), touching);
  EXPECT_EQ(loaded.mesh.cellCount(), 36u - touching);
  for (size_t cellIndex = 0; cellIndex < loaded.mesh.cellCount(); ++cellIndex)
    for (uint32_t pointIndex : loaded.mesh.cellVertices(cellIndex))
      EXPECT_EQ(holes.count(pointIndex), 0u) << "cell " << cellIndex << " uses blanked point " << pointIndex;
}

TEST(Plot3dSynthetic, TrailingZeroPaddingIsTolerated) {
  for (bool markers : {false, true}) {
    const SyntheticLayout layout{markers, true, false, 4, false};
    const std::vector<SyntheticBlock> blocks = makeBlocks(1);
    std::vector<uint8_t> grid = gridBytes(layout, blocks), solution = solutionBytes(layout, blocks);
    grid.resize(grid.size() + 100, 0);
    solution.resize(solution.size() + 484, 0);
    const LoadedMesh loaded = readPlot3d(writeFile("padded.xyz", grid), writeFile("padded.q", solution));
    EXPECT_EQ(loaded.mesh.pointCount(), blocks[0].points());
    EXPECT_EQ(loaded.mesh.findPointField("density")->values.back(), blocks[0].q[0].back());
  }
}

TEST(Plot3dSynthetic, SolutionPrecisionMayDifferFromTheGrid) {
  const SyntheticLayout gridLayout{false, false, true, 4, false};
  SyntheticLayout solutionLayout = gridLayout;
  solutionLayout.realBytes = 8;
  std::vector<SyntheticBlock> blocks = makeBlocks(2);
  blocks[1].q[0][3] = 1.0 / 3.0;  // not a float32
  const LoadedMesh loaded = readPlot3d(writeFile("mixed.xyz", gridBytes(gridLayout, blocks)),
                                       writeFile("mixed.q", solutionBytes(solutionLayout, blocks)));
  EXPECT_EQ(loaded.mesh.findPointField("density")->values[blocks[0].points() + 3], 1.0 / 3.0);
}

TEST(Plot3dSynthetic, NanInSolutionIsKept) {
  const SyntheticLayout layout{false, true, false, 4, false};
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  blocks[0].q[0][5] = std::numeric_limits<double>::quiet_NaN();
  const LoadedMesh loaded =
      readPlot3d(writeFile("nanq.xyz", gridBytes(layout, blocks)), writeFile("nanq.q", solutionBytes(layout, blocks)));
  const FieldArray* density = loaded.mesh.findPointField("density");
  ASSERT_NE(density, nullptr);
  EXPECT_EQ(countNonFinite(*density), 1u);
  EXPECT_TRUE(std::isnan(density->values[5]));
  EXPECT_TRUE(std::isnan(loaded.mesh.findPointField("velocity_magnitude")->values[5]));
  EXPECT_EQ(countNonFinite(*loaded.mesh.findPointField("energy")), 0u);
  EXPECT_EQ(countNonFinite(*loaded.mesh.findPointField("pressure")), 1u);
}

TEST(Plot3dSynthetic, ZeroDensityGivesZeroVelocityAndNoDivisionByZero) {
  const SyntheticLayout layout{false, false, false, 8, false};
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  blocks[0].q[0][2] = 0.0;
  const LoadedMesh loaded = readPlot3d(writeFile("zerorho.xyz", gridBytes(layout, blocks)),
                                       writeFile("zerorho.q", solutionBytes(layout, blocks)));
  const Mesh& mesh = loaded.mesh;
  for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(mesh.findPointField("velocity")->values[3 * 2 + axis], 0.0);
  EXPECT_EQ(mesh.findPointField("velocity_magnitude")->values[2], 0.0);
  EXPECT_DOUBLE_EQ(mesh.findPointField("pressure")->values[2], 0.4 * blocks[0].q[4][2]);
  EXPECT_EQ(mesh.findPointField("temperature")->values[2], 0.0);
  EXPECT_EQ(mesh.findPointField("mach")->values[2], 0.0);
  for (const FieldArray& field : mesh.pointFields) EXPECT_EQ(countNonFinite(field), 0u) << field.name;
}

// ---- Bad input ------------------------------------------------------------

// Big-endian, no markers, single grid, float32, dims 4 x 3 x 2: the header is
// bytes 0..11, X at 12, Y at 108, Z at 204, end at 300.
const SyntheticLayout kPlain{false, true, false, 4, false};

TEST(Plot3dBadInput, EmptyFile) {
  const std::string grid = writeFile("empty.xyz", {});
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 0", "not a PLOT3D grid", "empty"});
}

TEST(Plot3dBadInput, NotPlot3d) {
  const std::string text = "this is certainly not a PLOT3D grid, only some text\n";
  const std::string grid = writeFile("text.xyz", std::vector<uint8_t>(text.begin(), text.end()));
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 0", "not a PLOT3D grid: no layout fits"});
}

TEST(Plot3dBadInput, TruncatedGrid) {
  std::vector<uint8_t> bytes = gridBytes(kPlain, makeBlocks(1));
  ASSERT_EQ(bytes.size(), 300u);
  bytes.resize(200);
  const std::string grid = writeFile("truncated.xyz", bytes);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {"byte 12", "file ends early", "block 0 coordinates", "288 bytes, 188 left"});
}

TEST(Plot3dBadInput, TruncatedSolution) {
  const std::vector<SyntheticBlock> blocks = makeBlocks(1);
  std::vector<uint8_t> solution = solutionBytes(kPlain, blocks);
  ASSERT_EQ(solution.size(), 12u + 16u + 480u);
  solution.resize(300);
  const std::string q = writeFile("truncated.q", solution);
  expectMessage(messageOf([&] { readPlot3d(writeFile("truncated_q.xyz", gridBytes(kPlain, blocks)), q); }), q,
                {"byte 28", "file ends early", "rho, rho*u, rho*v, rho*w, e (float32)", "480 bytes, 272 left"});
}

TEST(Plot3dBadInput, RecordMarkersDisagree) {
  const SyntheticLayout layout{true, false, false, 8, false};
  std::vector<uint8_t> bytes = gridBytes(layout, makeBlocks(1));
  // [12][dims][12] then [576][X Y Z][576]: the trailing marker is at 20 + 4 + 576.
  ASSERT_EQ(bytes.size(), 20u + 4u + 576u + 4u);
  bytes[600] ^= 0x01;
  const std::string grid = writeFile("markers.xyz", bytes);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {"byte 20", "record markers disagree", "576 at byte 20", "577 at byte 600"});
}

std::string gridWithDims(const std::string& name, int32_t ni, int32_t nj, int32_t nk) {
  std::vector<uint8_t> bytes = gridBytes(kPlain, makeBlocks(1));
  Writer header(kPlain);
  header.int32(ni), header.int32(nj), header.int32(nk);
  std::copy(header.bytes.begin(), header.bytes.end(), bytes.begin());
  return writeFile(name, bytes);
}

TEST(Plot3dBadInput, NegativeDims) {
  const std::string grid = gridWithDims("negative.xyz", 4, -3, 2);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 0", "block 0 dims 4 x -3 x 2", "negative"});
}

TEST(Plot3dBadInput, ZeroDims) {
  const std::string grid = gridWithDims("zero.xyz", 4, 3, 0);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 0", "block 0 dims 4 x 3 x 0", "zero"});
}

TEST(Plot3dBadInput, HugeDims) {
  const std::string grid = gridWithDims("huge.xyz", 4, 100000000, 2);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {"byte 0", "block 0 dims 4 x 100000000 x 2", "exceeds the limit"});
}

TEST(Plot3dBadInput, TooManyPoints) {
  const std::string grid = gridWithDims("toomany.xyz", 5000, 5000, 5000);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {"byte 0", "125000000000 points", "more than the 4294967295"});
}

TEST(Plot3dBadInput, SolutionDimsDoNotMatchTheGrid) {
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  const std::string grid = writeFile("mismatch.xyz", gridBytes(kPlain, blocks));
  blocks[0].dims[2] = 3;
  const std::string q = writeFile("mismatch.q", solutionBytes(kPlain, blocks));
  expectMessage(messageOf([&] { readPlot3d(grid, q); }), q,
                {"byte 0", "solution block 0 dims 4 x 3 x 3 do not match the grid's 4 x 3 x 2"});
}

TEST(Plot3dBadInput, SolutionBlockCountDoesNotMatchTheGrid) {
  const SyntheticLayout layout{true, false, true, 8, false};
  const std::string grid = writeFile("count.xyz", gridBytes(layout, makeBlocks(2)));
  const std::string q = writeFile("count.q", solutionBytes(layout, makeBlocks(3)));
  expectMessage(messageOf([&] { readPlot3d(grid, q); }), q, {"byte 4", "solution has 3 blocks, the grid has 2"});
}

TEST(Plot3dBadInput, NanCoordinate) {
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  blocks[0].coords[0][5] = std::numeric_limits<double>::quiet_NaN();
  const std::string grid = writeFile("nan.xyz", gridBytes(kPlain, blocks));
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 32", "block 0 point 5: X coordinate is nan"});
}

TEST(Plot3dBadInput, InfCoordinate) {
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  blocks[0].coords[2][7] = -std::numeric_limits<double>::infinity();
  const std::string grid = writeFile("inf.xyz", gridBytes(kPlain, blocks));
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid, {"byte 232", "block 0 point 7: Z coordinate is -inf"});
}

TEST(Plot3dBadInput, NonZeroTrailingBytes) {
  std::vector<uint8_t> bytes = gridBytes(kPlain, makeBlocks(1));
  bytes.insert(bytes.end(), 7, 0xAB);
  const std::string grid = writeFile("tail.xyz", bytes);
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {"byte 300", "the 7 bytes after the grid data", "not zero padding"});
}

TEST(Plot3dBadInput, ImplausibleIblank) {
  const SyntheticLayout layout{false, false, false, 4, true};
  std::vector<SyntheticBlock> blocks = makeBlocks(1);
  blocks[0].iblank.assign(blocks[0].points(), 1);
  blocks[0].iblank[9] = 0x3F800000;  // the bits of 1.0f
  const std::string grid = writeFile("iblank.xyz", gridBytes(layout, blocks));
  // IBLANK starts after 12 header bytes and 3 * 24 float32 coordinates.
  expectMessage(messageOf([&] { readPlot3d(grid, ""); }), grid,
                {concat("byte ", 12 + 288 + 4 * 9), "block 0 point 9: IBLANK 1065353216 is not a blanking value"});
}

// By size alone combq.bin fits "float32 grid with IBLANK" (its trailing
// energy array is all zero); the IBLANK check must refuse it.
TEST(Plot3dBadInput, SolutionFileGivenAsGrid) {
  const std::string q = dataFile("combustor_plot3d/combq.bin");
  expectMessage(messageOf([&] { readPlot3d(q, ""); }), q, {"byte ", "IBLANK", "is not a blanking value"});
}

// Whatever happens to a file, the reader returns a mesh or throws
// InputError; anything else (a crash, a sanitizer report, another
// exception) fails.
void expectReadOrInputError(const std::string& grid, const std::string& q, const std::string& what) {
  try {
    readPlot3d(grid, q);
  } catch (const InputError&) {
  } catch (const std::exception& other) {
    ADD_FAILURE() << what << ": " << other.what();
  }
}

TEST(Plot3dBadInput, EveryTruncationAndByteFlipFailsCleanly) {
  const SyntheticLayout layout{true, false, true, 8, true};
  std::vector<SyntheticBlock> blocks{makeBlock(2, 2, 2, 0.0, 0), makeBlock(3, 2, 2, 10.0, 8)};
  blocks[1].iblank.assign(blocks[1].points(), 1);
  blocks[1].iblank[3] = 0;
  const std::vector<uint8_t> grid = gridBytes(layout, blocks), solution = solutionBytes(layout, blocks);
  const std::string goodGrid = writeFile("fuzz_good.xyz", grid), goodQ = writeFile("fuzz_good.q", solution);
  for (size_t length = 0; length < grid.size(); length += 3) {
    const std::string path = writeFile("fuzz.xyz", std::vector<uint8_t>(grid.begin(), grid.begin() + long(length)));
    expectReadOrInputError(path, goodQ, concat("grid cut at ", length));
  }
  for (size_t length = 0; length < solution.size(); length += 3) {
    const std::string path =
        writeFile("fuzz.q", std::vector<uint8_t>(solution.begin(), solution.begin() + long(length)));
    expectReadOrInputError(goodGrid, path, concat("solution cut at ", length));
  }
  for (size_t offset = 0; offset < grid.size(); offset += 7) {
    std::vector<uint8_t> flipped = grid;
    flipped[offset] ^= 0xC3;
    expectReadOrInputError(writeFile("fuzz.xyz", flipped), goodQ, concat("grid byte ", offset, " flipped"));
  }
  for (size_t offset = 0; offset < solution.size(); offset += 7) {
    std::vector<uint8_t> flipped = solution;
    flipped[offset] ^= 0xC3;
    expectReadOrInputError(goodGrid, writeFile("fuzz.q", flipped), concat("solution byte ", offset, " flipped"));
  }
}

}  // namespace
}  // namespace cellproj
