// `cellproj scene MESH [--field NAME] [--time-step N]`: the scene `render` and `view` make
// of a mesh file given without one (engine/io/scene.h defaultSceneText),
// on stdout, to start editing from: `cellproj scene FILE > s.toml`.
#include <cstdio>
#include <string>
#include <vector>

#include "cmd/command_line.h"
#include "engine/core/error.h"
#include "engine/io/scene.h"

namespace cellproj {

int runScene(const std::vector<std::string>& args) {
  const std::string command = "cellproj scene";
  std::string meshPath;
  MeshChoice choice;
  ArgumentReader reader(command, args);
  while (reader.next())
    if (!reader.meshOption(&choice)) reader.positional(&meshPath);
  if (meshPath.empty()) throw InputError(command, "command line", "scene needs a mesh file");
  const std::string text = defaultSceneText(meshPath, choice);
  // Checked as any scene is before it is printed.
  loadSceneText(text, meshPath, {});
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace cellproj
