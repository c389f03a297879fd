#include "engine/io/readers.h"

#include <cstring>

#include "engine/io/bytes.h"

namespace cellproj {

LoadedMesh readMeshFile(const std::string& path) {
  std::vector<uint8_t> head;
  {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path, "", concat("cannot open: ", std::strerror(errno)));
    head.resize(256);
    head.resize(std::fread(head.data(), 1, head.size(), file));
    std::fclose(file);
  }
  const std::string text(head.begin(), head.end());
  if (text.rfind("# vtk DataFile", 0) == 0) return readVtkLegacy(path);
  const size_t firstTag = text.find('<');
  if (firstTag != std::string::npos && text.find("VTKFile", firstTag) != std::string::npos) return readVtu(path);
  if (head.empty()) throw InputError(path, "", "empty file");
  // PLOT3D has no magic number: whatever is left must parse as a grid.
  return readPlot3d(path, "");
}

}  // namespace cellproj
