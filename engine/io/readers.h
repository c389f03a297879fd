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
  // "vtk-legacy-ascii", "vtk-legacy-binary", "vtu", "plot3d", "exodus", "silo", "generator"
  std::string format;
  uint64_t blocks = 1;  // PLOT3D grids, Exodus element blocks, SILO multimesh blocks; 1 otherwise
  // Files with time steps (Exodus) or states (SILO): how many, which one
  // was read (0 first) and its time; timeSteps 0 for files without.
  uint64_t timeSteps = 0, timeStep = 0;
  double time = 0;
  // Exodus: the displacement added to the coordinates (a nodal vector
  // field's name), empty for none.
  std::string displacement;
  // SILO materials, by name (or number): listed, not used.
  std::vector<std::string> materials;
  // What a reader left out and went on without: fields that would not
  // parse and are not the scene's (ReadOptions::field).
  std::vector<std::string> warnings;
};

// What the scene asks of a reader.
struct ReadOptions {
  // mesh.time_step: the time step (Exodus) or state (SILO) to read, 0 the
  // first, negative counting back from the last (-1, the default).
  int64_t timeStep = -1;
  // mesh.field: a field that fails to parse is skipped with a warning
  // unless it is this one (empty: the scene takes the first field, so any
  // failure fails)...
  std::string field;
  // ... or whatever it is (cellproj check; a first look at a file, which
  // takes the first field that reads).
  bool skipAnyBadField = false;
  // mesh.displacements: Exodus displacements added to the coordinates (as
  // ParaView's "Apply Displacements", on by default).
  bool applyDisplacements = true;

  bool mustRead(const std::string& name) const { return !skipAnyBadField && (field.empty() || field == name); }
};

// VTK legacy (.vtk): ASCII and BINARY; UNSTRUCTURED_GRID (classic CELLS and
// the 5.1 OFFSETS/CONNECTIVITY layout) and STRUCTURED_GRID.
LoadedMesh readVtkLegacy(const std::string& path, const ReadOptions& options = {});

// VTK XML UnstructuredGrid (.vtu): ASCII, inline base64, appended raw and
// base64, zlib-compressed blocks.
LoadedMesh readVtu(const std::string& path, const ReadOptions& options = {});

// PLOT3D grid (.xyz) and optional solution (.q). Single or multiple grids,
// with or without IBLANK, with or without Fortran record markers, float32
// or float64, either byte order: all detected from the content. With a
// solution the point fields are density, momentum (3 components), energy,
// and the derived pressure, temperature, velocity (3), velocity_magnitude,
// mach (ideal gas, gamma = 1.4).
LoadedMesh readPlot3d(const std::string& gridPath, const std::string& solutionPath);

// Exodus II (.e, .exo, .ex2): element blocks as their corners, nodal and
// element variables at one time step (engine/io/exodus_reader.cpp).
LoadedMesh readExodus(const std::string& path, const ReadOptions& options);

// SILO (PDB or HDF5): ucd zoo meshes, 3-D curvilinear quad meshes and
// multimeshes of them; node and zone variables; time states as
// directories (engine/io/silo_reader.cpp).
// An HDF5 file libsilo cannot open is said to be a damaged SILO file or a
// netCDF-4 one.
LoadedMesh readSilo(const std::string& path, const ReadOptions& options);

// For the readers of files with time steps: the index (0 first) that
// `requested` (ReadOptions::timeStep: negative counts back from the last)
// names among `count` steps; InputError at key mesh.time_step when there is
// no such step. A file without steps (count 0) takes only the defaults, -1
// and 0 (and returns 0).
uint64_t timeStepIndex(const std::string& path, int64_t requested, uint64_t count);

// Any of the above, recognised by content, not by extension.
LoadedMesh readMeshFile(const std::string& path, const ReadOptions& options = {});

}  // namespace cellproj
