// The task bar: the task text, strategy (direct / iterative), backend and model, confidence
// weights preset, and the Run / Cancel / Stop actions with their shortcuts.
#pragma once

#include <QWidget>

class QAction;
class QComboBox;
class QHBoxLayout;
class QLineEdit;

namespace gw::ui {

class Workbench;

class TaskBar : public QWidget {
  Q_OBJECT

 public:
  explicit TaskBar(Workbench& workbench, QWidget* parent = nullptr);

  QLineEdit& taskEdit() { return *task_; }
  QAction* runAction() const { return run_; }
  QAction* cancelAction() const { return cancel_; }
  QAction* stopAction() const { return stop_; }
  // Shows the workbench's settings (after the settings dialog changed them).
  void syncFromSettings();

 private:
  Workbench& workbench_;
  QLineEdit *task_, *model_;
  QComboBox *strategy_, *backend_, *weights_;
  QAction *run_, *cancel_, *stop_;

  void createActions(QHBoxLayout* layout);
  void connectControls();
  void pushSettings();
  void refresh();
};

}  // namespace gw::ui
