// Exodus II and SILO readers (issue 14): the counts ../shared/data/SOURCES.md
// gives for each file, time steps, fields, and bad input.
#include <gtest/gtest.h>
#include <exodusII.h>
#include <silo.h>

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

// Corners of a unit cell of each zoo type in VTK's order, offset along x.
std::vector<std::array<double, 3>> zooCorners(CellType type, double x0) {
  std::vector<std::array<double, 3>> c;
  switch (type) {
    case CellType::Tetra: c = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}; break;
    case CellType::Pyramid: c = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}}; break;
    case CellType::Wedge: c = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}}; break;
    case CellType::Hexahedron:
      c = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
      break;
  }
  for (auto& p : c) p[0] += x0;
  return c;
}

TEST(Exodus, HigherOrderBlocksAreTheirCornersAndATruthTableLeavesBlocksOut) {
  // One element each of HEX20, TETRA10, WEDGE15 and PYRAMID13, written with
  // libexodusII: the corners first (Exodus's order: VTK's, the wedge's
  // triangles the other way round), then mid-edge nodes. A nodal variable
  // over two time steps, and an element variable the truth table gives
  // only the first two blocks.
  struct Block {
    const char* topology;
    CellType type;
    int nodes;
  };
  const Block blocks[] = {{"HEX20", CellType::Hexahedron, 20},
                          {"TETRA10", CellType::Tetra, 10},
                          {"WEDGE15", CellType::Wedge, 15},
                          {"PYRAMID13", CellType::Pyramid, 13}};
  std::vector<double> x, y, z;
  std::vector<std::vector<int>> connectivity;
  for (int b = 0; b < 4; ++b) {
    std::vector<std::array<double, 3>> corners = zooCorners(blocks[b].type, 2.0 * b);
    if (blocks[b].type == CellType::Wedge) corners = {corners[0], corners[2], corners[1], corners[3], corners[5], corners[4]};
    std::vector<int> conn;
    for (const auto& c : corners) {
      x.push_back(c[0]), y.push_back(c[1]), z.push_back(c[2]);
      conn.push_back(int(x.size()));  // 1-based
    }
    // Mid-edge nodes: points of their own (where they are does not matter).
    while (int(conn.size()) < blocks[b].nodes) {
      x.push_back(2.0 * b + 0.5), y.push_back(0.5), z.push_back(0.25);
      conn.push_back(int(x.size()));
    }
    connectivity.push_back(conn);
  }
  const std::string path = ::testing::TempDir() + "higher_order.exo";
  int cpu = 8, io = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER, &cpu, &io);
  ASSERT_GE(id, 0);
  ASSERT_GE(ex_put_init(id, "higher order", 3, int64_t(x.size()), 4, 4, 0, 0), 0);
  ASSERT_GE(ex_put_coord(id, x.data(), y.data(), z.data()), 0);
  for (int b = 0; b < 4; ++b) {
    ASSERT_GE(ex_put_block(id, EX_ELEM_BLOCK, 10 + b, blocks[b].topology, 1, blocks[b].nodes, 0, 0, 0), 0);
    ASSERT_GE(ex_put_conn(id, EX_ELEM_BLOCK, 10 + b, connectivity[size_t(b)].data(), nullptr, nullptr), 0);
  }
  char nodal[] = "T", element[] = "STRESS";
  char* nodalNames[] = {nodal};
  char* elementNames[] = {element};
  ASSERT_GE(ex_put_variable_param(id, EX_NODAL, 1), 0);
  ASSERT_GE(ex_put_variable_names(id, EX_NODAL, 1, nodalNames), 0);
  ASSERT_GE(ex_put_variable_param(id, EX_ELEM_BLOCK, 1), 0);
  ASSERT_GE(ex_put_variable_names(id, EX_ELEM_BLOCK, 1, elementNames), 0);
  int truth[4] = {1, 1, 0, 0};
  ASSERT_GE(ex_put_truth_table(id, EX_ELEM_BLOCK, 4, 1, truth), 0);
  for (int step = 1; step <= 2; ++step) {
    const double time = 0.5 * step;
    ASSERT_GE(ex_put_time(id, step, &time), 0);
    std::vector<double> t(x.size());
    for (size_t k = 0; k < t.size(); ++k) t[k] = double(step) * 100.0 + double(k);
    ASSERT_GE(ex_put_var(id, step, EX_NODAL, 1, 1, int64_t(t.size()), t.data()), 0);
    for (int b = 0; b < 2; ++b) {
      const double stress = 10.0 * (b + 1) * step;
      ASSERT_GE(ex_put_var(id, step, EX_ELEM_BLOCK, 1, 10 + b, 1, &stress), 0);
    }
  }
  ASSERT_GE(ex_close(id), 0);

  const LoadedMesh loaded = cellproj::readMeshFile(path);
  ASSERT_EQ(loaded.mesh.cellCount(), 4u);
  for (const Block& block : blocks) {
    EXPECT_EQ(count(loaded, block.type), 1u) << block.topology;
    EXPECT_EQ(loaded.stats.readAsCorners.at(block.topology), 1u) << block.topology;
  }
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  EXPECT_EQ(geometry(loaded).invertedCells, 0u);
  EXPECT_EQ(loaded.timeSteps, 2u);
  EXPECT_EQ(loaded.time, 1.0);
  // The nodal variable at the last step, at the first node.
  EXPECT_EQ(field(loaded, "T").values[0], 200.0);
  EXPECT_EQ(cellproj::readMeshFile(path, ReadOptions{0, ""}).mesh.findPointField("T")->values[0], 100.0);
  // STRESS: the hexahedron's and the tetrahedron's values; NaN in the
  // blocks without it (and at the points only they use).
  const FieldArray* stress = nullptr;
  for (const FieldArray& f : loaded.mesh.cellFields) stress = f.name == "STRESS" ? &f : stress;
  ASSERT_NE(stress, nullptr);
  EXPECT_EQ(stress->values[0], 20.0);
  EXPECT_EQ(stress->values[1], 40.0);
  EXPECT_TRUE(std::isnan(stress->values[2]));
  EXPECT_TRUE(std::isnan(stress->values[3]));
  const FieldArray& averaged = field(loaded, "STRESS");
  EXPECT_EQ(averaged.values[0], 20.0);
  EXPECT_TRUE(std::isnan(averaged.values[size_t(connectivity[2][0] - 1)]));
}

TEST(Exodus, DisplacementsMoveThePointsAsParaViewDoes) {
  // One HEX8 with DISPL_X, DISPL_Y, DISPL_Z over two steps: added to the
  // coordinates at the step read (ParaView's "Apply Displacements"), unless
  // the scene turns them off.
  const std::vector<std::array<double, 3>> corners = zooCorners(CellType::Hexahedron, 0.0);
  std::vector<double> x, y, z;
  for (const auto& c : corners) x.push_back(c[0]), y.push_back(c[1]), z.push_back(c[2]);
  const std::string path = ::testing::TempDir() + "displaced.exo";
  int cpu = 8, io = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER, &cpu, &io);
  ASSERT_GE(id, 0);
  ASSERT_GE(ex_put_init(id, "displaced", 3, 8, 1, 1, 0, 0), 0);
  ASSERT_GE(ex_put_coord(id, x.data(), y.data(), z.data()), 0);
  ASSERT_GE(ex_put_block(id, EX_ELEM_BLOCK, 1, "HEX8", 1, 8, 0, 0, 0), 0);
  const int conn[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_GE(ex_put_conn(id, EX_ELEM_BLOCK, 1, conn, nullptr, nullptr), 0);
  char dx[] = "DISPL_X", dy[] = "DISPL_Y", dz[] = "DISPL_Z", t[] = "T";
  char* names[] = {t, dx, dy, dz};
  ASSERT_GE(ex_put_variable_param(id, EX_NODAL, 4), 0);
  ASSERT_GE(ex_put_variable_names(id, EX_NODAL, 4, names), 0);
  for (int step = 1; step <= 2; ++step) {
    const double time = step;
    ASSERT_GE(ex_put_time(id, step, &time), 0);
    for (int v = 1; v <= 4; ++v) {
      // The top corners move up by 0.5 per step (v 4: z); T = 1.
      std::vector<double> values(8, v == 1 ? 1.0 : 0.0);
      if (v == 4)
        for (int k = 4; k < 8; ++k) values[size_t(k)] = 0.5 * step;
      ASSERT_GE(ex_put_var(id, step, EX_NODAL, v, 1, 8, values.data()), 0);
    }
  }
  ASSERT_GE(ex_close(id), 0);
  const LoadedMesh last = cellproj::readMeshFile(path);
  EXPECT_EQ(last.displacement, "DISPL");
  EXPECT_EQ(last.mesh.points[6], cellproj::Vec3(1.0, 1.0, 2.0));
  EXPECT_EQ(last.mesh.points[0], cellproj::Vec3(0.0, 0.0, 0.0));
  EXPECT_EQ(cellproj::readMeshFile(path, ReadOptions{0, ""}).mesh.points[6], cellproj::Vec3(1.0, 1.0, 1.5));
  ReadOptions off;
  off.applyDisplacements = false;
  const LoadedMesh undeformed = cellproj::readMeshFile(path, off);
  EXPECT_TRUE(undeformed.displacement.empty());
  EXPECT_EQ(undeformed.mesh.points[6], cellproj::Vec3(1.0, 1.0, 1.0));
}

TEST(Silo, MultimeshBlocksOfUcdAndQuadMeshesAreOneMesh) {
  // A multimesh of a ucd block (one zone of each shape, in SILO's node
  // orders) and a 3 x 2 x 2-node curvilinear quad block, with a multivar
  // over both; written with libsilo's PDB driver.
  const std::string path = ::testing::TempDir() + "multi.silo";
  DBfile* db = DBCreate(path.c_str(), DB_CLOBBER, DB_LOCAL, "multimesh test", DB_PDB);
  ASSERT_NE(db, nullptr);
  // vtk[k] = silo[order[k]] (the reader's tables), so silo[order[k]] = vtk[k].
  const int tetOrder[4] = {1, 0, 2, 3}, pyramidOrder[5] = {0, 3, 2, 1, 4}, prismOrder[6] = {2, 1, 5, 3, 0, 4};
  std::vector<double> x, y, z;
  std::vector<int> nodelist;
  const CellType shapes[4] = {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron};
  const int* orders[4] = {tetOrder, pyramidOrder, prismOrder, nullptr};
  int shapeType[4] = {DB_ZONETYPE_TET, DB_ZONETYPE_PYRAMID, DB_ZONETYPE_PRISM, DB_ZONETYPE_HEX};
  int shapeSize[4] = {4, 5, 6, 8}, shapeCount[4] = {1, 1, 1, 1};
  for (int s = 0; s < 4; ++s) {
    const std::vector<std::array<double, 3>> corners = zooCorners(shapes[s], 2.0 * s);
    std::vector<int> silo(corners.size());
    for (size_t k = 0; k < corners.size(); ++k) {
      silo[orders[s] ? size_t(orders[s][k]) : k] = int(x.size());
      x.push_back(corners[k][0]), y.push_back(corners[k][1]), z.push_back(corners[k][2]);
    }
    nodelist.insert(nodelist.end(), silo.begin(), silo.end());
  }
  ASSERT_EQ(DBMkDir(db, "block0"), 0);
  ASSERT_EQ(DBSetDir(db, "block0"), 0);
  ASSERT_EQ(DBPutZonelist2(db, "zl", 4, 3, nodelist.data(), int(nodelist.size()), 0, 0, 0, shapeType, shapeSize,
                           shapeCount, 4, nullptr),
            0);
  const double* coords[3] = {x.data(), y.data(), z.data()};
  ASSERT_EQ(DBPutUcdmesh(db, "mesh", 3, nullptr, coords, int(x.size()), 4, "zl", nullptr, DB_DOUBLE, nullptr), 0);
  std::vector<double> p0(x.size(), 1.0);
  ASSERT_EQ(DBPutUcdvar1(db, "p", "mesh", p0.data(), int(p0.size()), nullptr, 0, DB_DOUBLE, DB_NODECENT, nullptr), 0);
  ASSERT_EQ(DBSetDir(db, ".."), 0);
  ASSERT_EQ(DBMkDir(db, "block1"), 0);
  ASSERT_EQ(DBSetDir(db, "block1"), 0);
  int dims[3] = {3, 2, 2};
  std::vector<double> qx, qy, qz, p1;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        qx.push_back(10.0 + i), qy.push_back(j + 0.1 * i), qz.push_back(k);
        p1.push_back(2.0 + i);
      }
  const double* qcoords[3] = {qx.data(), qy.data(), qz.data()};
  ASSERT_EQ(DBPutQuadmesh(db, "mesh", nullptr, qcoords, dims, 3, DB_DOUBLE, DB_NONCOLLINEAR, nullptr), 0);
  ASSERT_EQ(DBPutQuadvar1(db, "p", "mesh", p1.data(), dims, 3, nullptr, 0, DB_DOUBLE, DB_NODECENT, nullptr), 0);
  ASSERT_EQ(DBSetDir(db, ".."), 0);
  const char* meshNames[2] = {"/block0/mesh", "/block1/mesh"};
  int meshTypes[2] = {DB_UCDMESH, DB_QUADMESH};
  ASSERT_EQ(DBPutMultimesh(db, "mmesh", 2, meshNames, meshTypes, nullptr), 0);
  const char* varNames[2] = {"/block0/p", "/block1/p"};
  int varTypes[2] = {DB_UCDVAR, DB_QUADVAR};
  ASSERT_EQ(DBPutMultivar(db, "p", 2, varNames, varTypes, nullptr), 0);
  ASSERT_EQ(DBClose(db), 0);

  const LoadedMesh loaded = cellproj::readMeshFile(path);
  EXPECT_EQ(loaded.blocks, 2u);
  EXPECT_EQ(loaded.mesh.pointCount(), x.size() + qx.size());
  EXPECT_EQ(count(loaded, CellType::Tetra), 1u);
  EXPECT_EQ(count(loaded, CellType::Pyramid), 1u);
  EXPECT_EQ(count(loaded, CellType::Wedge), 1u);
  EXPECT_EQ(count(loaded, CellType::Hexahedron), 3u);  // 1 ucd, 2 quad
  EXPECT_EQ(loaded.stats.reoriented, 0u);
  EXPECT_EQ(geometry(loaded).invertedCells, 0u);
  const FieldArray& p = field(loaded, "p");
  EXPECT_EQ(p.values[0], 1.0);
  EXPECT_EQ(p.values[x.size() + 2], 4.0);  // the quad block's (i = 2, j = 0, k = 0)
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
