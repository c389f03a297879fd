// The binary itself: exit codes and the one-line message on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

#include "support/files.h"

namespace {

struct Result {
  int exitCode;
  std::string out, err;
};

Result run(const std::string& arguments) {
  const std::string errFile = ::testing::TempDir() + "cellproj_stderr.txt";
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
}

}  // namespace
