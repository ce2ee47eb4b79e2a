// The Workbench's status facet: forwards to the Workbench that owns the facet, which sets the
// statuses (workbench.cpp).
#include "session/status_facet.h"

#include "session/workbench.h"

namespace gw::ui {

document::ComponentStatus WorkbenchStatusFacet::status(document::Component c) const { return wb_.status(c); }

}  // namespace gw::ui
