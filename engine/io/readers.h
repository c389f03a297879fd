// Mesh file readers. Each returns a Mesh assembled by MeshAssembler (so
// cells are positively oriented zoo cells) and what assembling did.
// Bad input throws InputError naming the file, the place (line or byte
// offset) and the problem; nothing is allocated from a count the file
// states before the file is known to be long enough to hold it.
#pragma once

#include <string>

#include "engine/mesh/mesh.h"

namespace cellproj {

struct LoadedMesh {
  Mesh mesh;
  AssemblyStats stats;
  std::string format;  // "vtk-legacy-ascii", "vtk-legacy-binary", "vtu", "plot3d", "generator"
  uint64_t blocks = 1;  // structured blocks (PLOT3D multi-grid), 1 otherwise
};

// VTK legacy (.vtk): ASCII and BINARY; UNSTRUCTURED_GRID (classic CELLS and
// the 5.1 OFFSETS/CONNECTIVITY layout) and STRUCTURED_GRID.
LoadedMesh readVtkLegacy(const std::string& path);

// VTK XML UnstructuredGrid (.vtu): ASCII, inline base64, appended raw and
// base64, zlib-compressed blocks.
LoadedMesh readVtu(const std::string& path);

// PLOT3D grid (.xyz) and optional solution (.q). Single or multiple grids,
// with or without IBLANK, with or without Fortran record markers, float32
// or float64, either byte order: all detected from the content. With a
// solution the point fields are density, momentum (3 components), energy,
// and the derived pressure, temperature, velocity (3), velocity_magnitude,
// mach (ideal gas, gamma = 1.4).
LoadedMesh readPlot3d(const std::string& gridPath, const std::string& solutionPath);

// Any of the above, recognised by content, not by extension.
LoadedMesh readMeshFile(const std::string& path);

}  // namespace cellproj
