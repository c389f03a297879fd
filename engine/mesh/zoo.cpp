#include "engine/mesh/zoo.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/math.h"

namespace cellproj {

namespace {

using Face = ZooFace;

constexpr ZooType kTetra{CellType::Tetra, 4, 4, 6, 0,
                         {Face{3, {0, 1, 3, 0}}, Face{3, {1, 2, 3, 0}}, Face{3, {2, 0, 3, 0}}, Face{3, {0, 2, 1, 0}}},
                         {{{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}},
                         {}};
constexpr ZooType kPyramid{CellType::Pyramid, 5, 5, 8, 1,
                           {Face{4, {0, 3, 2, 1}}, Face{3, {0, 1, 4, 0}}, Face{3, {1, 2, 4, 0}}, Face{3, {2, 3, 4, 0}},
                            Face{3, {3, 0, 4, 0}}},
                           {{{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 4}, {1, 4}, {2, 4}, {3, 4}}},
                           {0}};
constexpr ZooType kWedge{CellType::Wedge, 6, 5, 9, 3,
                         {Face{3, {0, 1, 2, 0}}, Face{3, {3, 5, 4, 0}}, Face{4, {0, 3, 4, 1}}, Face{4, {1, 4, 5, 2}},
                          Face{4, {2, 5, 3, 0}}},
                         {{{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}, {0, 3}, {1, 4}, {2, 5}}},
                         {2, 3, 4}};
constexpr ZooType kHexahedron{CellType::Hexahedron, 8, 6, 12, 6,
                              {Face{4, {0, 4, 7, 3}}, Face{4, {1, 2, 6, 5}}, Face{4, {0, 1, 5, 4}},
                               Face{4, {3, 7, 6, 2}}, Face{4, {0, 3, 2, 1}}, Face{4, {4, 5, 6, 7}}},
                              {{{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5},
                                {2, 6}, {3, 7}}},
                              {0, 1, 2, 3, 4, 5}};

using P = std::array<double, 3>;
constexpr std::array<P, 4> kTetraRef{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
constexpr std::array<P, 5> kPyramidRef{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}}};
constexpr std::array<P, 6> kWedgeRef{{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}}};
constexpr std::array<P, 8> kHexRef{
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

constexpr std::array<uint8_t, 4> kTetraMirror{0, 2, 1, 3};
constexpr std::array<uint8_t, 5> kPyramidMirror{0, 3, 2, 1, 4};
constexpr std::array<uint8_t, 6> kWedgeMirror{0, 2, 1, 3, 5, 4};
constexpr std::array<uint8_t, 8> kHexMirror{0, 3, 2, 1, 4, 7, 6, 5};

Vec3 toVec(const P& p) { return {p[0], p[1], p[2]}; }

// Exact-cover search for one diagonal mask. Candidate tetrahedra are the
// non-flat 4-subsets of the reference vertices that do not use the
// rejected diagonal of any quadrilateral. A split is a set of candidates
// that covers every sample point of the cell exactly once and whose volumes
// add up to the cell's (so no overlap can hide between samples).
class SplitSearch {
 public:
  SplitSearch(CellType type, uint32_t mask) : type_(type) {
    const ZooType& zt = zoo(type);
    auto ref = referenceVertices(type);
    const int n = zt.vertexCount;
    // Samples: a lattice with a different irrational-looking offset per axis,
    // so that no sample lies on a plane through reference vertices.
    constexpr int kGrid = 9;
    const double offset[3] = {0.0123, 0.0271, 0.0419};
    for (int k = 0; k < kGrid; ++k)
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
          Vec3 p{(i + 0.5 + offset[0]) / kGrid, (j + 0.5 + offset[1]) / kGrid, (k + 0.5 + offset[2]) / kGrid};
          if (insideCell(p)) samples_.push_back(p);
        }
    words_ = (samples_.size() + 63) / 64;
    // Cell volume from a fan of the centroid over the triangulated faces.
    Vec3 centroid{0.0};
    for (int v = 0; v < n; ++v) centroid += toVec(ref[v]);
    centroid /= double(n);
    cellVolume6_ = 0.0;
    for (int f = 0; f < zt.faceCount; ++f) {
      const ZooFace& face = zt.faces[f];
      for (int t = 1; t + 1 < face.vertexCount; ++t)
        cellVolume6_ += tetVolume6(toVec(ref[face.vertices[0]]), toVec(ref[face.vertices[t]]),
                                   toVec(ref[face.vertices[t + 1]]), centroid);
    }
    cellVolume6_ = -cellVolume6_;  // outward faces: the centroid is on their negative side
    // Rejected diagonals.
    std::vector<std::array<uint8_t, 2>> rejected;
    for (int q = 0; q < zt.quadCount; ++q) {
      const ZooFace& face = zt.faces[zt.quadFaces[q]];
      bool oneThree = (mask >> q) & 1u;
      if (oneThree)
        rejected.push_back({face.vertices[0], face.vertices[2]});
      else
        rejected.push_back({face.vertices[1], face.vertices[3]});
    }
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c)
          for (int d = c + 1; d < n; ++d) {
            std::array<uint8_t, 4> tet{uint8_t(a), uint8_t(b), uint8_t(c), uint8_t(d)};
            bool usesRejected = false;
            for (auto& r : rejected) {
              bool hasFirst = std::find(tet.begin(), tet.end(), r[0]) != tet.end();
              bool hasSecond = std::find(tet.begin(), tet.end(), r[1]) != tet.end();
              usesRejected |= hasFirst && hasSecond;
            }
            if (usesRejected) continue;
            double vol = tetVolume6(toVec(ref[a]), toVec(ref[b]), toVec(ref[c]), toVec(ref[d]));
            if (std::abs(vol) < 1e-9) continue;
            if (vol < 0) std::swap(tet[1], tet[2]);
            Candidate cand{tet, std::abs(vol), std::vector<uint64_t>(words_, 0)};
            bool coversAny = false;
            for (size_t s = 0; s < samples_.size(); ++s)
              if (insideTet(tet, samples_[s])) {
                cand.cover[s / 64] |= uint64_t(1) << (s % 64);
                coversAny = true;
              }
            if (coversAny) candidates_.push_back(std::move(cand));
          }
  }

  TetSplit run() {
    TetSplit result;
    for (int depth = 1; depth <= kMaxSplitTets; ++depth) {
      std::vector<uint64_t> covered(words_, 0);
      std::vector<int> chosen;
      if (search(depth, covered, chosen, 0.0)) {
        result.tetCount = uint8_t(chosen.size());
        for (size_t t = 0; t < chosen.size(); ++t) result.tets[t] = candidates_[chosen[t]].tet;
        return result;
      }
    }
    return result;
  }

 private:
  struct Candidate {
    std::array<uint8_t, 4> tet;
    double volume6;
    std::vector<uint64_t> cover;
  };

  bool insideCell(const Vec3& p) const {
    const ZooType& zt = zoo(type_);
    auto ref = referenceVertices(type_);
    for (int f = 0; f < zt.faceCount; ++f) {
      const ZooFace& face = zt.faces[f];
      // Reference faces are planar: one triangle of each decides.
      if (tetVolume6(toVec(ref[face.vertices[0]]), toVec(ref[face.vertices[1]]), toVec(ref[face.vertices[2]]), p) >= 0)
        return false;
    }
    return true;
  }

  bool insideTet(const std::array<uint8_t, 4>& tet, const Vec3& p) const {
    auto ref = referenceVertices(type_);
    Vec3 a = toVec(ref[tet[0]]), b = toVec(ref[tet[1]]), c = toVec(ref[tet[2]]), d = toVec(ref[tet[3]]);
    return tetVolume6(p, b, c, d) > 0 && tetVolume6(a, p, c, d) > 0 && tetVolume6(a, b, p, d) > 0 &&
           tetVolume6(a, b, c, p) > 0;
  }

  bool search(int depthLeft, std::vector<uint64_t>& covered, std::vector<int>& chosen, double volume6) {
    size_t firstFree = samples_.size();
    for (size_t w = 0; w < words_; ++w) {
      uint64_t freeBits = ~covered[w];
      if (w == words_ - 1 && samples_.size() % 64) freeBits &= (uint64_t(1) << (samples_.size() % 64)) - 1;
      if (freeBits) {
        firstFree = w * 64 + size_t(__builtin_ctzll(freeBits));
        break;
      }
    }
    if (firstFree == samples_.size()) return std::abs(volume6 - cellVolume6_) < 1e-9 && conforming(chosen);
    if (depthLeft == 0) return false;
    for (size_t c = 0; c < candidates_.size(); ++c) {
      const Candidate& cand = candidates_[c];
      if (!((cand.cover[firstFree / 64] >> (firstFree % 64)) & 1u)) continue;
      bool overlaps = false;
      for (size_t w = 0; w < words_ && !overlaps; ++w) overlaps = (cand.cover[w] & covered[w]) != 0;
      if (overlaps) continue;
      for (size_t w = 0; w < words_; ++w) covered[w] |= cand.cover[w];
      chosen.push_back(int(c));
      if (search(depthLeft - 1, covered, chosen, volume6 + cand.volume6)) return true;
      chosen.pop_back();
      for (size_t w = 0; w < words_; ++w) covered[w] &= ~cand.cover[w];
    }
    return false;
  }

  // A split is conforming when every face of its tetrahedra is either on
  // the cell boundary or shared, with opposite orientation, by exactly one
  // other tetrahedron of the split (no triangle meets two across a
  // diagonal it does not have). A cover alone allows that.
  bool conforming(const std::vector<int>& chosen) const {
    std::vector<std::array<uint8_t, 3>> triangles;
    for (int c : chosen) {
      auto& t = candidates_[c].tet;
      triangles.push_back({t[0], t[1], t[3]});
      triangles.push_back({t[1], t[2], t[3]});
      triangles.push_back({t[2], t[0], t[3]});
      triangles.push_back({t[0], t[2], t[1]});
    }
    const ZooType& zt = zoo(type_);
    for (auto& tri : triangles) {
      bool onBoundary = false;
      for (int f = 0; f < zt.faceCount && !onBoundary; ++f) {
        const ZooFace& face = zt.faces[f];
        int inFace = 0;
        for (uint8_t v : tri)
          inFace += std::find(face.vertices.begin(), face.vertices.begin() + face.vertexCount, v) !=
                    face.vertices.begin() + face.vertexCount;
        onBoundary = inFace == 3;
      }
      if (onBoundary) continue;
      int matches = 0;
      for (auto& other : triangles) {
        bool reversed = false;
        for (int r = 0; r < 3; ++r)
          reversed |= other[0] == tri[r] && other[1] == tri[(r + 2) % 3] && other[2] == tri[(r + 1) % 3];
        matches += reversed;
      }
      if (matches != 1) return false;
    }
    return true;
  }

  CellType type_;
  std::vector<Vec3> samples_;
  size_t words_ = 0;
  double cellVolume6_ = 0.0;
  std::vector<Candidate> candidates_;
};

struct SplitTables {
  std::array<TetSplit, 1> tetra;
  std::array<TetSplit, 2> pyramid;
  std::array<TetSplit, 8> wedge;
  std::array<TetSplit, 64> hexahedron;
  SplitTables() {
    tetra[0].tetCount = 1;
    tetra[0].tets[0] = {0, 1, 2, 3};
    for (uint32_t m = 0; m < pyramid.size(); ++m) pyramid[m] = SplitSearch(CellType::Pyramid, m).run();
    for (uint32_t m = 0; m < wedge.size(); ++m) wedge[m] = SplitSearch(CellType::Wedge, m).run();
    for (uint32_t m = 0; m < hexahedron.size(); ++m) hexahedron[m] = SplitSearch(CellType::Hexahedron, m).run();
  }
};

const SplitTables& splitTables() {
  static const SplitTables tables;
  return tables;
}

}  // namespace

const char* cellTypeName(CellType type) {
  switch (type) {
    case CellType::Tetra: return "tetra";
    case CellType::Pyramid: return "pyramid";
    case CellType::Wedge: return "wedge";
    case CellType::Hexahedron: return "hexahedron";
  }
  return "?";
}

bool zooTypeFromVtk(int vtkType, CellType* type) {
  switch (vtkType) {
    case 10: *type = CellType::Tetra; return true;
    case 12: *type = CellType::Hexahedron; return true;
    case 13: *type = CellType::Wedge; return true;
    case 14: *type = CellType::Pyramid; return true;
    default: return false;
  }
}

const ZooType& zoo(CellType type) {
  switch (type) {
    case CellType::Tetra: return kTetra;
    case CellType::Pyramid: return kPyramid;
    case CellType::Wedge: return kWedge;
    case CellType::Hexahedron: return kHexahedron;
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

std::span<const std::array<double, 3>> referenceVertices(CellType type) {
  switch (type) {
    case CellType::Tetra: return kTetraRef;
    case CellType::Pyramid: return kPyramidRef;
    case CellType::Wedge: return kWedgeRef;
    case CellType::Hexahedron: return kHexRef;
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

std::span<const uint8_t> mirrorPermutation(CellType type) {
  switch (type) {
    case CellType::Tetra: return kTetraMirror;
    case CellType::Pyramid: return kPyramidMirror;
    case CellType::Wedge: return kWedgeMirror;
    case CellType::Hexahedron: return kHexMirror;
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

uint32_t diagonalMask(CellType type, std::span<const uint32_t> globalIds) {
  const ZooType& zt = zoo(type);
  CELLPROJ_CHECK(globalIds.size() == zt.vertexCount, "cell needs ", int(zt.vertexCount), " ids, got ", globalIds.size());
  uint32_t mask = 0;
  for (int q = 0; q < zt.quadCount; ++q) {
    const ZooFace& face = zt.faces[zt.quadFaces[q]];
    int lowest = 0;
    for (int k = 1; k < 4; ++k)
      if (globalIds[face.vertices[k]] < globalIds[face.vertices[lowest]]) lowest = k;
    if (lowest & 1) mask |= 1u << q;
  }
  return mask;
}

const TetSplit& splitTable(CellType type, uint32_t mask) {
  const SplitTables& tables = splitTables();
  switch (type) {
    case CellType::Tetra: return tables.tetra[0];
    case CellType::Pyramid: return tables.pyramid.at(mask);
    case CellType::Wedge: return tables.wedge.at(mask);
    case CellType::Hexahedron: return tables.hexahedron.at(mask);
  }
  CELLPROJ_CHECK(false, "unknown cell type ", int(type));
}

}  // namespace cellproj
