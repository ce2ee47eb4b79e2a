// The X connections the 3D view renders through. Kept apart: Xlib's macros (None, Status, Bool)
// must not meet the rest of the code base.
//
// An X server that has just lost its last client resets itself (Xvfb without -noreset does), and
// a connection asked for in that moment is refused; VTK's GLX window aborts the process when its
// own XOpenDisplay fails. So the scene opens the connection here, with a few tries, and hands it
// to VTK; when none opens, the 3D view shows that it cannot render instead of the process ending.
#include "scene3d/offscreen_scene.h"

#include <X11/Xlib.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace gw::ui {

std::shared_ptr<void> openRenderDisplay() {
  const char* name = std::getenv("DISPLAY");
  if (!name || !*name) return nullptr;
  constexpr int kTries = 20;  // about a second in all: a server's reset takes milliseconds
  for (int attempt = 0; attempt < kTries; ++attempt) {
    if (Display* d = XOpenDisplay(nullptr))
      return std::shared_ptr<void>(d, [](void* p) { XCloseDisplay(static_cast<Display*>(p)); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return nullptr;
}

bool renderingAvailable() {
  static const bool available = openRenderDisplay() != nullptr;
  return available;
}

}  // namespace gw::ui
