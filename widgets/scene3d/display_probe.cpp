// Kept apart: Xlib's macros (None, Status, Bool) must not meet the rest of the code base.
#include <X11/Xlib.h>

#include <cstdlib>

namespace gw::ui {

bool renderingAvailable() {
  static const bool available = [] {
    const char* name = std::getenv("DISPLAY");
    if (!name || !*name) return false;
    Display* d = XOpenDisplay(nullptr);
    if (!d) return false;
    XCloseDisplay(d);
    return true;
  }();
  return available;
}

}  // namespace gw::ui
