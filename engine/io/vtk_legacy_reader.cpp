#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
LoadedMesh readVtkLegacy(const std::string& path) { throw InputError(path, "", "VTK legacy reader not implemented yet"); }
}  // namespace cellproj
