#include "engine/io/readers.h"

#include <cstring>

#include "engine/io/bytes.h"

namespace cellproj {

uint64_t timeStepIndex(const std::string& path, int64_t requested, uint64_t count) {
  if (count == 0) {
    if (requested != -1 && requested != 0) throw InputError(path, "key mesh.time_step", "the file has no time steps");
    return 0;
  }
  const int64_t steps = int64_t(count);
  const int64_t index = requested < 0 ? steps + requested : requested;
  if (index < 0 || index >= steps)
    throw InputError(path, "key mesh.time_step",
                     concat("time step ", requested, " of ", steps, " (0 to ", steps - 1, ", or negative from the last)"));
  return uint64_t(index);
}

LoadedMesh readMeshFile(const std::string& path, const ReadOptions& options) {
  std::vector<uint8_t> head;
  {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path, "", concat("cannot open: ", std::strerror(errno)));
    head.resize(256);
    head.resize(std::fread(head.data(), 1, head.size(), file));
    std::fclose(file);
  }
  const std::string text(head.begin(), head.end());
  if (text.rfind("# vtk DataFile", 0) == 0) return readVtkLegacy(path, options);
  const size_t firstTag = text.find('<');
  if (firstTag != std::string::npos && text.find("VTKFile", firstTag) != std::string::npos) return readVtu(path, options);
  if (head.empty()) throw InputError(path, "", "empty file");
  if (text.rfind("CDF\x01", 0) == 0 || text.rfind("CDF\x02", 0) == 0 || text.rfind("CDF\x05", 0) == 0)
    return readExodus(path, options);
  // HDF5: SILO's HDF5 driver, or netCDF-4, which Debian's libexodusII
  // (built against netCDF without netCDF-4) cannot open; readSilo says which.
  if (text.rfind("!<<PDB:", 0) == 0 || text.rfind("\x89HDF\r\n\x1a\n", 0) == 0) return readSilo(path, options);
  // PLOT3D has no magic number: whatever is left must parse as a grid.
  return readPlot3d(path, "");
}

}  // namespace cellproj
