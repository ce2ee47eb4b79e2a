// The loop facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/loop_facet.h"

#include "session/workbench.h"

namespace gw::ui {

QString LoopFacet::task() const { return wb_.task_; }
void LoopFacet::setTask(const QString& task) { wb_.task_ = task; }
Status LoopFacet::run(const QString& task) { return wb_.run(task); }
void LoopFacet::cancel() { wb_.cancel(); }
bool LoopFacet::running() const { return wb_.running(); }
const document::DialogueLog& LoopFacet::dialogue() const { return wb_.dialogue_; }
const std::optional<loop::LoopOutcome>& LoopFacet::outcome() const { return wb_.outcome_; }

}  // namespace gw::ui
