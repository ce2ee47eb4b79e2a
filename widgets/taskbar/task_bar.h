// The task bar: the task text, strategy (direct / iterative), backend and model, confidence
// weights preset, and the Run / Cancel / Stop actions with their shortcuts.
#pragma once

#include <QWidget>

class QAction;
class QComboBox;
class QHBoxLayout;
class QLineEdit;

namespace gw::ui {

class InputFacet;
class LoopFacet;
class PlanFacet;
class SceneFacet;
class SettingsFacet;
class StatusFacet;

class TaskBar : public QWidget {
  Q_OBJECT

 public:
  // Runs and cancels the loop on its task; Stop is the plan's stop key; the strategy, backend, model
  // and weights are settings. Run is enabled once a scene is perceived and nothing is busy; the
  // task text follows an opened input's task.
  TaskBar(LoopFacet& loop, PlanFacet& plan, const SceneFacet& scene, const InputFacet& input,
          const StatusFacet& statuses, SettingsFacet& settings, QWidget* parent = nullptr);

  QLineEdit& taskEdit() { return *task_; }
  QAction* runAction() const { return run_; }
  QAction* cancelAction() const { return cancel_; }
  QAction* stopAction() const { return stop_; }
  // Shows the workbench's settings (after the settings dialog changed them).
  void syncFromSettings();

 private:
  LoopFacet& loop_;
  PlanFacet& plan_;
  const SceneFacet& scene_;
  const InputFacet& input_;
  const StatusFacet& statuses_;
  SettingsFacet& settings_;
  QLineEdit *task_, *model_;
  QComboBox *strategy_, *backend_, *weights_;
  QAction *run_, *cancel_, *stop_;

  void createActions(QHBoxLayout* layout);
  void connectControls();
  void pushSettings();
  void refresh();
};

}  // namespace gw::ui
