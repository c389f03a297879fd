// Exhaustive checks of the split table (DESIGN.md §1): for every ranking of
// a cell's vertex ids, the split is made of positively oriented tetrahedra,
// fills the cell's volume, pairs every interior triangle with one of
// opposite orientation, and its boundary triangles are exactly the faces'
// halves along the diagonals the lowest-index rule picks.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <numeric>
#include <random>

#include "engine/core/math.h"
#include "engine/mesh/zoo.h"

namespace cellproj {
namespace {

Vec3 refPoint(CellType type, int local) {
  auto p = referenceVertices(type)[local];
  return {p[0], p[1], p[2]};
}

// A convex but generic version of the reference shape: every tetrahedron
// of a valid split stays positive under a small perturbation that keeps
// faces planar... only for tetrahedra; for the others the reference shape
// itself is used (its quads are planar, so the split must be exact there).
double refVolume6(CellType type) {
  switch (type) {
    case CellType::Tetra: return 1.0;
    case CellType::Pyramid: return 2.0;   // base 1 x height 1 / 3, times 6
    case CellType::Wedge: return 3.0;     // 0.5 x 1, times 6
    case CellType::Hexahedron: return 6.0;
  }
  return 0.0;
}

using Triangle = std::array<uint8_t, 3>;

// Canonical rotation of an oriented triangle (smallest vertex first).
Triangle canonical(Triangle t) {
  while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  return t;
}

void checkSplit(CellType type, std::span<const uint32_t> ids) {
  const ZooType& zt = zoo(type);
  const uint32_t mask = diagonalMask(type, ids);
  const TetSplit& split = splitTable(type, mask);
  ASSERT_GT(split.tetCount, 0) << cellTypeName(type) << " mask " << mask;
  double volume = 0.0;
  std::map<Triangle, int> oriented;  // canonical oriented triangle -> count
  for (int t = 0; t < split.tetCount; ++t) {
    auto& tet = split.tets[t];
    const double v = tetVolume6(refPoint(type, tet[0]), refPoint(type, tet[1]), refPoint(type, tet[2]), refPoint(type, tet[3]));
    EXPECT_GT(v, 1e-12) << cellTypeName(type) << " mask " << mask << " tet " << t;
    volume += v;
    // Outward faces of a positive tetrahedron (a, b, c, d), as VTK's tetra.
    const Triangle faces[4] = {{tet[0], tet[1], tet[3]}, {tet[1], tet[2], tet[3]}, {tet[2], tet[0], tet[3]},
                               {tet[0], tet[2], tet[1]}};
    for (auto& f : faces) ++oriented[canonical(f)];
  }
  EXPECT_NEAR(volume, refVolume6(type), 1e-12) << cellTypeName(type) << " mask " << mask;
  // Expected boundary: each zoo face, quads split along the chosen diagonal.
  std::map<Triangle, int> boundary;
  int quad = 0;
  for (int f = 0; f < zt.faceCount; ++f) {
    const ZooFace& face = zt.faces[f];
    const auto& v = face.vertices;
    if (face.vertexCount == 3) {
      ++boundary[canonical({v[0], v[1], v[2]})];
      continue;
    }
    if ((mask >> quad) & 1u) {
      ++boundary[canonical({v[1], v[2], v[3]})];
      ++boundary[canonical({v[3], v[0], v[1]})];
    } else {
      ++boundary[canonical({v[0], v[1], v[2]})];
      ++boundary[canonical({v[2], v[3], v[0]})];
    }
    ++quad;
  }
  for (auto& [tri, count] : oriented) {
    const Triangle reversed = canonical({tri[0], tri[2], tri[1]});
    auto opposite = oriented.find(reversed);
    const int oppositeCount = opposite == oriented.end() ? 0 : opposite->second;
    EXPECT_EQ(count, 1) << "triangle used twice with the same orientation";
    if (oppositeCount == 0) {
      EXPECT_EQ(boundary.count(tri), 1u) << cellTypeName(type) << " mask " << mask << ": unpaired triangle "
                                         << int(tri[0]) << int(tri[1]) << int(tri[2]) << " is not a boundary half";
    } else {
      EXPECT_EQ(oppositeCount, 1);
      EXPECT_EQ(boundary.count(tri), 0u) << "a boundary triangle is also interior";
    }
  }
  for (auto& [tri, count] : boundary) EXPECT_EQ(oriented.count(tri), 1u) << "boundary half missing from the split";
}

void checkAllRankings(CellType type, int expectedRankings) {
  const int n = zoo(type).vertexCount;
  std::vector<uint32_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0u);
  int rankings = 0;
  std::map<uint32_t, int> masksSeen;
  do {
    ++rankings;
    ++masksSeen[diagonalMask(type, ids)];
    checkSplit(type, ids);
    if (::testing::Test::HasFailure()) return;
  } while (std::next_permutation(ids.begin(), ids.end()));
  EXPECT_EQ(rankings, expectedRankings);
}

TEST(SplitTable, EveryPyramidRanking) { checkAllRankings(CellType::Pyramid, 120); }
TEST(SplitTable, EveryWedgeRanking) { checkAllRankings(CellType::Wedge, 720); }
TEST(SplitTable, EveryHexahedronRanking) { checkAllRankings(CellType::Hexahedron, 40320); }
TEST(SplitTable, Tetra) {
  std::array<uint32_t, 4> ids{3, 1, 2, 0};
  checkSplit(CellType::Tetra, ids);
}

TEST(SplitTable, CountsAreTheFewest) {
  // Pyramid 2, prism 3, hexahedron 5 or 6 (Dompierre et al. 1999).
  for (uint32_t m = 0; m < 2; ++m) EXPECT_EQ(splitTable(CellType::Pyramid, m).tetCount, 2);
  int realisableWedges = 0;
  for (uint32_t m = 0; m < 8; ++m) {
    int count = splitTable(CellType::Wedge, m).tetCount;
    EXPECT_TRUE(count == 0 || count == 3);
    realisableWedges += count == 3;
  }
  EXPECT_EQ(realisableWedges, 6);  // the two cyclic diagonal choices need a Steiner point
  int five = 0, six = 0;
  for (uint32_t m = 0; m < 64; ++m) {
    int count = splitTable(CellType::Hexahedron, m).tetCount;
    five += count == 5;
    six += count == 6;
  }
  EXPECT_EQ(five, 2);  // the two alternating diagonal patterns
  EXPECT_GT(six, 0);
}

TEST(SplitTable, NeighboursAgreeOnSharedQuad) {
  // Two hexahedra sharing a face, random global ids: the shared face gets the
  // same diagonal from both cells (it depends on the face's global ids only).
  std::mt19937 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<uint32_t> ids(12);
    std::iota(ids.begin(), ids.end(), 0u);
    std::shuffle(ids.begin(), ids.end(), rng);
    // Lattice 3x2x2: cell A = x in [0,1], cell B = x in [1,2]; points p(i,j,k) = ids[i + 3 (j + 2 k)].
    auto p = [&](int i, int j, int k) { return ids[i + 3 * (j + 2 * k)]; };
    std::array<uint32_t, 8> a{p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)};
    std::array<uint32_t, 8> b{p(1, 0, 0), p(2, 0, 0), p(2, 1, 0), p(1, 1, 0), p(1, 0, 1), p(2, 0, 1), p(2, 1, 1), p(1, 1, 1)};
    // Shared face: A's face 1 {1,2,6,5} and B's face 0 {0,4,7,3}.
    auto diagonal = [](const std::array<uint32_t, 8>& cell, int face, uint32_t mask) {
      const ZooFace& zf = zoo(CellType::Hexahedron).faces[face];
      bool oneThree = (mask >> face) & 1u;
      uint32_t u = cell[zf.vertices[oneThree ? 1 : 0]], v = cell[zf.vertices[oneThree ? 3 : 2]];
      return std::pair<uint32_t, uint32_t>(std::min(u, v), std::max(u, v));
    };
    EXPECT_EQ(diagonal(a, 1, diagonalMask(CellType::Hexahedron, a)), diagonal(b, 0, diagonalMask(CellType::Hexahedron, b)));
  }
}

TEST(ZooTables, FacesAreOutwardOnTheReferenceShape) {
  for (CellType type : {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron}) {
    const ZooType& zt = zoo(type);
    Vec3 centroid{0.0};
    for (int v = 0; v < zt.vertexCount; ++v) centroid += refPoint(type, v);
    centroid /= double(zt.vertexCount);
    for (int f = 0; f < zt.faceCount; ++f) {
      auto& fv = zt.faces[f].vertices;
      EXPECT_LT(tetVolume6(refPoint(type, fv[0]), refPoint(type, fv[1]), refPoint(type, fv[2]), centroid), 0)
          << cellTypeName(type) << " face " << f;
    }
    // Every edge appears in exactly two faces, once in each direction.
    for (int e = 0; e < zt.edgeCount; ++e) {
      int forward = 0, backward = 0;
      for (int f = 0; f < zt.faceCount; ++f) {
        const ZooFace& face = zt.faces[f];
        for (int k = 0; k < face.vertexCount; ++k) {
          uint8_t a = face.vertices[k], b = face.vertices[(k + 1) % face.vertexCount];
          forward += a == zt.edges[e][0] && b == zt.edges[e][1];
          backward += a == zt.edges[e][1] && b == zt.edges[e][0];
        }
      }
      EXPECT_EQ(forward, 1) << cellTypeName(type) << " edge " << e;
      EXPECT_EQ(backward, 1) << cellTypeName(type) << " edge " << e;
    }
  }
}

TEST(ZooTables, MirrorFlipsOrientation) {
  for (CellType type : {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron}) {
    auto mirror = mirrorPermutation(type);
    std::vector<Vec3> mirrored;
    for (uint8_t k : mirror) mirrored.push_back(refPoint(type, k));
    // The mirrored ordering of the reference points is a left-handed cell:
    // its split (any mask) has negative volume.
    const TetSplit& split = splitTable(type, 0u + (type == CellType::Wedge ? 1u : 0u));
    double volume = 0.0;
    for (int t = 0; t < split.tetCount; ++t) {
      auto& tet = split.tets[t];
      volume += tetVolume6(mirrored[tet[0]], mirrored[tet[1]], mirrored[tet[2]], mirrored[tet[3]]);
    }
    EXPECT_LT(volume, 0) << cellTypeName(type);
  }
}

}  // namespace
}  // namespace cellproj
