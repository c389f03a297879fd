#include "engine/io/generators.h"

#include <cmath>
#include <numbers>
#include <span>

#include "engine/core/error.h"

namespace cellproj {

namespace {

constexpr double kPi = std::numbers::pi;

void checkCells(const std::array<int64_t, 3>& cells, const char* generator) {
  uint64_t total = 1;
  for (int64_t n : cells) {
    if (n < 1 || n > 4096) throw InputError(generator, "key mesh.params.cells", concat("cell count ", n, " outside [1, 4096]"));
    total *= uint64_t(n + 1);
  }
  if (total > (uint64_t(1) << 27)) throw InputError(generator, "key mesh.params.cells", concat(total, " points is too many"));
}

LoadedMesh structured(const std::string& name, std::vector<Vec3> points, std::vector<double> scalar,
                      const std::array<int64_t, 3>& cells, std::span<const uint8_t> keep = {}) {
  MeshAssembler assembler(name);
  assembler.setPoints(std::move(points), {"point", 0});
  const int64_t dims[3] = {cells[0] + 1, cells[1] + 1, cells[2] + 1};
  assembler.addStructuredBlock(dims, 0, keep, "hole");
  assembler.addPointField({"s", 1, std::move(scalar)}, {"point", 0});
  LoadedMesh loaded;
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.format = "generator";
  return loaded;
}

}  // namespace

LoadedMesh makeTwistedShell(const TwistedShellParams& params) {
  checkCells(params.cells, "twisted_shell");
  const int64_t nu = params.cells[0], nt = params.cells[1], np = params.cells[2];
  const double twist = params.twistDeg * kPi / 180.0;
  std::vector<Vec3> points;
  std::vector<double> scalar;
  points.reserve(size_t((nu + 1) * (nt + 1) * (np + 1)));
  for (int64_t k = 0; k <= np; ++k)
    for (int64_t j = 0; j <= nt; ++j)
      for (int64_t i = 0; i <= nu; ++i) {
        const double u = double(i) / double(nu), t = double(j) / double(nt), p = double(k) / double(np);
        const double theta = kPi * u + twist * t;
        const double r = params.r0 + (params.r1 - params.r0) * p + params.a * std::sin(4 * kPi * u) * std::sin(kPi * t);
        const double z = params.height * t + params.b * (params.r1 - params.r0) * (p - 0.5) * std::sin(6 * kPi * u);
        const Vec3 point{r * std::cos(theta), r * std::sin(theta), z};
        points.push_back(point);
        scalar.push_back(0.5 + 0.5 * std::sin(2 * point.x) * std::cos(2 * point.y) * std::sin(1.6 * point.z + 0.5));
      }
  return structured("twisted_shell", std::move(points), std::move(scalar), params.cells);
}

std::string boxHoleProblem(const std::array<int64_t, 6>& hole, const std::array<int64_t, 3>& cells) {
  for (int a = 0; a < 3; ++a)
    if (!(0 <= hole[a] && hole[a] < hole[a + 3] && hole[a + 3] <= cells[a]))
      return concat("hole [", hole[0], ", ", hole[1], ", ", hole[2], ", ", hole[3], ", ", hole[4], ", ", hole[5],
                    "] is not a non-empty block of the ", cells[0], " x ", cells[1], " x ", cells[2], " cells");
  return "";
}

LoadedMesh makeBox(const BoxParams& params) {
  checkCells(params.cells, "box");
  for (double extent : params.size)
    if (!(extent > 0) || !std::isfinite(extent))
      throw InputError("box", "key mesh.params.size", concat("size ", extent, " must be positive"));
  const double twist = params.twistDeg * kPi / 180.0;
  const Vec3 size{params.size[0], params.size[1], params.size[2]};
  const Vec3 gradient{params.gradient[0], params.gradient[1], params.gradient[2]};
  std::vector<Vec3> points;
  std::vector<double> scalar;
  for (int64_t k = 0; k <= params.cells[2]; ++k)
    for (int64_t j = 0; j <= params.cells[1]; ++j)
      for (int64_t i = 0; i <= params.cells[0]; ++i) {
        Vec3 p{size.x * double(i) / double(params.cells[0]), size.y * double(j) / double(params.cells[1]),
               size.z * double(k) / double(params.cells[2])};
        if (twist != 0.0) {
          const double angle = twist * p.z / size.z;
          const double cx = p.x - size.x / 2, cy = p.y - size.y / 2;
          p.x = size.x / 2 + cx * std::cos(angle) - cy * std::sin(angle);
          p.y = size.y / 2 + cx * std::sin(angle) + cy * std::cos(angle);
        }
        points.push_back(p + Vec3{params.origin[0], params.origin[1], params.origin[2]});
        scalar.push_back(params.offset + glm::dot(gradient, p));
      }
  std::vector<uint8_t> keep;
  if (!params.holes.empty()) {
    keep.assign(size_t(params.cells[0] * params.cells[1] * params.cells[2]), 1);
    for (const auto& hole : params.holes) {
      if (const std::string problem = boxHoleProblem(hole, params.cells); !problem.empty())
        throw InputError("box", "key mesh.params.holes", problem);
      for (int64_t k = hole[2]; k < hole[5]; ++k)
        for (int64_t j = hole[1]; j < hole[4]; ++j)
          for (int64_t i = hole[0]; i < hole[3]; ++i)
            keep[size_t((k * params.cells[1] + j) * params.cells[0] + i)] = 0;
    }
  }
  if (!params.tets) return structured("box", std::move(points), std::move(scalar), params.cells, keep);
  // Tetrahedra: each hexahedron by the split table, so the tetrahedral mesh
  // is exactly the `linear` truth of the hexahedral one.
  LoadedMesh hexes = structured("box", points, scalar, params.cells, keep);
  MeshAssembler assembler("box");
  assembler.setPoints(std::move(points), {"point", 0});
  for (size_t cellIndex = 0; cellIndex < hexes.mesh.cellCount(); ++cellIndex) {
    auto ids = hexes.mesh.cellVertices(cellIndex);
    const TetSplit& split = splitTable(CellType::Hexahedron, diagonalMask(CellType::Hexahedron, ids));
    for (int t = 0; t < split.tetCount; ++t) {
      const int64_t tet[4] = {ids[split.tets[t][0]], ids[split.tets[t][1]], ids[split.tets[t][2]], ids[split.tets[t][3]]};
      assembler.addVtkCell(10, tet, {"cell", cellIndex});
    }
  }
  assembler.addPointField({"s", 1, std::move(scalar)}, {"point", 0});
  LoadedMesh loaded;
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.format = "generator";
  return loaded;
}

LoadedMesh makeCells(const CellParams& params) {
  std::vector<CellType> types;
  if (params.type == "all") {
    types = {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron};
  } else {
    bool found = false;
    for (CellType type : {CellType::Tetra, CellType::Pyramid, CellType::Wedge, CellType::Hexahedron})
      if (params.type == cellTypeName(type)) {
        types = {type};
        found = true;
      }
    if (!found)
      throw InputError("cell", "key mesh.params.type",
                       concat("unknown cell type '", params.type, "' (tetra, pyramid, wedge, hexahedron or all)"));
  }
  if (!(params.size > 0)) throw InputError("cell", "key mesh.params.size", "size must be positive");
  const Vec3 gradient{params.gradient[0], params.gradient[1], params.gradient[2]};
  std::vector<Vec3> points;
  std::vector<double> scalar;
  std::vector<std::pair<CellType, std::vector<int64_t>>> cells;
  for (size_t n = 0; n < types.size(); ++n) {
    std::vector<int64_t> ids;
    for (auto& ref : referenceVertices(types[n])) {
      const Vec3 p = Vec3{ref[0] + 1.5 * double(n), ref[1], ref[2]} * params.size;
      ids.push_back(int64_t(points.size()));
      points.push_back(p);
      scalar.push_back(params.offset + glm::dot(gradient, p));
    }
    cells.emplace_back(types[n], std::move(ids));
  }
  MeshAssembler assembler("cell");
  assembler.setPoints(std::move(points), {"point", 0});
  for (auto& [type, ids] : cells) assembler.addVtkCell(int(type), ids, {"cell", 0});
  assembler.addPointField({"s", 1, std::move(scalar)}, {"point", 0});
  LoadedMesh loaded;
  loaded.mesh = assembler.finish(&loaded.stats);
  loaded.format = "generator";
  return loaded;
}

}  // namespace cellproj
