// The operator's edits of the plan draft as undoable commands: one QUndoCommand per edit, each
// applied through PlanDraft so that a refused edit never reaches the undo stack.
#pragma once

#include "document/plan_draft.h"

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

  // A new plan from the loop: not an operator edit, so the undo history starts again.
  void loadPlan(const plan::Plan& plan, int sourceIteration);
  void clearPlan();

 signals:
  void editRefused(const QString& message);
  // After every change of the draft (edits, undo, redo, approvals, scene changes).
  void draftChanged(bool structural);
  void draftAboutToChange(bool structural);

 private:
  bool pushEdit(const QString& label, const std::function<Status()>& edit);
  bool pushApproval(const QString& label, const std::function<Status()>& edit);

  document::PlanDraft draft_;
  QUndoStack stack_;
};

}  // namespace gw::ui
