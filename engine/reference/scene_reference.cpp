#include "engine/reference/scene_reference.h"

#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/optics/segment_integral.h"
#include "engine/reference/trilinear_reference.h"

namespace cellproj {

std::vector<double> sceneScalar(const Scene& scene, const Mesh& mesh) {
  const FieldArray* field = mesh.pointFieldOrFirst(scene.field);
  if (!field) throw InputError(scene.file, "key mesh.field", "the mesh has no point field to render");
  std::vector<double> scalar = scalarFromField(*field, scene.component);
  if (scene.normalize) {
    const FiniteRange finite = finiteRange(scalar);
    const double lo = finite.low, range = finite.high > finite.low ? finite.high - finite.low : 1.0;
    for (double& v : scalar) v = (v - lo) / range;
  }
  return scalar;
}

SegmentIntegral transferIntegral(const TransferFunction& transfer) {
  return [&transfer](double sFront, double sBack, double length) {
    const SegmentOptics optics = integrateSegment(transfer, sFront, sBack, length);
    return SegmentColor{optics.rgb.r, optics.rgb.g, optics.rgb.b, optics.alpha};
  };
}

Image renderSceneReference(const Scene& scene, const Mesh& mesh, const std::string& truth,
                           const ReferenceOptions& options, ReferenceStats* stats) {
  if (truth != "linear" && truth != "trilinear")
    throw InputError(scene.file, "--reference " + truth, "unknown truth (linear or trilinear)");
  std::vector<std::array<double, 5>> rows;
  for (const TransferPoint& p : scene.transfer) rows.push_back({p.s, p.r, p.g, p.b, p.tau});
  const TransferFunction transfer = TransferFunction::fromRows(rows);
  const SegmentIntegral integral = transferIntegral(transfer);
  if (truth == "trilinear") {
    TrilinearSettings settings;
    settings.breakpoints.assign(transfer.breakpoints().begin(), transfer.breakpoints().end());
    const TrilinearReference reference(mesh, sceneScalar(scene, mesh), settings);
    return reference.render(scene.camera, integral, options, stats);
  }
  const LinearReference reference(mesh, sceneScalar(scene, mesh));
  return reference.render(scene.camera, integral, options, stats);
}

}  // namespace cellproj
