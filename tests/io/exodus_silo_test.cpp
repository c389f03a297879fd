// Exodus II and SILO readers (issue 14): the counts ../shared/data/SOURCES.md
// gives for each file, time steps, fields, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "engine/core/error.h"
#include "engine/geom/geom.h"
#include "engine/io/readers.h"
#include "engine/mesh/topology.h"
#include "support/files.h"

namespace {

using cellproj::FieldArray;
using cellproj::InputError;
using cellproj::LoadedMesh;
using cellproj::ReadOptions;
using cellproj::testing::dataPath;

std::pair<double, double> range(const FieldArray& field, int component = 0) {
  double lo = INFINITY, hi = -INFINITY;
  for (size_t k = size_t(component); k < field.values.size(); k += size_t(field.components))
    if (std::isfinite(field.values[k])) lo = std::min(lo, field.values[k]), hi = std::max(hi, field.values[k]);
  return {lo, hi};
}

const FieldArray& field(const LoadedMesh& loaded, const char* name) {
  const FieldArray* f = loaded.mesh.findPointField(name);
  if (!f) throw std::runtime_error(std::string("no field ") + name + " (" + loaded.mesh.pointFieldNames() + ")");
  return *f;
}

size_t count(const LoadedMesh& loaded, cellproj::CellType type) { return loaded.mesh.countCells(type); }

using cellproj::CellType;

cellproj::GeometryReport geometry(const LoadedMesh& loaded) {
  const cellproj::FaceTopology topology = cellproj::buildFaceTopology(loaded.mesh);
  return cellproj::checkGeometry(loaded.mesh, topology, cellproj::CheckOptions{});
}

TEST(Exodus, DiskOutRefHasItsNodesHexahedraAndVariables) {
  const LoadedMesh loaded = cellproj::readMeshFile(dataPath("disk_out_ref_exodus/disk_out_ref.ex2"));
  EXPECT_EQ(loaded.format, "exodus");
  EXPECT_EQ(loaded.mesh.pointCount(), 8499u);
  EXPECT_EQ(count(loaded, CellType::Hexahedron), 7472u);
  EXPECT_EQ(loaded.mesh.cellCount(), 7472u);
  EXPECT_EQ(loaded.blocks, 1u);
  EXPECT_EQ(loaded.timeSteps, 1u);
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  // SOURCES.md: Temp 293.1-913.2, Pres 0.00679-0.0288; VX, VY, VZ also as the vector V.
  auto [tLo, tHi] = range(field(loaded, "Temp"));
  EXPECT_NEAR(tLo, 293.1, 0.1);
  EXPECT_NEAR(tHi, 913.2, 0.1);
  auto [pLo, pHi] = range(field(loaded, "Pres"));
  EXPECT_NEAR(pLo, 0.00679, 1e-5);
  EXPECT_NEAR(pHi, 0.0288, 1e-4);
  for (const char* name : {"AsH3", "GaMe3", "CH4", "H2", "VX", "VY", "VZ"}) EXPECT_NO_THROW(field(loaded, name)) << name;
  const FieldArray& v = field(loaded, "V");
  ASSERT_EQ(v.components, 3);
  const FieldArray& vy = field(loaded, "VY");
  for (size_t k = 0; k < loaded.mesh.pointCount(); k += 97) EXPECT_EQ(v.values[3 * k + 1], vy.values[k]);
  // Mildly non-planar: max 0.0144 by SOURCES.md's measure.
  EXPECT_GT(geometry(loaded).warp.max, 1e-3);
}

TEST(Exodus, EdgeFaceElemHasTwoBlocksTwoStepsAndAnElementVariable) {
  const std::string file = dataPath("edgefaceelem_exodus/edgeFaceElem.exii");
  const LoadedMesh last = cellproj::readMeshFile(file);
  EXPECT_EQ(last.mesh.pointCount(), 12u);
  EXPECT_EQ(count(last, CellType::Hexahedron), 2u);
  EXPECT_EQ(count(last, CellType::Tetra), 1u);
  EXPECT_EQ(last.blocks, 2u);
  EXPECT_EQ(last.timeSteps, 2u);
  EXPECT_EQ(last.timeStep, 1u);
  EXPECT_EQ(last.time, 2.0);
  auto [rhoLo, rhoHi] = range(field(last, "RHO"));
  EXPECT_EQ(rhoLo, 0.0);
  EXPECT_NEAR(rhoHi, 0.9, 1e-12);
  // EPSTRN is an element variable, averaged to the points (-8 to 8 per element).
  auto [eLo, eHi] = range(field(last, "EPSTRN"));
  EXPECT_GE(eLo, -8.0);
  EXPECT_LE(eHi, 8.0);
  // The first time step by index, and by counting back from the last.
  const LoadedMesh first = cellproj::readMeshFile(file, ReadOptions{0, ""});
  EXPECT_EQ(first.timeStep, 0u);
  EXPECT_EQ(first.time, 1.0);
  const LoadedMesh back = cellproj::readMeshFile(file, ReadOptions{-2, ""});
  EXPECT_EQ(back.time, 1.0);
  EXPECT_EQ(back.mesh.points, first.mesh.points);
  EXPECT_NE(field(first, "RHO").values, field(last, "RHO").values);
  try {
    cellproj::readMeshFile(file, ReadOptions{2, ""});
    ADD_FAILURE() << "time step 2 of 2 read";
  } catch (const InputError& error) {
    EXPECT_EQ(error.place(), "key mesh.time_step");
    EXPECT_NE(error.problem().find("0 to 1"), std::string::npos) << error.problem();
  }
}

TEST(Exodus, MeshFs8IsThreeBlocksOfWedgesInVtkOrder) {
  const LoadedMesh loaded = cellproj::readMeshFile(dataPath("mesh_fs8_exodus/mesh_fs8.exo"));
  EXPECT_EQ(loaded.mesh.pointCount(), 1000u);
  EXPECT_EQ(count(loaded, CellType::Wedge), 1344u);
  EXPECT_EQ(loaded.blocks, 3u);
  EXPECT_EQ(loaded.timeSteps, 0u);
  EXPECT_TRUE(loaded.mesh.pointFields.empty());
  // Exodus's wedges are mirrored into VTK's order, so none is reordered as left-handed.
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  EXPECT_EQ(geometry(loaded).invertedCells, 0u);
  EXPECT_THROW(cellproj::readMeshFile(dataPath("mesh_fs8_exodus/mesh_fs8.exo"), ReadOptions{3, ""}), InputError);
}

TEST(Silo, GlobeIsAZooOfFourShapesInVtkOrder) {
  const LoadedMesh loaded = cellproj::readMeshFile(dataPath("globe_silo/globe.silo"));
  EXPECT_EQ(loaded.format, "silo");
  EXPECT_EQ(loaded.mesh.pointCount(), 1093u);
  EXPECT_EQ(count(loaded, CellType::Tetra), 40u);
  EXPECT_EQ(count(loaded, CellType::Wedge), 200u);
  EXPECT_EQ(count(loaded, CellType::Pyramid), 160u);
  EXPECT_EQ(count(loaded, CellType::Hexahedron), 800u);
  // SILO's node orders turned into VTK's: nothing reordered, nothing inverted.
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  const cellproj::GeometryReport report = geometry(loaded);
  EXPECT_EQ(report.invertedCells, 0u);
  EXPECT_EQ(report.degenerateCells, 0u);
  EXPECT_LT(report.warp.max, 1e-5);  // planar hexahedra (2.5e-6)
  auto [uLo, uHi] = range(field(loaded, "u"));
  EXPECT_NEAR(uLo, -10.0, 1e-9);
  EXPECT_NEAR(uHi, 10.0, 1e-9);
  EXPECT_EQ(range(field(loaded, "w")), std::make_pair(0.0, 0.0));
  // Zone variables: t (0 to 1199 per zone) averaged to the points.
  auto [tLo, tHi] = range(field(loaded, "t"));
  EXPECT_GE(tLo, 0.0);
  EXPECT_LE(tHi, 1199.0);
  ASSERT_EQ(loaded.materials.size(), 1u);
  EXPECT_EQ(loaded.materials[0], "mat1 (1, 2, 3, 4)");
}

TEST(Silo, Z1pltHasTwelveStatesOfADeformingPlate) {
  const std::string file = dataPath("z1plt_silo/z1plt.silo");
  const LoadedMesh last = cellproj::readMeshFile(file);
  EXPECT_EQ(last.timeSteps, 12u);
  EXPECT_EQ(last.timeStep, 11u);
  EXPECT_NEAR(last.time, 5.748e-4, 1e-7);
  EXPECT_EQ(last.mesh.pointCount(), 821u);
  EXPECT_EQ(count(last, CellType::Hexahedron), 580u);
  auto [dLo, dHi] = range(field(last, "disp_mag"));
  EXPECT_EQ(dLo, 0.0);
  EXPECT_NEAR(dHi, 5.04, 0.01);
  for (const char* name : {"acc_mag", "vel_mag", "pressure", "stress_eff", "stress_eps"})
    EXPECT_NO_THROW(field(last, name)) << name;
  ASSERT_EQ(last.materials.size(), 1u);
  EXPECT_EQ(last.materials[0], "mat1 (1, 2, 3, 4, 5, 6)");
  // The paper's case: the faces warp as the plate deforms (SOURCES.md:
  // max 0.017 at state00, 0.047 at state11).
  const LoadedMesh first = cellproj::readMeshFile(file, ReadOptions{0, ""});
  EXPECT_EQ(first.timeStep, 0u);
  EXPECT_EQ(first.mesh.connectivity, last.mesh.connectivity);
  EXPECT_NE(first.mesh.points, last.mesh.points);
  const double warpFirst = geometry(first).warp.max, warpLast = geometry(last).warp.max;
  EXPECT_NEAR(warpFirst, 0.017, 0.002);
  EXPECT_NEAR(warpLast, 0.047, 0.002);
  EXPECT_THROW(cellproj::readMeshFile(file, ReadOptions{12, ""}), InputError);
  EXPECT_EQ(cellproj::readMeshFile(file, ReadOptions{-12, ""}).mesh.points, first.mesh.points);
}

TEST(Silo, Curv3dIsACurvilinearQuadMesh) {
  const LoadedMesh loaded = cellproj::readMeshFile(dataPath("curv3d_silo/curv3d.silo"));
  EXPECT_EQ(loaded.mesh.pointCount(), 31u * 41u * 31u);
  EXPECT_EQ(count(loaded, CellType::Hexahedron), 30u * 40u * 30u);
  EXPECT_EQ(geometry(loaded).invertedCells, 0u);
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  auto [tLo, tHi] = range(field(loaded, "t"));
  EXPECT_NEAR(tLo, 6.0, 0.5);
  EXPECT_NEAR(tHi, 5487.0, 1.0);
  // Zone variables d (2.035-4.956) and p, averaged to the points.
  auto [dLo, dHi] = range(field(loaded, "d"));
  EXPECT_GE(dLo, 2.0);
  EXPECT_LE(dHi, 4.96);
  EXPECT_NO_THROW(field(loaded, "p"));
  ASSERT_EQ(loaded.materials.size(), 1u);
}

// The first `bytes` of a data file, as a file of its own.
std::string truncated(const std::string& relative, size_t bytes, const std::string& name) {
  std::ifstream in(dataPath(relative), std::ios::binary);
  std::string contents((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  contents.resize(std::min(bytes, contents.size()));
  return cellproj::testing::writeTempFile(name, contents);
}

TEST(ExodusSiloBadInput, TruncatedFilesAreInputErrorsNamingThem) {
  // Cut in the header, and in the data, of each format: an InputError that
  // names the file, never a crash.
  const std::pair<const char*, size_t> cuts[] = {
      {"disk_out_ref_exodus/disk_out_ref.ex2", 200},   {"disk_out_ref_exodus/disk_out_ref.ex2", 300000},
      {"edgefaceelem_exodus/edgeFaceElem.exii", 9000}, {"globe_silo/globe.silo", 4000},
      {"globe_silo/globe.silo", 100000},               {"z1plt_silo/z1plt.silo", 300},
      {"z1plt_silo/z1plt.silo", 200000},
  };
  int k = 0;
  for (auto [file, bytes] : cuts) {
    const std::string name = std::filesystem::path(file).filename().string() + "." + std::to_string(k++);
    const std::string path = truncated(file, bytes, name);
    try {
      cellproj::readMeshFile(path);
      ADD_FAILURE() << file << " cut at " << bytes << " read";
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), path);
    }
  }
}

}  // namespace
