// The Workbench's loop facet: each method forwards to the Workbench that owns the facet, where
// the work and its state live (workbench_loop.cpp).
#include "session/loop_facet.h"

#include "session/workbench.h"

namespace gw::ui {

QString WorkbenchLoopFacet::task() const { return wb_.task_; }
void WorkbenchLoopFacet::setTask(const QString& task) { wb_.task_ = task; }
Status WorkbenchLoopFacet::run(const QString& task) { return wb_.run(task); }
void WorkbenchLoopFacet::cancel() { wb_.cancel(); }
bool WorkbenchLoopFacet::running() const { return wb_.running(); }
const document::DialogueLog& WorkbenchLoopFacet::dialogue() const { return wb_.dialogue_; }
const std::optional<loop::LoopOutcome>& WorkbenchLoopFacet::outcome() const { return wb_.outcome_; }

}  // namespace gw::ui
