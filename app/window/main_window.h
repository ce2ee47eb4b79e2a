// The workbench's main window: composes the task bar, the docks (image, 3D, dialogue, plan,
// frames), the menus with every action and shortcut, and the status bar. Behaviour lives in the
// widgets and in the Workbench document; this class only puts them together.
#pragma once

#include "session/workbench.h"

#include <QMainWindow>

class QDockWidget;

namespace gw::ui {
class DialoguePanel;
class ExecutionPanel;
class FramesPanel;
class ImagePanel;
class PlanEditor;
class ScenePanel;
class StatusBoard;
class TaskBar;
}  // namespace gw::ui

namespace gw::app {

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `persist`: read and write the layout and settings in the user's QSettings. The screenshot
  // command turns it off so that its pictures never depend on a user's saved layout.
  explicit MainWindow(bool persist, QWidget* parent = nullptr);
  ~MainWindow() override;

  ui::Workbench& workbench() { return *workbench_; }
  ui::TaskBar& taskBar() { return *taskBar_; }
  // File > Save as evaluation case: the frame as perceived (with the operator's marker moves),
  // the task and the plan in the editor (the reference) into `dir`, for `eval --cases`.
  Status saveEvaluationCase(const QString& dir);

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  bool persist_;
  ui::Workbench* workbench_;
  ui::TaskBar* taskBar_;
  ui::ImagePanel* image_;
  ui::ScenePanel* scene_;
  ui::DialoguePanel* dialogue_;
  ui::PlanEditor* plan_;
  ui::FramesPanel* frames_;
  ui::ExecutionPanel* execution_;
  ui::StatusBoard* status_;
  QList<QDockWidget*> docks_;

  QDockWidget* addDock(QWidget* panel, const QString& title, const QString& name, Qt::DockWidgetArea area);
  void defaultLayout();
  void createMenus();
  void openSettings();
  void openLiveStream();
  void openFoxgloveStream();
  void askEvaluationCaseFolder();
  void updateTitle();
  void showOpenRefused(const QString& message);
};

}  // namespace gw::app
