// The execution dock: where the plan goes (the simulated arm or the rosbridge URL) and the link's
// state, each sent step with its progress (the one the arm runs highlighted), the run's events,
// and Stop, which stops the arm at once and voids the approval. After a stopped run, "Re-plan from
// step K+1" (Ctrl+Shift+R; also in the main window's Plan menu and task toolbar) re-plans the
// steps left on the newest view of the cell (PlanFacet::replanFromStep).
#pragma once

#include "robot/execution.h"

#include <QWidget>

class QAction;
class QLabel;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;

namespace gw::ui {

class PlanFacet;
class StatusFacet;

class ExecutionPanel : public QWidget {
  Q_OBJECT

 public:
  // Reads the plan as sent and its execution, and the robot's status; Stop is the plan's stop key.
  ExecutionPanel(PlanFacet& plan, const StatusFacet& statuses, QWidget* parent = nullptr);

  QListWidget& steps() { return *steps_; }
  QString linkText() const;
  QString stateText() const;
  QPushButton& stopButton() { return *stop_; }
  QString logText() const;
  QAction* replanAction() const { return replan_; }
  QPushButton& replanButton() { return *replanButton_; }

 private:
  PlanFacet& plan_;
  QLabel* target_;
  QLabel* link_;
  QLabel* state_;
  QListWidget* steps_;
  QProgressBar* progress_;
  QPlainTextEdit* log_;
  QPushButton* stop_;
  QAction* replan_;
  QPushButton* replanButton_;
  void refreshReplan();

  void onSent();
  void onEvent(const robot::ExecutionEvent& e);
  void markStep(int row, const QString& state, const QColor& colour);
  void appendLog(const QString& line);
};

}  // namespace gw::ui
