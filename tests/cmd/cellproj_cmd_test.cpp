// The binary itself: exit codes and the one-line message on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "support/files.h"

namespace {

struct Result {
  int exitCode;
  std::string out, err;
};

Result run(const std::string& arguments) {
  // One file per test: ctest runs tests in parallel.
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string errFile = ::testing::TempDir() + "cellproj_stderr_" + test->test_suite_name() + "_" + test->name() + ".txt";
  const std::string command = std::string(CELLPROJ_BINARY) + " " + arguments + " 2>" + errFile;
  Result result{-1, "", ""};
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer;
  size_t got;
  while ((got = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), got);
  const int status = pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  FILE* err = fopen(errFile.c_str(), "r");
  while (err && (got = fread(buffer.data(), 1, buffer.size(), err)) > 0) result.err.append(buffer.data(), got);
  if (err) fclose(err);
  return result;
}

int lineCount(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

TEST(CellprojCheck, DefaultSceneReportsNonPlanarFaces) {
  Result r = run("check " + std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("cells: 19000 (tetra 0, pyramid 0, wedge 0, hexahedron 19000)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("points: 21294"), std::string::npos);
  // Nearly every quad of the twisted shell is warped beyond 1e-3.
  const size_t at = r.out.find("quad faces: 59210");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("; 0 over", at), std::string::npos) << r.out;
}

TEST(CellprojCheck, RealFileCounts) {
  Result r = run("check " + cellproj::testing::dataPath("spx_tet/spx.vtk"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("points: 2896"), std::string::npos);
  EXPECT_NE(r.out.find("cells: 12936 (tetra 12936,"), std::string::npos);
}

void expectBadInput(const std::string& arguments, const std::string& message) {
  Result r = run(arguments);
  EXPECT_EQ(r.exitCode, 2) << arguments;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
}

TEST(CellprojBadInput, DamagedExodusAndSiloFilesAreNamed) {
  // The magic number of each, and nothing the library can open: one line
  // naming the file (the libraries print nothing of their own).
  const std::string header(64, '\0');
  expectBadInput("check " + cellproj::testing::writeTempFile("bad.exo", "CDF\x01" + header),
                 "not an Exodus II file libexodusII can open");
  expectBadInput("check " + cellproj::testing::writeTempFile("bad.h5", "\x89HDF\r\n\x1a\n" + header),
                 "an HDF5 file libsilo cannot open");
  expectBadInput("check " + cellproj::testing::writeTempFile("bad.pdb", "!<<PDB:II>>!" + header),
                 "not a SILO file libsilo can open");
  // A time step the file does not have.
  expectBadInput("check " + cellproj::testing::dataPath("z1plt_silo/z1plt.silo") + " --time-step 12",
                 "time step 12 of 12 (0 to 11, or negative from the last)");
}

TEST(CellprojBadInput, MissingFile) { expectBadInput("check /nonexistent/mesh.vtk", "/nonexistent/mesh.vtk: cannot open"); }

TEST(CellprojBadInput, TruncatedFile) {
  const std::string path = cellproj::testing::writeTempFile(
      "t.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0 1 1\n");
  expectBadInput("check " + path, path + ": line 5: file ends early: POINTS needs 9 values");
}

TEST(CellprojBadInput, OutOfRangeId) {
  const std::string path = cellproj::testing::writeTempFile(
      "r.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n"
               "CELLS 1 5\n4 0 1 2 4\nCELL_TYPES 1\n10\n");
  expectBadInput("check " + path, path + ": line 8: vertex id 4 out of range [0, 4)");
}

TEST(CellprojBadInput, UnknownCellType) {
  const std::string path = cellproj::testing::writeTempFile(
      "u.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n"
               "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n99\n");
  expectBadInput("check " + path, path + ": line 10: unknown cell type 99");
}

TEST(CellprojBadInput, NanCoordinate) {
  const std::string path = cellproj::testing::writeTempFile(
      "n.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 nan\n"
               "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n");
  expectBadInput("check " + path, "point 3 has a non-finite coordinate");
}

TEST(CellprojBadInput, SceneUnknownKeyAndBadCommandLine) {
  const std::string path = cellproj::testing::writeTempFile("s.toml", "[mesh]\ngenerator = \"box\"\ncolour = 1\n");
  expectBadInput("check " + path, path + ": line 3: key mesh.colour: unknown key");
  expectBadInput("check", "check needs a MESH or SCENE.toml");
  expectBadInput("frobnicate", "unknown command 'frobnicate'");
  const std::string holes = cellproj::testing::writeTempFile(
      "holes.toml", "[mesh]\ngenerator = \"box\"\n[mesh.params]\ncells = [2, 2, 2]\nholes = [[0, 0, 0, 9, 1, 1]]\n");
  expectBadInput("check " + holes,
                 holes + ": line 5: key mesh.params.holes: hole [0, 0, 0, 9, 1, 1] is not a non-empty block of the 2 x 2 x 2 cells");
}

}  // namespace

#include "engine/io/image_io.h"

namespace {

TEST(CellprojRender, ReferenceOfABoxMatchesTheClosedForm) {
  // A 2x2x1 box seen orthographically along -z with constant tau 2: every
  // pixel inside sees thickness 1, so alpha = 1 - exp(-2) exactly.
  const std::string scene = cellproj::testing::writeTempFile("box.toml", R"([mesh]
generator = "box"
[mesh.params]
cells = [2, 2, 1]
size = [2.0, 2.0, 1.0]
[transfer]
points = [[0.0, 1.0, 1.0, 1.0, 2.0], [1.0, 1.0, 1.0, 1.0, 2.0]]
[camera]
projection = "ortho"
ortho_height = 1.0
eye = [1.0, 1.0, 5.0]
look_at = [1.0, 1.0, 0.0]
up = [0.0, 1.0, 0.0]
width = 16
height = 16
)");
  const std::string out = ::testing::TempDir() + "cellproj_render_box.exr";
  Result r = run("render " + scene + " --reference linear --threads 2 -o " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const cellproj::Image image = cellproj::readImage(out);
  ASSERT_EQ(image.width, 16);
  for (const glm::vec4& p : image.pixels) {
    EXPECT_NEAR(p.a, 1 - std::exp(-2.0), 1e-6);
    EXPECT_NEAR(p.r, p.a, 1e-6);  // white, premultiplied
  }
  // The GPU's image against it (--compare): exact here (constant optics,
  // axis-aligned orthographic view), within float rounding.
  r = run("render " + scene + " -o " + ::testing::TempDir() + "cellproj_render_box_gpu.exr --compare " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const size_t at = r.out.find("compare " + out + ": mean ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(at + out.size() + 15)), 1e-6) << r.out;
  EXPECT_NE(r.out.find("0.00% of pixels over 1/255"), std::string::npos) << r.out;
  expectBadInput("render " + scene + " -o /tmp/x.png --compare /tmp/x.png",
                 "/tmp/x.png: --compare: the reference image must be an .exr (linear, premultiplied)");
}

TEST(CellprojRender, DefaultSceneSmall) {
  const std::string out = ::testing::TempDir() + "cellproj_render_shell.png";
  Result r = run("render " + std::string(CELLPROJ_SOURCE_DIR) +
                 "/scenes/twisted_shell.toml --reference --set camera.width=64 --set camera.height=48 -o " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const cellproj::Image image = cellproj::readImage(out);
  EXPECT_EQ(image.width, 64);
  // The shell fills the middle of the view, not the corners.
  EXPECT_GT(image.at(32, 24).r + image.at(32, 24).g + image.at(32, 24).b, 0.1f);
  EXPECT_LT(image.at(0, 0).r + image.at(0, 0).g + image.at(0, 0).b, 1e-6f);
}

TEST(CellprojRender, BadCommandLines) {
  const std::string scene = std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml";
  expectBadInput("render " + scene, "render needs -o OUT.png or OUT.exr");
  expectBadInput("render " + scene + " --reference cubic -o /tmp/x.png", "unknown truth (linear or trilinear)");
  expectBadInput("render " + scene + " --reference linear -o /tmp/x.jpg", "output must end in .exr or .png");
  expectBadInput("render " + scene + " --set render.sort=bogus --reference -o /tmp/x.png", "unknown value 'bogus'");
  expectBadInput("render " + scene + " --device no-such-device -o /tmp/x.png",
                 "--device: no usable Vulkan device matches \"no-such-device\"");
  expectBadInput("bench " + scene + " --frames 0", "--frames needs 1 to 100000");
  expectBadInput("bench " + scene + " --threads 0", "--threads needs 1 to 256");
}

// The first line of `check`'s report that starts with `prefix`, or "".
std::string reportLine(const std::string& report, const std::string& prefix) {
  const std::string text = "\n" + report;
  const size_t at = text.find("\n" + prefix);
  return at == std::string::npos ? "" : text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

TEST(CellprojExport, TheSceneMeshReadsBackWithItsCellsAndField) {
  const std::string scene = std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml";
  const std::string whole = ::testing::TempDir() + "cellproj_export_shell.vtk";
  const std::string tets = ::testing::TempDir() + "cellproj_export_shell_tets.vtk";
  ASSERT_EQ(run("export " + scene + " -o " + whole).exitCode, 0);
  ASSERT_EQ(run("export " + scene + " --tets -o " + tets).exitCode, 0);
  const Result original = run("check " + scene);
  const Result wholeBack = run("check " + whole);
  const Result tetsBack = run("check " + tets);
  ASSERT_EQ(wholeBack.exitCode, 0) << wholeBack.err;
  ASSERT_EQ(tetsBack.exitCode, 0) << tetsBack.err;
  EXPECT_EQ(reportLine(wholeBack.out, "cells: "), "cells: 19000 (tetra 0, pyramid 0, wedge 0, hexahedron 19000)");
  EXPECT_EQ(reportLine(tetsBack.out, "cells: "), "cells: 114000 (tetra 114000, pyramid 0, wedge 0, hexahedron 0)");
  EXPECT_EQ(reportLine(wholeBack.out, "points: "), "points: 21294");
  EXPECT_EQ(reportLine(tetsBack.out, "points: "), "points: 21294");
  // The field as the scene's, in full double precision.
  const std::string field = reportLine(original.out, "field 's'");
  ASSERT_FALSE(field.empty()) << original.out;
  EXPECT_EQ(reportLine(wholeBack.out, "field 's'"), field);
  EXPECT_EQ(reportLine(tetsBack.out, "field 's'"), field);
  // The same shape: the tetrahedra fill the hexahedra, so the bounds agree.
  EXPECT_EQ(reportLine(tetsBack.out, "bounds: "), reportLine(original.out, "bounds: "));
  // The sidecar carries the scene's camera and its six transfer points.
  FILE* sidecar = fopen((whole + ".json").c_str(), "r");
  ASSERT_NE(sidecar, nullptr);
  std::string json(4096, '\0');
  json.resize(fread(json.data(), 1, json.size(), sidecar));
  fclose(sidecar);
  EXPECT_NE(json.find("\"eye\": [8.5216999999999992, 3.1341999999999999, 3.9403999999999999]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"width\": 641, \"height\": 465"), std::string::npos) << json;
  const size_t transfer = json.find("\"transfer\": [");
  ASSERT_NE(transfer, std::string::npos);
  EXPECT_EQ(std::count(json.begin() + long(transfer), json.end(), '['), 7) << json;
}

TEST(CellprojExport, VtkPeerDrawsTheExportedBox) {
  // tools/vtk_peer.py on what export wrote: VTK's ray caster reads the
  // tetrahedra and the sidecar, and draws the box in the middle of the
  // view. Needs python3-vtk9 (./bootstrap.sh --peers), which CI does not
  // install: skipped there.
  if (std::system("/usr/bin/python3 -c 'import vtk' >/dev/null 2>&1") != 0) GTEST_SKIP() << "python3-vtk9 absent";
  const std::string mesh = ::testing::TempDir() + "cellproj_export_box.vtk";
  const std::string image = ::testing::TempDir() + "cellproj_vtk_peer_box.png";
  ASSERT_EQ(run("export " + std::string(CELLPROJ_SOURCE_DIR) +
                "/scenes/box_linear.toml --tets --set camera.width=64 --set camera.height=48 -o " + mesh)
                .exitCode,
            0);
  const std::string command = std::string(CELLPROJ_SOURCE_DIR) + "/tools/vtk_peer.py " + mesh + " --frames 2 -o " +
                              image + " 2>/dev/null";
  std::string json;
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::array<char, 4096> buffer;
  size_t got;
  while ((got = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) json.append(buffer.data(), got);
  ASSERT_EQ(pclose(pipe), 0) << json;
  EXPECT_NE(json.find("\"cells\": 384"), std::string::npos) << json;  // 64 hexahedra, 6 tetrahedra each
  EXPECT_NE(json.find("\"frame_ms\": ["), std::string::npos) << json;
  const cellproj::Image drawn = cellproj::readImage(image);
  ASSERT_EQ(drawn.width, 64);
  ASSERT_EQ(drawn.height, 48);
  EXPECT_GT(drawn.at(32, 24).r + drawn.at(32, 24).g + drawn.at(32, 24).b, 0.05f);
  EXPECT_LT(drawn.at(0, 0).r + drawn.at(0, 0).g + drawn.at(0, 0).b, 1e-6f);
}

TEST(CellprojExport, BadCommandLines) {
  const std::string scene = std::string(CELLPROJ_SOURCE_DIR) + "/scenes/twisted_shell.toml";
  expectBadInput("export " + scene, "needs SCENE.toml and -o OUT.vtk");
  expectBadInput("export " + scene + " -o /nonexistent/x.vtk", "/nonexistent/x.vtk: -o: cannot be written");
  expectBadInput("export " + scene + " --tetrahedra -o /tmp/x.vtk", "unknown option '--tetrahedra'");
  expectBadInput("export " + scene + " -o", "-o needs a value");
  expectBadInput("export " + scene + " -o /tmp/x.vtu", "must end in .vtk");
  expectBadInput("export " + scene + " " + scene + " -o /tmp/x.vtk", "unexpected argument");
}

// The number `key` of bench's JSON, the first in document order at any
// depth ("hex_by_class" is in "cells_by_shader"), or -1 with a failure
// when there is none.
bool findNumber(const nlohmann::ordered_json& node, const std::string& key, double* out) {
  if (!node.is_object()) return false;
  for (const auto& [name, value] : node.items()) {
    if (name == key && value.is_number()) {
      *out = value.get<double>();
      return true;
    }
    if (findNumber(value, key, out)) return true;
  }
  return false;
}

double jsonNumber(const std::string& json, const std::string& key) {
  const nlohmann::ordered_json parsed = nlohmann::ordered_json::parse(json, nullptr, false);
  EXPECT_FALSE(parsed.is_discarded()) << json;
  double value = -1.0;
  const bool found = findNumber(parsed, key, &value);
  EXPECT_TRUE(found) << key << " in " << json;
  return value;
}

TEST(CellprojBench, ThreeSticksReportACycleAndStillDraw) {
  // scenes/three_sticks.toml: each stick lies over the next and no face
  // joins them, so only sxmpvo's per-pixel lists see the order, and it is
  // a cycle: reported, broken, and the frame drawn.
  const std::string scene = std::string(CELLPROJ_SOURCE_DIR) + "/scenes/three_sticks.toml";
  Result r = run("bench " + scene + " --frames 2 --threads 2 --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto number = [&](const std::string& key) { return jsonNumber(r.out, key); };
  EXPECT_EQ(number("threads"), 2.0);
  EXPECT_GE(number("cycles_broken"), 1.0);
  EXPECT_EQ(number("gap_edges"), 3.0);  // one per crossing
  EXPECT_EQ(number("sort_edges"), 3.0);
  // The three sticks are sorted and drawn; a stick no overlay class takes
  // is drawn as its split's tetrahedra.
  EXPECT_EQ(number("sorted_cells"), 3.0);
  EXPECT_GE(number("drawn_cells"), 3.0);
  const std::string out = ::testing::TempDir() + "cellproj_three_sticks.exr";
  r = run("render " + scene + " -o " + out);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const cellproj::Image image = cellproj::readImage(out);
  // A crossing (the horizontal stick's left end under the left stick) is
  // drawn, the middle of the triangle is not.
  const glm::vec4 crossing = image.at(40, 124), middle = image.at(100, 110);
  EXPECT_GT(crossing.a, 0.3f);
  EXPECT_LT(middle.a, 1e-6f);
}

TEST(CellprojBench, BoxHexahedraAreProjectedByClass) {
  // scenes/box_linear.toml: 64 planar hexahedra seen obliquely, three
  // front faces at a corner each: all on project_hex.comp, none on the
  // general overlay.
  const std::string scene = std::string(CELLPROJ_SOURCE_DIR) + "/scenes/box_linear.toml";
  Result r = run("bench " + scene + " --frames 1 --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto number = [&](const std::string& key) { return jsonNumber(r.out, key); };
  EXPECT_EQ(number("drawn_cells"), 64.0);
  EXPECT_EQ(number("hex_by_class"), 64.0);
  EXPECT_EQ(number("general"), 0.0);
  EXPECT_EQ(number("tetra"), 0.0);
}

}  // namespace

namespace {

// `cellproj check` on every VTK legacy, VTK XML and PLOT3D file of
// ../shared/data: the point and cell counts SOURCES.md gives.
struct DataFile {
  const char* arguments;  // relative to the data dir; "--solution" paths too
  const char* points;
  const char* fileCells;
};

TEST(CellprojCheck, EveryDataFileReportsSourcesCounts) {
  const std::string data = std::string(CELLPROJ_DATA_DIR) + "/";
  const DataFile files[] = {
      {"combustor_plot3d/combxyz.bin --solution DATA/combustor_plot3d/combq.bin", "points: 47025", "file cells: 43008"},
      {"bluntfin_plot3d/bluntfinxyz.bin --solution DATA/bluntfin_plot3d/bluntfinq.bin", "points: 40960",
       "file cells: 37479"},
      {"bluntfin_multiblock_plot3d/multi-bin.xyz --solution DATA/bluntfin_multiblock_plot3d/multi-bin.q",
       "points: 2304", "file cells: 1694"},
      {"spx_tet/spx.vtk", "points: 2896", "file cells: 12936"},
      {"ugridex_mixed/uGridEx.vtk", "points: 27", "file cells: 12"},
      {"hexa_amr/hexa.vtk", "points: 12167", "file cells: 10648"},
      {"office_sgrid/office.binary.vtk", "points: 8400", "file cells: 7220"},
      {"fire_ug/fire_ug.vtu", "points: 12323", "file cells: 10462"},
      {"unisim_ii_d/UNISIM-II-D.vtu", "points: 58433", "file cells: 47610"},
  };
  for (const DataFile& file : files) {
    std::string arguments = file.arguments;
    for (size_t at; (at = arguments.find("DATA/")) != std::string::npos;) arguments.replace(at, 5, data);
    Result r = run("check --cheap " + data + arguments);
    EXPECT_EQ(r.exitCode, 0) << file.arguments << ": " << r.err;
    EXPECT_NE(r.out.find(std::string(file.points) + "\n"), std::string::npos) << file.arguments << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string(file.fileCells) + "\n"), std::string::npos) << file.arguments << "\n" << r.out;
  }
}

}  // namespace

namespace regress {

// The box of scenes/box_linear.toml at 64x48 with the given [render] and
// [regress] tables.
std::string boxScene(const std::string& render, const std::string& regress) {
  return "version = 1\n[mesh]\ngenerator = \"box\"\n[mesh.params]\ncells = [3, 3, 3]\ngradient = [0.3, -0.4, 0.8]\n"
         "[transfer]\npoints = [[-0.4, 0.1, 0.2, 0.9, 0.5], [0.3, 0.9, 0.9, 0.9, 2.5], [1.2, 0.9, 0.1, 0.1, 6.0]]\n"
         "[camera]\neye = [2.6, -1.9, 2.2]\nlook_at = [0.5, 0.5, 0.5]\nup = [0.0, 0.0, 1.0]\nwidth = 64\nheight = 48\n"
         "[render]\n" + render + "\n[regress]\n" + regress + "\n";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(CellprojRegress, ABoundTheMethodCannotMeetFailsWithAReport) {
  // issue 13: `average` held to a mean of 1e-6 fails (exit 1, named on
  // stderr, FAIL in the report); pixel-exact in the same run passes.
  const std::string dir = ::testing::TempDir() + "regress_fail";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/scenes");
  std::ofstream(dir + "/scenes/average.toml")
      << boxScene("color = \"average\"\nsort = \"sxmpvo\"", "truth = \"linear\"\nmean = 1e-6");
  std::ofstream(dir + "/scenes/exact.toml")
      << boxScene("color = \"pixel-exact\"\nsort = \"sxmpvo\"", "truth = \"linear\"\nmean = 1e-5\nmax = 0.00392");
  // A diagnostic it never prints: fails too.
  std::ofstream(dir + "/scenes/silent.toml")
      << boxScene("color = \"pixel-exact\"\nsort = \"sxmpvo\"", "expect_message = \"exterior is not convex\"");
  // No [regress] table: skipped in a directory.
  std::ofstream(dir + "/scenes/not_held.toml") << "version = 1\n[mesh]\ngenerator = \"box\"\n";
  const Result r = run("regress " + dir + "/scenes --out " + dir + "/report --cache " + dir + "/cache");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("2 of 3 failed: average, silent"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("FAIL average: mean"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pass exact:"), std::string::npos) << r.out;
  const std::string html = slurp(dir + "/report/report.html");
  EXPECT_NE(html.find("1 of 3 passed"), std::string::npos);
  EXPECT_NE(html.find("expected a message with 'exterior is not convex'"), std::string::npos)
      << "the failure is named";
  EXPECT_NE(html.find("FAIL"), std::string::npos);
  for (const char* image : {"actual", "reference", "difference"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/report/average/" + image + ".png")) << image;
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/report/exact/" + image + ".png")) << image;
  }
  const nlohmann::json report = nlohmann::json::parse(slurp(dir + "/report/report.json"), nullptr, false);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["passed"], 1);
  EXPECT_EQ(report["failed"], 2);
  ASSERT_EQ(report["scenes"].size(), 3u);
  EXPECT_EQ(report["scenes"][0]["name"], "average");
  EXPECT_EQ(report["scenes"][0]["passed"], false);
  EXPECT_EQ(report["scenes"][0]["frame"]["color"], "average");  // the frame report (engine/render/frame_report.h)
  EXPECT_TRUE(report["scenes"][0]["bounds"]["max"].is_null());  // not held
  // The scenes have the same mesh, camera and truth: one reference, made
  // once and then read from the cache (its file is not written again).
  std::vector<std::filesystem::path> cached;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/cache")) cached.push_back(entry.path());
  ASSERT_EQ(cached.size(), 1u);
  const auto written = std::filesystem::last_write_time(cached[0]);
  const Result again = run("regress " + dir + "/scenes/exact.toml --out " + dir + "/report2 --cache " + dir + "/cache");
  EXPECT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(std::filesystem::last_write_time(cached[0]), written);
  EXPECT_NE(slurp(dir + "/report2/report.html").find("from the cache"), std::string::npos);
}

TEST(CellprojRegress, BadInputIsExitTwo) {
  const std::string none = cellproj::testing::writeTempFile("none.toml", "version = 1\n[mesh]\ngenerator = \"box\"\n");
  expectBadInput("regress " + none, "no [regress] table");
  const std::string truth = cellproj::testing::writeTempFile("truth.toml", boxScene("", "truth = \"cubic\""));
  expectBadInput("regress " + truth, "key regress.truth");
  const std::string over = cellproj::testing::writeTempFile("over.toml", boxScene("", "over = 2"));
  expectBadInput("regress " + over, "over is a share of the pixels, at most 1");
  const std::string size = cellproj::testing::writeTempFile("size.toml", boxScene("", "size = [0, 10]"));
  expectBadInput("regress " + size, "width and height must be in [1, 16384]");
  const std::string key = cellproj::testing::writeTempFile("key.toml", boxScene("", "mean = 1e-3\nmaximum = 0.1"));
  expectBadInput("regress " + key, "key regress.maximum: unknown key");
  const std::string orbit = cellproj::testing::writeTempFile("orbit.toml", boxScene("", "orbit = 2"));
  expectBadInput("regress " + orbit, "an orbit needs at least 3 frames");
  expectBadInput("regress /nonexistent/scenes", "/nonexistent/scenes: no such scene file or directory");
  expectBadInput("regress " + none + " --jobs 0", "--jobs needs 1 to 64");
}

}  // namespace regress

TEST(CellprojSweep, EveryCombinationIsARowScoredAndCharted) {
  // issue 13: every implemented (subdivide, sort, color), with `cycles =
  // break` where it matters (problem and faces with a graph sort): 4 x 4 x
  // 6 + 2 x 3 x 6 = 132 rows (color = auto at the scene's max_error), and
  // subdivide = auto with color = auto for each sort (4 + 3 break): 139, each with its time, floor and error against
  // both truths; the chart drawn by tools/sweep_chart.py.
  const std::string scene = cellproj::testing::writeTempFile(
      "box.toml", regress::boxScene("", "").substr(0, regress::boxScene("", "").find("[regress]")));
  const std::string dir = ::testing::TempDir() + "sweep_box";
  std::filesystem::remove_all(dir);
  const Result r =
      run("sweep " + scene + " -o " + dir + " --frames 1 --peers --set camera.width=40 --set camera.height=30");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json sweep = nlohmann::json::parse(regress::slurp(dir + "/sweep.json"), nullptr, false);
  ASSERT_TRUE(sweep.is_object());
  ASSERT_EQ(sweep["rows"].size(), 139u);
  // --peers: VTK's three mappers where python3-vtk9 is installed
  // (./bootstrap.sh --peers), scored as the rows are; else said, and none.
  const bool haveVtk = std::system("/usr/bin/python3 -c 'import vtk' > /dev/null 2>&1") == 0;
  if (haveVtk) {
    ASSERT_EQ(sweep["peers"].size(), 3u) << r.err;
    for (const nlohmann::json& peer : sweep["peers"]) {
      EXPECT_GT(peer["total_ms"].get<double>(), 0.0) << peer["label"];
      // The box's field is linear: a mapper that drew it at all is within
      // a few per cent; one that drew nothing is off by the box's colour.
      EXPECT_LT(peer["error"]["linear"]["mean"].get<double>(), 0.05) << peer["label"];
      EXPECT_GT(peer["error"]["linear"]["mean"].get<double>(), 0.0) << peer["label"];
    }
  } else {
    EXPECT_EQ(sweep["peers"].size(), 0u);
    EXPECT_NE(r.err.find("python3-vtk9 is not installed"), std::string::npos) << r.err;
  }
  const std::string csv = regress::slurp(dir + "/sweep.csv");
  EXPECT_EQ(lineCount(csv), 140 + (haveVtk ? 3 : 0)) << csv;
  double worstExact = 0, bestAverage = 1;
  for (const nlohmann::json& row : sweep["rows"]) {
    EXPECT_GT(row["total_ms"].get<double>(), 0.0) << row["label"];
    EXPECT_GT(row["floor_ms"].get<double>(), 0.0) << row["label"];
    const double mean = row["error"]["linear"]["mean"].get<double>();
    EXPECT_LE(row["error"]["linear"]["p99"].get<double>(), row["error"]["linear"]["max"].get<double>());
    if (row["color"] == "pixel-exact") worstExact = std::max(worstExact, mean);
    if (row["color"] == "average") bestAverage = std::min(bestAverage, mean);
  }
  // The box's faces are planar and its field linear: pixel-exact is the
  // linear truth whatever the subdivision and order; average is not.
  EXPECT_LT(worstExact, 1e-5);
  EXPECT_GT(bestAverage, 100 * worstExact);
  const std::string chart = regress::slurp(dir + "/chart.png");
  ASSERT_GT(chart.size(), 8u);
  EXPECT_EQ(chart.substr(1, 3), "PNG");
}

namespace {

// The share of an image's pixels that show anything (a channel above
// 1/255 over the black background).
double coverage(const cellproj::Image& image) {
  size_t covered = 0;
  for (const glm::vec4& p : image.pixels) covered += std::max({p.r, p.g, p.b}) > 1.0f / 255.0f;
  return double(covered) / double(image.pixels.size());
}

TEST(CellprojOpen, EveryReadableDataFileShowsTheMesh) {
  // issue 14: a file opens without a scene (ParaView's reset camera and
  // Cool to Warm over the first point field, cellproj::defaultSceneText)
  // and shows the mesh: more than 5 % of the pixels covered. Every file of
  // ../shared/data but SOURCES.md (a PLOT3D grid finds its solution beside
  // it, a solution its grid; a file without a field, mesh_fs8, is coloured
  // by height).
  for (const char* file : {"spx_tet/spx.vtk", "ugridex_mixed/uGridEx.vtk", "hexa_amr/hexa.vtk", "fire_ug/fire_ug.vtu",
                           "unisim_ii_d/UNISIM-II-D.vtu", "office_sgrid/office.binary.vtk",
                           "disk_out_ref_exodus/disk_out_ref.ex2", "edgefaceelem_exodus/edgeFaceElem.exii",
                           "mesh_fs8_exodus/mesh_fs8.exo", "globe_silo/globe.silo", "z1plt_silo/z1plt.silo",
                           "curv3d_silo/curv3d.silo", "combustor_plot3d/combxyz.bin", "bluntfin_plot3d/bluntfinxyz.bin",
                           "bluntfin_multiblock_plot3d/multi-bin.xyz", "combustor_plot3d/combq.bin",
                           "bluntfin_plot3d/bluntfinq.bin", "bluntfin_multiblock_plot3d/multi-bin.q"}) {
    const std::string out = ::testing::TempDir() + "open_" + std::filesystem::path(file).filename().string() + ".png";
    const Result r = run("render " + cellproj::testing::dataPath(file) + " -o " + out +
                         " --set camera.width=80 --set camera.height=60");
    ASSERT_EQ(r.exitCode, 0) << file << ": " << r.err;
    EXPECT_GT(coverage(cellproj::readImage(out)), 0.05) << file;
  }
}

TEST(CellprojOpen, CellDataConstantIsExactOnTheGlobe) {
  // mesh.cell_data = "constant" on globe.silo's zone variable t: each cell
  // one colour and extinction, which thick-exact integrates exactly, so the
  // GPU path meets the linear reference (1.7e-7 measured); averaged to the
  // points the image differs.
  const std::string scene = cellproj::testing::writeTempFile(
      "globe_constant.toml",
      "version = 1\n[mesh]\nfile = '" + cellproj::testing::dataPath("globe_silo/globe.silo") +
          "'\nfield = 't'\ncell_data = 'constant'\n[transfer]\npoints = [[0, 0.2, 0.3, 1, 0], [1199, 1, 0.2, 0, 0.5]]\n"
          "[camera]\neye = [30.0, 20.0, 40.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 30.0\n"
          "width = 96\nheight = 72\n");
  const std::string dir = ::testing::TempDir();
  ASSERT_EQ(run("render " + scene + " --reference -o " + dir + "globe_c_ref.exr").exitCode, 0);
  ASSERT_EQ(run("render " + scene + " -o " + dir + "globe_c.exr").exitCode, 0);
  ASSERT_EQ(run("render " + scene + " -o " + dir + "globe_p.exr --set mesh.cell_data=points").exitCode, 0);
  const cellproj::Image ref = cellproj::readImage(dir + "globe_c_ref.exr");
  const cellproj::ImageErrors constant = cellproj::compareImages(cellproj::readImage(dir + "globe_c.exr"), ref);
  EXPECT_LT(constant.mean, 1e-5);
  EXPECT_LT(constant.max, 1.0 / 255.0);
  EXPECT_GT(cellproj::compareImages(cellproj::readImage(dir + "globe_p.exr"), ref).mean, 1e-3);
}

TEST(CellprojOpen, SceneWritesWhatRenderOpens) {
  // `cellproj scene FILE > s.toml` is the scene render made of the file:
  // saved anywhere (the mesh by its absolute path), it renders the same.
  const std::string file = cellproj::testing::dataPath("spx_tet/spx.vtk");
  const Result scene = run("scene " + file);
  ASSERT_EQ(scene.exitCode, 0) << scene.err;
  EXPECT_NE(scene.out.find("field = 'scalars'"), std::string::npos) << scene.out;
  const std::string saved = cellproj::testing::writeTempFile("opened.toml", scene.out);
  const std::string a = ::testing::TempDir() + "opened_scene.exr", b = ::testing::TempDir() + "opened_file.exr";
  ASSERT_EQ(run("render " + saved + " -o " + a + " --set camera.width=64 --set camera.height=48").exitCode, 0);
  ASSERT_EQ(run("render " + file + " -o " + b + " --set camera.width=64 --set camera.height=48").exitCode, 0);
  const cellproj::Image fromScene = cellproj::readImage(a), fromFile = cellproj::readImage(b);
  EXPECT_EQ(cellproj::compareImages(fromScene, fromFile).max, 0.0);
  EXPECT_GT(coverage(fromFile), 0.05);
  // --field picks another; a field the file lacks is bad input naming it.
  expectBadInput("scene " + file + " --field pressure", "no field 'pressure' (it has: scalars)");
  expectBadInput("render " + file + " -o " + b + " --field pressure", "no field 'pressure'");
  expectBadInput("scene", "scene needs a mesh file");
}

}  // namespace
