// What `cellproj export` writes, for the commands that hand a scene to a
// peer renderer (cmd/sweep.cpp --peers).
#pragma once

#include <string>

#include "engine/io/scene.h"
#include "engine/mesh/mesh.h"

namespace cellproj {

// The scene's mesh as the renderer takes it (its field as the point scalars
// "s") in legacy VTK at `output`, and beside it output + ".json": the
// camera, the transfer function as the GPU path takes it, the background
// (tools/vtk_peer.py reads both). tets: every cell as the tetrahedra of the
// one split table (the `linear` truth's cells). InputError when a file
// cannot be written.
void writePeerMesh(const Scene& scene, const Mesh& sceneMesh, const std::string& output, bool tets);

}  // namespace cellproj
