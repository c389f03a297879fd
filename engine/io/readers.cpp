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
  // Formats recognised by their magic numbers but not read (yet): say so
  // rather than report a PLOT3D layout that does not fit.
  if (text.rfind("CDF\x01", 0) == 0 || text.rfind("CDF\x02", 0) == 0 || text.rfind("CDF\x05", 0) == 0)
    throw InputError(path, atByte(0), "a netCDF file (Exodus II?): not supported yet (VTK legacy, VTK XML .vtu and PLOT3D are)");
  if (text.rfind("\x89HDF\r\n\x1a\n", 0) == 0)
    throw InputError(path, atByte(0), "an HDF5 file (Silo, Exodus II/netCDF-4?): not supported yet (VTK legacy, VTK XML .vtu and PLOT3D are)");
  if (text.rfind("!<<PDB:", 0) == 0)
    throw InputError(path, atByte(0), "a PDB file (Silo): not supported yet (VTK legacy, VTK XML .vtu and PLOT3D are)");
  // PLOT3D has no magic number: whatever is left must parse as a grid.
  return readPlot3d(path, "");
}

}  // namespace cellproj
