// The Workbench's settings facet: each method forwards to the Workbench that owns the facet,
// where the settings are applied (workbench.cpp).
#include "session/settings_facet.h"

#include "session/workbench.h"

namespace gw::ui {

const WorkbenchSettings& WorkbenchSettingsFacet::get() const { return wb_.settings_; }
void WorkbenchSettingsFacet::set(const WorkbenchSettings& settings) { wb_.setSettings(settings); }

}  // namespace gw::ui
