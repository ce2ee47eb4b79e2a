#include "session/resources.h"

#include <QtGlobal>

// Q_INIT_RESOURCE must be used outside any namespace.
static void registerGroundworkResources() { Q_INIT_RESOURCE(groundwork); }

namespace gw::ui {

void initResources() {
  static const bool once = [] {
    registerGroundworkResources();
    return true;
  }();
  (void)once;
}

}  // namespace gw::ui
