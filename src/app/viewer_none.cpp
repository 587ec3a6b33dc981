// `sag view` when sag was built without GLFW (CMake found no glfw3): says so.
#include "app/viewer.h"

namespace sag::app {

bool viewerAvailable() { return false; }

int runViewer(const Scenario&, const ViewerOptions&) {
  throw InputError("sag view: this sag was built without GLFW, so it has no viewer (install libglfw3-dev, e.g. "
                   "scripts/install-deps.sh, and configure and build again)");
}

}  // namespace sag::app
