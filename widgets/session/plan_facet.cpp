// The Workbench's plan facet: each method forwards to the Workbench that owns the facet, where
// the work and its state live (workbench_execution.cpp; the edits to its PlanEditing, the reads
// of the execution to its ExecutionController). The signals are relayed in Workbench's constructor.
#include "session/plan_facet.h"

#include "session/workbench.h"

#include <algorithm>

namespace gw::ui {

const document::PlanDraft& WorkbenchPlanFacet::draft() const { return wb_.draft(); }
// Under a re-plan's review the executed steps are locked and the rows stay the review's rows.
bool WorkbenchPlanFacet::setAction(int row, const QString& text) {
  return !wb_.replanRefusesEdit(row, false) && wb_.editing_.setAction(row, text);
}
bool WorkbenchPlanFacet::setDescription(int row, const QString& text) {
  return !wb_.replanRefusesEdit(row, false) && wb_.editing_.setDescription(row, text);
}
bool WorkbenchPlanFacet::insertStep(int row, const QString& text) {
  return !wb_.replanRefusesEdit(row, true) && wb_.editing_.insertStep(row, text);
}
bool WorkbenchPlanFacet::removeStep(int row) { return !wb_.replanRefusesEdit(row, true) && wb_.editing_.removeStep(row); }
bool WorkbenchPlanFacet::moveStep(int from, int to) {
  return !wb_.replanRefusesEdit(std::min(from, to), true) && wb_.editing_.moveStep(from, to);
}
bool WorkbenchPlanFacet::approve(int row) { return wb_.editing_.approve(row); }
bool WorkbenchPlanFacet::reject(int row) { return wb_.editing_.reject(row); }
// Under a re-plan's review each changed and added step is approved on its own.
bool WorkbenchPlanFacet::approveAll() { return !wb_.replanRefusesApproveAll() && wb_.editing_.approveAll(); }
bool WorkbenchPlanFacet::rejectAll() { return wb_.editing_.rejectAll(); }
bool WorkbenchPlanFacet::canUndo() const { return wb_.editing_.undoStack().canUndo(); }
bool WorkbenchPlanFacet::canRedo() const { return wb_.editing_.undoStack().canRedo(); }
QString WorkbenchPlanFacet::undoText() const { return wb_.editing_.undoStack().undoText(); }
void WorkbenchPlanFacet::undo() { wb_.undo(); }
void WorkbenchPlanFacet::redo() { wb_.redo(); }
Status WorkbenchPlanFacet::send() { return wb_.send(); }
QString WorkbenchPlanFacet::lastSentPath() const { return wb_.lastSent_; }
void WorkbenchPlanFacet::stop() { wb_.stop(); }
QString WorkbenchPlanFacet::targetDescription() const { return wb_.execution_.targetDescription(); }
bool WorkbenchPlanFacet::executing() const { return wb_.execution_.running(); }
int WorkbenchPlanFacet::executingStep() const { return wb_.execution_.currentStep(); }
std::optional<robot::ArmState> WorkbenchPlanFacet::armState() const { return wb_.execution_.armState(); }
std::optional<robot::Approval> WorkbenchPlanFacet::approvalInForce() const {
  return wb_.execution_.authority().current();
}
void WorkbenchPlanFacet::selectStep(int row) { wb_.selectStep(row); }
int WorkbenchPlanFacet::selectedStep() const { return wb_.selectedStep_; }
StepTrace WorkbenchPlanFacet::trace(int row) const { return wb_.trace(row); }

}  // namespace gw::ui

namespace gw::ui {

bool WorkbenchPlanFacet::canReplan() const { return wb_.replanBlocker().isEmpty(); }
QString WorkbenchPlanFacet::replanBlocker() const { return wb_.replanBlocker(); }
int WorkbenchPlanFacet::replanFromStepNumber() const {
  return wb_.lastRun_ ? static_cast<int>(wb_.lastRun_->done) + 1 : -1;
}
Status WorkbenchPlanFacet::replanFromStep() { return wb_.replanFromStep(); }
const ReplanReview* WorkbenchPlanFacet::replanReview() const { return wb_.replan_ ? &wb_.replan_->review : nullptr; }
Status WorkbenchPlanFacet::confirmReplan() { return wb_.confirmReplan(); }
Status WorkbenchPlanFacet::rejectReplan() { return wb_.rejectReplan(); }

}  // namespace gw::ui
