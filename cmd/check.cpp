#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace cellproj {
int runCheck(const std::vector<std::string>& args) {
  if (args.empty()) throw InputError("cellproj", "command line", "check needs a MESH or SCENE.toml");
  return 0;
}
}  // namespace cellproj
