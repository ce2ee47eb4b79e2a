// The workbench's plan as panels see it: the draft and its editing (undo stack included), the
// selected step and what it leads back to, sending the plan to the robot target, the execution
// and the stop key.
#pragma once

#include "core/result.h"
#include "document/execution_controller.h"
#include "plan/plan_editing.h"

#include <Eigen/Core>
#include <QObject>
#include <QString>

#include <optional>

namespace gw::ui {

class Workbench;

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
  PlanEditing& editing();
  const PlanEditing& editing() const;
  const document::PlanDraft& draft() const;
  // Hands the plan to the robot target (settings: the simulated arm or rosbridge) when, and only
  // when, the draft allows it, under an approval bound to this frame's scene and the operator;
  // records the sent plan and its approval in the outbox folder.
  Status send();
  QString lastSentPath() const;
  document::ExecutionController& execution();
  const document::ExecutionController& execution() const;
  // The stop key: stops the arm, cancels the loop and voids every approval.
  void stop();

  void selectStep(int row);
  int selectedStep() const;
  StepTrace trace(int row) const;

 signals:
  void stepSelected(int row);
  void planSent(const QString& path);
  // A new input cleared the draft, the dialogue and the execution (`why` says so).
  void startedAfresh(const QString& why);

 private:
  friend class Workbench;
  explicit PlanFacet(Workbench& wb) : wb_(wb) {}
  Workbench& wb_;
};

}  // namespace gw::ui
