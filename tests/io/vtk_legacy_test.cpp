#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/io/readers.h"
#include "engine/io/scene.h"
#include "support/files.h"

namespace cellproj {
namespace {

using testing::appendBigEndian;
using testing::dataPath;
using testing::writeTempFile;

const char* kCubeAscii = R"(# vtk DataFile Version 3.0
two cells
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 9 float
0 0 0  1 0 0  1 1 0  0 1 0
0 0 1  1 0 1  1 1 1  0 1 1
0.5 0.5 2
CELLS 3 18
8 0 1 2 3 4 5 6 7
5 4 5 6 7 8
2 0 8
CELL_TYPES 3
12
14
3
POINT_DATA 9
SCALARS temperature float 1
LOOKUP_TABLE default
0 1 2 3 4 5 6 7 8
VECTORS velocity double
1 0 0  0 2 0  0 0 3  1 0 0  0 2 0  0 0 3  1 0 0  0 2 0  0 0 3
CELL_DATA 3
FIELD FieldData 1
pressure 1 3 float
10 20 30
)";

void expectCubeAndPyramid(const LoadedMesh& loaded) {
  const Mesh& mesh = loaded.mesh;
  ASSERT_EQ(mesh.pointCount(), 9u);
  ASSERT_EQ(mesh.cellCount(), 2u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Hexahedron);
  EXPECT_EQ(mesh.cellTypes[1], CellType::Pyramid);
  EXPECT_EQ(loaded.stats.fileCells, 3u);
  EXPECT_EQ(loaded.stats.skipped.at("VTK_LINE"), 1u);
  EXPECT_EQ(mesh.points[8], Vec3(0.5, 0.5, 2.0));
  const FieldArray* temperature = mesh.findPointField("temperature");
  ASSERT_NE(temperature, nullptr);
  EXPECT_EQ(temperature->values[7], 7.0);
  const FieldArray* velocity = mesh.findPointField("velocity");
  ASSERT_NE(velocity, nullptr);
  EXPECT_EQ(velocity->components, 3);
  EXPECT_EQ(scalarFromField(*velocity, -1)[2], 3.0);
  // Cell data averaged over the volume cells using each point: point 8 is
  // only in the pyramid (20); point 0 only in the hexahedron (10); point 4
  // in both (15). The line (30) is not a volume cell.
  const FieldArray* pressure = mesh.findPointField("pressure");
  ASSERT_NE(pressure, nullptr);
  EXPECT_DOUBLE_EQ(pressure->values[8], 20.0);
  EXPECT_DOUBLE_EQ(pressure->values[0], 10.0);
  EXPECT_DOUBLE_EQ(pressure->values[4], 15.0);
}

TEST(VtkLegacy, AsciiClassicCells) {
  LoadedMesh loaded = readVtkLegacy(writeTempFile("ascii.vtk", kCubeAscii));
  EXPECT_EQ(loaded.format, "vtk-legacy-ascii");
  expectCubeAndPyramid(loaded);
}

TEST(VtkLegacy, Ascii51OffsetsConnectivity) {
  std::string text = kCubeAscii;
  text.replace(text.find("CELLS 3 18"), std::string("CELLS 3 18\n8 0 1 2 3 4 5 6 7\n5 4 5 6 7 8\n2 0 8").size(),
               "CELLS 4 15\nOFFSETS vtktypeint64\n0 8 13 15\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7 4 5 6 7 8 0 8");
  text.replace(0, std::string("# vtk DataFile Version 3.0").size(), "# vtk DataFile Version 5.1");
  expectCubeAndPyramid(readVtkLegacy(writeTempFile("v51.vtk", text)));
}

std::string binaryCube(bool layout51) {
  std::string out = "# vtk DataFile Version " + std::string(layout51 ? "5.1" : "3.0") +
                    "\nbinary\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 9 double\n";
  const double xyz[27] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0.5, 0.5, 2};
  for (double v : xyz) appendBigEndian(&out, v);
  const int64_t conn[] = {0, 1, 2, 3, 4, 5, 6, 7, 4, 5, 6, 7, 8, 0, 8};
  if (layout51) {
    out += "\nCELLS 4 15\nOFFSETS vtktypeint64\n";
    for (int64_t v : {0, 8, 13, 15}) appendBigEndian(&out, v);
    out += "\nCONNECTIVITY vtktypeint64\n";
    for (int64_t v : conn) appendBigEndian(&out, v);
  } else {
    out += "\nCELLS 3 18\n";
    const int32_t flat[] = {8, 0, 1, 2, 3, 4, 5, 6, 7, 5, 4, 5, 6, 7, 8, 2, 0, 8};
    for (int32_t v : flat) appendBigEndian(&out, v);
  }
  out += "\nCELL_TYPES 3\n";
  for (int32_t v : {12, 14, 3}) appendBigEndian(&out, v);
  out += "\nPOINT_DATA 9\nSCALARS temperature float\nLOOKUP_TABLE default\n";
  for (int k = 0; k < 9; ++k) appendBigEndian(&out, float(k));
  out += "\nVECTORS velocity float\n";
  for (int k = 0; k < 3; ++k)
    for (float v : {1.f, 0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 3.f}) appendBigEndian(&out, v);
  out += "\nCELL_DATA 3\nFIELD FieldData 1\npressure 1 3 float\n";
  for (float v : {10.f, 20.f, 30.f}) appendBigEndian(&out, v);
  out += "\n";
  return out;
}

TEST(VtkLegacy, BinaryClassicCells) {
  LoadedMesh loaded = readVtkLegacy(writeTempFile("binary.vtk", binaryCube(false)));
  EXPECT_EQ(loaded.format, "vtk-legacy-binary");
  expectCubeAndPyramid(loaded);
}

TEST(VtkLegacy, Binary51OffsetsConnectivity) { expectCubeAndPyramid(readVtkLegacy(writeTempFile("binary51.vtk", binaryCube(true)))); }

TEST(VtkLegacy, StructuredGridBecomesHexahedra) {
  LoadedMesh loaded = readVtkLegacy(writeTempFile("sg.vtk", R"(# vtk DataFile Version 3.0
sg
ASCII
DATASET STRUCTURED_GRID
DIMENSIONS 3 2 2
POINTS 12 float
0 0 0 1 0 0 2 0 0  0 1 0 1 1 0 2 1 0
0 0 1 1 0 1 2 0 1  0 1 1 1 1 1 2 1 1
POINT_DATA 12
SCALARS s float
LOOKUP_TABLE default
0 1 2 0 1 2 0 1 2 0 1 2
)"));
  EXPECT_EQ(loaded.mesh.cellCount(), 2u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 2u);
  EXPECT_EQ(loaded.stats.reoriented, 0u);
}

TEST(VtkLegacy, RectilinearAndStructuredPoints) {
  LoadedMesh rect = readVtkLegacy(writeTempFile("rg.vtk", R"(# vtk DataFile Version 3.0
rg
ASCII
DATASET RECTILINEAR_GRID
DIMENSIONS 2 3 2
X_COORDINATES 2 float
0 1
Y_COORDINATES 3 float
0 1 3
Z_COORDINATES 2 float
0 2
)"));
  EXPECT_EQ(rect.mesh.cellCount(), 2u);
  EXPECT_EQ(rect.mesh.points[5], Vec3(1, 3, 0));
  LoadedMesh sp = readVtkLegacy(writeTempFile("sp.vtk", R"(# vtk DataFile Version 3.0
sp
ASCII
DATASET STRUCTURED_POINTS
DIMENSIONS 3 3 3
ORIGIN 1 2 3
SPACING 0.5 0.5 0.5
)"));
  EXPECT_EQ(sp.mesh.cellCount(), 8u);
  EXPECT_EQ(sp.mesh.points[26], Vec3(2, 3, 4));
}

// Each bad input: exit through InputError whose message names the file, a
// place and the problem.
void expectBad(const std::string& name, const std::string& contents, const std::string& place, const std::string& problem) {
  const std::string path = writeTempFile(name, contents);
  try {
    readVtkLegacy(path);
    ADD_FAILURE() << name << " was accepted";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(place), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(VtkLegacyBadInput, Truncated) {
  std::string text = kCubeAscii;
  expectBad("trunc.vtk", text.substr(0, text.find("0.5 0.5 2")), "line", "file ends early");
  std::string binary = binaryCube(false);
  expectBad("trunc.bin.vtk", binary.substr(0, 200), "byte", "file ends early");
}

TEST(VtkLegacyBadInput, CountsDisagreeWithData) {
  expectBad("cellsize.vtk", replaced(kCubeAscii, "CELLS 3 18", "CELLS 3 17"), "line 12", "cell 2 has 2 vertices, more than the CELLS entries left");
  expectBad("cellsizebig.vtk", replaced(kCubeAscii, "CELLS 3 18", "CELLS 3 19"), "line 13", "CELLS: 'CELL_TYPES' is not an integer");
  expectBad("celltypes.vtk", replaced(kCubeAscii, "CELL_TYPES 3\n12\n14\n3", "CELL_TYPES 2\n12\n14"), "line",
            "CELL_TYPES lists 2 cells, CELLS lists 3");
  expectBad("pointdata.vtk", replaced(kCubeAscii, "POINT_DATA 9", "POINT_DATA 8"), "line",
            "POINT_DATA 8 does not match the 9 points");
  expectBad("vertexcount.vtk", replaced(kCubeAscii, "5 4 5 6 7 8", "5 4 5 6 7 99999999"), "line 11",
            "vertex id 99999999 out of range");
}

TEST(VtkLegacyBadInput, HugeCountIsNotAllocated) {
  expectBad("huge.vtk", replaced(kCubeAscii, "POINTS 9 float", "POINTS 900000000000 float"), "line",
            "file ends early: POINTS needs 2700000000000 values");
  expectBad("overflow.vtk", replaced(kCubeAscii, "POINTS 9 float", "POINTS 9223372036854775807 float"), "line",
            "is too large");
  std::string binary = binaryCube(false);
  expectBad("huge.bin.vtk", replaced(binary, "CELLS 3 18", "CELLS 3 1800000000"), "byte", "file ends early: CELLS");
}

TEST(VtkLegacyBadInput, OutOfRangeVertexId) {
  expectBad("range.vtk", replaced(kCubeAscii, "8 0 1 2 3 4 5 6 7", "8 0 1 2 3 4 5 6 9"), "line 10",
            "vertex id 9 out of range [0, 9)");
  expectBad("negative.vtk", replaced(kCubeAscii, "2 0 8", "2 0 -1"), "line 12", "vertex id -1 out of range");
}

TEST(VtkLegacyBadInput, UnknownCellType) {
  expectBad("type.vtk", replaced(kCubeAscii, "CELL_TYPES 3\n12\n14\n3", "CELL_TYPES 3\n12\n99\n3"), "line 15",
            "unknown cell type 99");
}

TEST(VtkLegacyBadInput, NonFiniteCoordinates) {
  expectBad("nan.vtk", replaced(kCubeAscii, "0.5 0.5 2", "0.5 nan 2"), "line", "point 8 has a non-finite coordinate");
  expectBad("inf.vtk", replaced(kCubeAscii, "0.5 0.5 2", "inf 0.5 2"), "line", "point 8 has a non-finite coordinate");
}

TEST(VtkLegacyBadInput, NotVtkAndGarbage) {
  expectBad("nothdr.vtk", "hello\n", "line 1", "not a VTK legacy file");
  expectBad("garbage.vtk", replaced(kCubeAscii, "1 0 0  1 1 0", "1 0 0  1 x 0"), "line 6", "'x' is not a number");
  expectBad("polydata.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n", "line", "has no volume cells");
  expectBad("wrongcount.vtk", replaced(kCubeAscii, "8 0 1 2 3 4 5 6 7\n5", "7 0 1 2 3 4 5 6 7\n5"), "line 12",
            "CELLS size 18 does not match its 3 cells (17 used)");
  expectBad("sevenhex.vtk", replaced(kCubeAscii, "CELLS 3 18\n8 0 1 2 3 4 5 6 7", "CELLS 3 17\n7 0 1 2 3 4 5 6"), "line 10",
            "hexahedron cell with 7 vertex ids (expected 8)");
}

TEST(VtkLegacy, FieldsThatDoNotParseAreSkippedUnlessTheyAreTheScenes) {
  // A string array and a bad number among the fields: passed over with a
  // warning each, the fields after them read; an error when the scene
  // renders that field (ReadOptions::field), or takes the first.
  const std::string text =
      replaced(kCubeAscii, "VECTORS velocity double\n",
               "SCALARS broken float 1\nLOOKUP_TABLE default\n0 1 2 x 4 5 6 7 8\nFIELD labels 1\n"
               "names 1 9 string\na b c d e f g h i\nVECTORS velocity double\n");
  const std::string path = writeTempFile("skipped.vtk", text);
  const LoadedMesh loaded = readVtkLegacy(path, ReadOptions{-1, "temperature"});
  EXPECT_EQ(loaded.mesh.findPointField("broken"), nullptr);
  EXPECT_EQ(loaded.mesh.findPointField("names"), nullptr);
  expectCubeAndPyramid(loaded);
  ASSERT_EQ(loaded.warnings.size(), 2u);
  EXPECT_NE(loaded.warnings[0].find("'broken' skipped (SCALARS: 'x' is not a number)"), std::string::npos) << loaded.warnings[0];
  EXPECT_NE(loaded.warnings[1].find("'names' skipped (unknown data type 'STRING')"), std::string::npos)
      << loaded.warnings[1];
  for (const char* strict : {"broken", ""}) {
    try {
      readVtkLegacy(path, ReadOptions{-1, strict});
      ADD_FAILURE() << "read with field '" << strict << "'";
    } catch (const InputError& error) {
      EXPECT_NE(error.problem().find("'x' is not a number"), std::string::npos) << error.what();
    }
  }
}

TEST(VtkLegacy, BitFieldsAreRead) {
  // issue 14: a structured grid's `SCALARS name bit` fields rejected the
  // whole file. ASCII: one 0 or 1 per value; BINARY: packed, high bit first.
  const std::string ascii = replaced(kCubeAscii, "VECTORS velocity double",
                                     "SCALARS flag bit 1\nLOOKUP_TABLE default\n0 1 1 0 0 0 1 0 1\nVECTORS velocity double");
  const LoadedMesh fromAscii = readVtkLegacy(writeTempFile("bit.vtk", ascii));
  const FieldArray* flag = fromAscii.mesh.findPointField("flag");
  ASSERT_NE(flag, nullptr);
  EXPECT_EQ(flag->values, (std::vector<double>{0, 1, 1, 0, 0, 0, 1, 0, 1}));
  std::string binary = binaryCube(false);
  const std::string packed = std::string("\nSCALARS flag bit\nLOOKUP_TABLE default\n") + char(0x62) + char(0x80);
  binary = replaced(binary, "\nVECTORS velocity float\n", packed + "\nVECTORS velocity float\n");
  const LoadedMesh fromBinary = readVtkLegacy(writeTempFile("bit.bin.vtk", binary));
  flag = fromBinary.mesh.findPointField("flag");
  ASSERT_NE(flag, nullptr);
  // 0x62 0x80: 0110 0010 1(000 0000).
  EXPECT_EQ(flag->values, (std::vector<double>{0, 1, 1, 0, 0, 0, 1, 0, 1}));
  expectCubeAndPyramid(fromBinary);
  expectBad("notbit.vtk", replaced(ascii, "0 1 1 0 0 0 1 0 1", "0 1 2 0 0 0 1 0 1"), "line", "'2' is not a bit (0 or 1)");
}

// Higher-order cells and linear cells with extra ids (issue 14), on a 3 x 3
// x 3 grid of points (id = i + 3 j + 9 k, spacing 0.5).
std::string higherOrderFile(const std::string& cells, int count, int size, const std::string& types) {
  std::string text = "# vtk DataFile Version 3.0\nhigher order\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 27 float\n";
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) text += concat(0.5 * i, " ", 0.5 * j, " ", 0.5 * k, "\n");
  text += concat("CELLS ", count, " ", size, "\n", cells, "CELL_TYPES ", count, "\n", types);
  return text;
}

TEST(VtkLegacy, HigherOrderCellsAreReadAsTheirCorners) {
  // A quadratic hexahedron (20 ids), a hexahedron listing 20 ids (an FEA
  // export's quadratic nodes after its corners), a quadratic tetrahedron
  // (10), a Lagrange wedge (18) and a Bezier pyramid (14): each is its
  // corners, counted by kind, as VTK and ParaView read them.
  const std::string cells =
      "20 0 1 4 3 9 10 13 12 2 5 6 7 8 11 14 15 16 17 18 19\n"
      "20 1 2 5 4 10 11 14 13 0 3 6 7 8 9 12 15 16 17 18 19\n"
      "10 3 4 6 12 0 1 2 5 7 8\n"
      "18 13 14 16 22 23 25 0 1 2 3 4 5 6 7 8 9 10 11\n"
      "14 4 5 8 7 13 0 1 2 3 6 9 10 11 12\n";
  const LoadedMesh loaded =
      readMeshFile(writeTempFile("higher.vtk", higherOrderFile(cells, 5, 20 + 20 + 10 + 18 + 14 + 5, "25\n12\n24\n73\n81\n")));
  const Mesh& mesh = loaded.mesh;
  ASSERT_EQ(mesh.cellCount(), 5u);
  EXPECT_EQ(mesh.cellTypes[0], CellType::Hexahedron);
  EXPECT_EQ(mesh.cellTypes[1], CellType::Hexahedron);
  EXPECT_EQ(mesh.cellTypes[2], CellType::Tetra);
  EXPECT_EQ(mesh.cellTypes[3], CellType::Wedge);
  EXPECT_EQ(mesh.cellTypes[4], CellType::Pyramid);
  const std::vector<uint32_t> firstCorners(mesh.cellVertices(0).begin(), mesh.cellVertices(0).end());
  EXPECT_EQ(firstCorners, (std::vector<uint32_t>{0, 1, 4, 3, 9, 10, 13, 12}));
  EXPECT_EQ(loaded.stats.readAsCorners.at("VTK_QUADRATIC_HEXAHEDRON"), 1u);
  EXPECT_EQ(loaded.stats.readAsCorners.at("VTK_QUADRATIC_TETRA"), 1u);
  EXPECT_EQ(loaded.stats.readAsCorners.at("VTK_LAGRANGE_WEDGE"), 1u);
  EXPECT_EQ(loaded.stats.readAsCorners.at("VTK_BEZIER_PYRAMID"), 1u);
  EXPECT_EQ(loaded.stats.extraIds.at("hexahedron"), 1u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 0u);
  // Said where every render says what the reader changed.
  const std::string summary = geometrySummary(loaded, GeometryReport{});
  EXPECT_NE(summary.find("1 VTK_QUADRATIC_HEXAHEDRON read as corners"), std::string::npos) << summary;
  EXPECT_NE(summary.find("warning: 1 hexahedron cells list more ids than corners"), std::string::npos) << summary;
}

TEST(VtkLegacyBadInput, HigherOrderCellsNeedTheirCornersAndIdsInRange) {
  expectBad("fewcorners.vtk", higherOrderFile("7 0 1 4 3 9 10 13\n", 1, 8, "25\n"), "line",
            "VTK_QUADRATIC_HEXAHEDRON cell with 7 vertex ids (expected at least 8)");
  expectBad("extraid.vtk", higherOrderFile("10 3 4 6 12 0 1 2 5 7 99\n", 1, 11, "24\n"), "line",
            "vertex id 99 out of range");
}

// The real files of ../shared/data: counts as SOURCES.md gives them.
TEST(VtkLegacyData, Spx) {
  LoadedMesh loaded = readMeshFile(dataPath("spx_tet/spx.vtk"));
  EXPECT_EQ(loaded.mesh.pointCount(), 2896u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Tetra), 12936u);
  EXPECT_EQ(loaded.mesh.cellCount(), 12936u);
}

TEST(VtkLegacyData, UGridExSkipsLowerDimensionalCells) {
  LoadedMesh loaded = readMeshFile(dataPath("ugridex_mixed/uGridEx.vtk"));
  EXPECT_EQ(loaded.mesh.pointCount(), 27u);
  EXPECT_EQ(loaded.stats.fileCells, 12u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Tetra), 2u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 2u);
  EXPECT_EQ(loaded.stats.skippedTotal(), 8u);
  ASSERT_NE(loaded.mesh.findPointField("vectors"), nullptr);
}

TEST(VtkLegacyData, HexaAmr) {
  LoadedMesh loaded = readMeshFile(dataPath("hexa_amr/hexa.vtk"));
  EXPECT_EQ(loaded.mesh.pointCount(), 12167u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 10648u);
}

TEST(VtkLegacyData, OfficeBinaryStructuredGrid) {
  LoadedMesh loaded = readMeshFile(dataPath("office_sgrid/office.binary.vtk"));
  EXPECT_EQ(loaded.format, "vtk-legacy-binary");
  EXPECT_EQ(loaded.mesh.pointCount(), 8400u);
  EXPECT_EQ(loaded.mesh.countCells(CellType::Hexahedron), 7220u);
  const FieldArray* scalars = loaded.mesh.findPointField("scalars");
  ASSERT_NE(scalars, nullptr);
  double lo = 1e30, hi = -1e30;
  for (double v : scalars->values) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_NEAR(lo, -3.87, 0.005);
  EXPECT_NEAR(hi, 0.7186, 0.0001);
}

}  // namespace
}  // namespace cellproj
