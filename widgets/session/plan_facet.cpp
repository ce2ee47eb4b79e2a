// The plan facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/plan_facet.h"

#include "session/workbench.h"

namespace gw::ui {

PlanEditing& PlanFacet::editing() { return wb_.editing_; }
const PlanEditing& PlanFacet::editing() const { return wb_.editing_; }
const document::PlanDraft& PlanFacet::draft() const { return wb_.draft(); }
Status PlanFacet::send() { return wb_.send(); }
QString PlanFacet::lastSentPath() const { return wb_.lastSent_; }
document::ExecutionController& PlanFacet::execution() { return wb_.execution_; }
const document::ExecutionController& PlanFacet::execution() const { return wb_.execution_; }
void PlanFacet::stop() { wb_.stop(); }
void PlanFacet::selectStep(int row) { wb_.selectStep(row); }
int PlanFacet::selectedStep() const { return wb_.selectedStep_; }
StepTrace PlanFacet::trace(int row) const { return wb_.trace(row); }

}  // namespace gw::ui
