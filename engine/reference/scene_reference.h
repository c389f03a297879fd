// A scene rendered by the CPU reference: the scalar the scene names, its
// transfer function (normalised if the scene says so), its camera.
#pragma once

#include <string>

#include "engine/core/image.h"
#include "engine/io/scene.h"
#include "engine/optics/transfer_function.h"
#include "engine/reference/reference.h"

namespace cellproj {

// The scalar per point the scene renders (mesh.field and mesh.component),
// mapped to [0, 1] when transfer.normalize is set.
std::vector<double> sceneScalar(const Scene& scene, const Mesh& mesh);

// The exact optics of a segment through `transfer` (engine/optics), as the
// reference renderers take it; `transfer` must outlive the result.
SegmentIntegral transferIntegral(const TransferFunction& transfer);

// truth: "linear" or "trilinear"; InputError for anything else.
Image renderSceneReference(const Scene& scene, const Mesh& mesh, const std::string& truth,
                           const ReferenceOptions& options, ReferenceStats* stats);

}  // namespace cellproj
