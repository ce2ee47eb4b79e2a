// The operator's edits of the plan draft as undoable commands: one QUndoCommand per edit, each
// applied through PlanDraft so that a refused edit never reaches the undo stack. Approving and
// rejecting are never undo steps: an undo cannot take an approval back into force, a redo cannot
// give one the operator did not give again (reject a step to take its approval back). Every
// decision (an edit, its undo or redo, an approval, a rejection) goes to the decision listener.
#pragma once

#include "document/plan_draft.h"

#include <nlohmann/json.hpp>

#include <QObject>
#include <QString>
#include <QUndoStack>

#include <functional>

namespace gw::ui {

class PlanEditing : public QObject {
  Q_OBJECT

 public:
  explicit PlanEditing(QObject* parent = nullptr);

  document::PlanDraft& draft() { return draft_; }
  const document::PlanDraft& draft() const { return draft_; }
  QUndoStack& undoStack() { return stack_; }
  const QUndoStack& undoStack() const { return stack_; }

  // Each returns false (and emits editRefused) when the draft refuses the edit.
  bool setAction(int row, const QString& text);
  bool setDescription(int row, const QString& text);
  bool insertStep(int row, const QString& text);
  bool removeStep(int row);
  bool moveStep(int from, int to);
  bool approve(int row);
  bool reject(int row);
  bool approveAll();
  bool rejectAll();

  // Told of every operator decision: "edit", "approve" or "reject" (the archive's kinds), what it
  // was ("Edit step 2", "undo: Edit step 2"), and the plan before and after (VLM output format).
  using DecisionListener = std::function<void(const std::string& decision, const std::string& note,
                                              const nlohmann::json& before, const nlohmann::json& after)>;
  void setDecisionListener(DecisionListener listener) { decided_ = std::move(listener); }

  // A new plan from the loop: not an operator edit, so the undo history starts again.
  void loadPlan(const plan::Plan& plan, int sourceIteration);
  void clearPlan();

 signals:
  void editRefused(const QString& message);
  // After every change of the draft (edits, undo, redo, approvals, scene changes).
  void draftChanged(bool structural);
  void draftAboutToChange(bool structural);

 private:
  friend class SnapshotCommand;
  bool pushEdit(const QString& label, const std::function<Status()>& edit);
  bool applyApproval(const QString& decision, const QString& label, const std::function<Status()>& edit);
  void decided(const QString& decision, const QString& note, const nlohmann::json& before,
               const nlohmann::json& after) const {
    if (decided_) decided_(decision.toStdString(), note.toStdString(), before, after);
  }
  DecisionListener decided_;

  document::PlanDraft draft_;
  QUndoStack stack_;
};

}  // namespace gw::ui
