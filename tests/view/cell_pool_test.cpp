// The cell pool: per frame exactly the cells whose problem status changed
// are subdivided or restored, no allocation in steady state, and the split
// blocks agree with their neighbours on shared faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "engine/io/generators.h"
#include "engine/view/cell_pool.h"
#include "engine/view/view_state.h"

namespace cellproj {
namespace {

TEST(CellPool, ChangesAreTheSymmetricDifferenceAndSteadyStateAllocatesNothing) {
  const LoadedMesh shell = makeTwistedShell(TwistedShellParams{});
  const FaceTopology topology = buildFaceTopology(shell.mesh);
  ViewState view(shell.mesh, topology);
  CellPool pool(shell.mesh, shell.mesh.cellCount() / 4);
  Camera camera;
  camera.eye = {8.5217, 3.1342, 3.9404};
  camera.lookAt = {-0.0368, 0.0191, 1.5};
  std::vector<uint8_t> previous(shell.mesh.cellCount(), 0);
  uint64_t changes = 0;
  for (int frame = 0; frame < 12; ++frame) {
    view.update(orbitCamera(camera, 2.0 * frame));
    const std::vector<uint8_t>& wanted = view.problemCells();
    uint64_t symmetricDifference = 0;
    for (size_t cell = 0; cell < wanted.size(); ++cell) symmetricDifference += wanted[cell] != previous[cell];
    const PoolUpdate update = pool.update(wanted);
    EXPECT_EQ(update.subdivided + update.restored, symmetricDifference) << frame;
    EXPECT_TRUE(std::equal(wanted.begin(), wanted.end(), pool.subdivided().begin())) << frame;
    EXPECT_EQ(pool.subdividedCount(), view.stats().problemCells);
    if (frame > 0) changes += symmetricDifference;
    previous = wanted;
  }
  EXPECT_GT(changes, 0u);  // the orbit does change the problem set
  EXPECT_EQ(pool.allocations(), 0u);
  // The same frame again changes nothing.
  EXPECT_EQ(pool.update(previous).subdivided + pool.update(previous).restored, 0u);
}

TEST(CellPool, GrowsWhenItMustAndCountsIt) {
  BoxParams params;
  params.cells = {3, 3, 3};
  const LoadedMesh box = makeBox(params);
  CellPool pool(box.mesh, 2);
  const std::vector<uint8_t> all(box.mesh.cellCount(), 1);
  pool.update(all);
  EXPECT_EQ(pool.subdividedCount(), 27u);
  EXPECT_GE(pool.allocations(), 1u);
  const uint64_t grown = pool.allocations();
  const std::vector<uint8_t> none(box.mesh.cellCount(), 0);
  pool.update(none);
  pool.update(all);
  EXPECT_EQ(pool.allocations(), grown);  // the free list serves the second time
}

TEST(CellPool, SubdividedNeighboursShareTheirFaceTriangles) {
  // A twisted box: every quad warped. Split every cell; each interior face
  // must be covered by the same two triangles from both sides (opposite
  // orientation), which is what makes the pool watertight.
  BoxParams params;
  params.cells = {3, 2, 2};
  params.twistDeg = 60;
  const LoadedMesh box = makeBox(params);
  CellPool pool(box.mesh, box.mesh.cellCount());
  pool.update(std::vector<uint8_t>(box.mesh.cellCount(), 1));
  // Every triangle of every tetrahedron, by sorted vertex ids: interior
  // triangles appear exactly twice with opposite orientation, boundary ones
  // once.
  std::map<std::array<uint32_t, 3>, int> orientationSum, count;
  const ZooType& tet = zoo(CellType::Tetra);
  for (const CellPool::Block& block : pool.blocks()) {
    if (block.cell == UINT32_MAX) continue;
    for (int t = 0; t < block.tetCount; ++t)
      for (int f = 0; f < 4; ++f) {
        std::array<uint32_t, 3> tri{block.tets[t][tet.faces[f].vertices[0]], block.tets[t][tet.faces[f].vertices[1]],
                                    block.tets[t][tet.faces[f].vertices[2]]};
        // Orientation parity of the sort.
        int parity = 0;
        for (int i = 0; i < 3; ++i)
          for (int j = i + 1; j < 3; ++j) parity ^= tri[i] > tri[j];
        std::sort(tri.begin(), tri.end());
        orientationSum[tri] += parity ? -1 : 1;
        ++count[tri];
      }
  }
  int interior = 0;
  for (const auto& [tri, n] : count) {
    ASSERT_LE(n, 2);
    if (n == 2) {
      EXPECT_EQ(orientationSum[tri], 0);
      ++interior;
    }
  }
  // 3x2x2 hexahedra: 20 interior quads (2 triangles each) plus the
  // interior triangles of each split.
  EXPECT_GT(interior, 40);
}

}  // namespace
}  // namespace cellproj
