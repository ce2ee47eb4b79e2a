// The workbench's plan as panels see it: the draft and its editing (each edit one step on the
// undo stack that marker moves, names and calibrations share), the selected step and what it
// leads back to, sending the plan to the robot target, the execution as it runs and the stop key.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
// It hands out no owner (the plan editing, the execution controller): the one way to the arm is
// send(), which records the plan and its approval in the outbox.
#pragma once

#include "core/result.h"
#include "document/execution_controller.h"  // the execution's types (ExecutionEvent's metatype)
#include "document/plan_draft.h"
#include "robot/approval.h"
#include "robot/execution.h"
#include "robot/sim_arm.h"
#include "session/replan_review.h"

#include <Eigen/Core>
#include <QObject>
#include <QString>

#include <optional>

namespace gw::ui {

// Where a plan step leads back to: its marker, its target point and the dialogue entry.
struct StepTrace {
  int row = -1;
  int objectIndex = -1;                      // into SceneState::markers(); -1 when none
  std::optional<Eigen::Vector3d> target;     // the simulated effector after the step
  int iteration = -1;                        // the loop iteration it came from
  bool closedAfter = false;                  // gripper closed after the step
};

class PlanFacet : public QObject {
  Q_OBJECT

 public:
  virtual const document::PlanDraft& draft() const = 0;

  // The operator's edits. Each returns false (and emits editRefused) when the draft refuses it;
  // an edit is one undo step, approving and rejecting never are (session/plan_editing.h).
  virtual bool setAction(int row, const QString& text) = 0;
  virtual bool setDescription(int row, const QString& text) = 0;
  virtual bool insertStep(int row, const QString& text) = 0;
  virtual bool removeStep(int row) = 0;
  virtual bool moveStep(int from, int to) = 0;
  virtual bool approve(int row) = 0;
  virtual bool reject(int row) = 0;
  virtual bool approveAll() = 0;
  virtual bool rejectAll() = 0;
  // The one undo stack of the sitting: plan edits, marker moves, object names, calibrations.
  virtual bool canUndo() const = 0;
  virtual bool canRedo() const = 0;
  virtual QString undoText() const = 0;  // what Undo would take back; "" when nothing
  virtual void undo() = 0;
  virtual void redo() = 0;

  // Hands the plan to the robot target (settings: the simulated arm or rosbridge) when, and only
  // when, the draft allows it, under an approval bound to this frame's scene and the operator;
  // records the sent plan and its approval in the outbox folder.
  virtual Status send() = 0;
  virtual QString lastSentPath() const = 0;
  // The stop key: stops the arm, cancels the loop and voids every approval.
  virtual void stop() = 0;

  // The execution, read only: where the plan goes, whether the arm runs and which step, the
  // simulated arm's state, the approval in force.
  virtual QString targetDescription() const = 0;
  virtual bool executing() const = 0;
  virtual int executingStep() const = 0;  // 0-based, -1 when none
  virtual std::optional<robot::ArmState> armState() const = 0;
  virtual std::optional<robot::Approval> approvalInForce() const = 0;

  virtual void selectStep(int row) = 0;
  virtual int selectedStep() const = 0;
  virtual StepTrace trace(int row) const = 0;

  // Re-planning after a stopped run (issue 25): the steps after the K that ran are planned again
  // on the newest view of the cell (the watch's, else a newer frame), in the background as the
  // loop runs (cancel stops it). The result is a review (session/replan_review.h) shown in the
  // plan editor as a diff: the operator approves its changed and added steps, confirms the whole,
  // and Send goes on from step K+1 (the approval unit with `approve --from-step` semantics);
  // rejecting it restores the plan and the scene from before. A facet without re-planning (a
  // panel test's fake) keeps these defaults.
  virtual bool canReplan() const { return false; }
  virtual QString replanBlocker() const { return tr("re-planning is not available here"); }
  virtual int replanFromStepNumber() const { return -1; }  // K+1 (1-based), -1 when nothing ran
  virtual Status replanFromStep() { return makeError("re-planning is not available here"); }
  virtual const ReplanReview* replanReview() const { return nullptr; }
  virtual Status confirmReplan() { return makeError("no re-plan to confirm"); }
  virtual Status rejectReplan() { return makeError("no re-plan to reject"); }

 signals:
  void stepSelected(int row);
  void planSent(const QString& path);
  // A new input cleared the draft, the dialogue and the execution (`why` says so).
  void startedAfresh(const QString& why);
  // Before and after every change of the draft (edits, undo, redo, approvals, scene changes);
  // `structural`: steps were added, removed, moved or replaced.
  void draftAboutToChange(bool structural);
  void draftChanged(bool structural);
  void editRefused(const QString& message);
  void undoChanged();  // canUndo(), canRedo() or undoText() changed
  // The execution's events, as document::ExecutionController gives them.
  void executionProgressed(const gw::robot::ExecutionEvent& e);
  void executionRunningChanged(bool running);
  void armMoved();  // armState() changed
  void linkStatus(bool ok, const QString& text);  // the robot link's health, one line
  // A re-plan became possible or not, started, arrived, was confirmed, rejected or sent.
  void replanChanged();

 protected:
  explicit PlanFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
