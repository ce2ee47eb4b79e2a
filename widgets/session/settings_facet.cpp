// The settings facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/settings_facet.h"

#include "session/workbench.h"

namespace gw::ui {

const WorkbenchSettings& SettingsFacet::get() const { return wb_.settings_; }
void SettingsFacet::set(const WorkbenchSettings& settings) { wb_.setSettings(settings); }

}  // namespace gw::ui
