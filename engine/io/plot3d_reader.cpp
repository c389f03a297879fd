#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
LoadedMesh readPlot3d(const std::string& gridPath, const std::string&) {
  throw InputError(gridPath, "", "PLOT3D reader not implemented yet");
}
}  // namespace cellproj
