// The statuses facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/status_facet.h"

#include "session/workbench.h"

namespace gw::ui {

document::ComponentStatus StatusFacet::status(document::Component c) const { return wb_.status(c); }

}  // namespace gw::ui
