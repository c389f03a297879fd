#include "engine/core/error.h"
#include "engine/io/readers.h"

namespace cellproj {
LoadedMesh readVtu(const std::string& path) { throw InputError(path, "", "VTK XML reader not implemented yet"); }
}  // namespace cellproj
