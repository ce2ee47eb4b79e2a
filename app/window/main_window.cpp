#include "window/main_window.h"

#include "calibration/calibrate_dialog.h"
#include "common/resources.h"
#include "common/status_board.h"
#include "dialogue/dialogue_panel.h"
#include "execution/execution_panel.h"
#include "frames/frames_panel.h"
#include "image/image_panel.h"
#include "plan/plan_editor.h"
#include "scene3d/scene_view.h"
#include "settings/settings_dialog.h"
#include "taskbar/task_bar.h"
#include "layout/dock_layout.h"
#include "session/file_dialogs.h"

#include "eval/authored_case.h"

#include <QAction>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QFileInfo>
#include <QMessageBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QInputDialog>
#include <QLineEdit>
#include <QMenuBar>
#include <QMimeData>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>

namespace gw::app {
namespace {

// Bumped whenever the set of docks changes, so that an old saved layout is not applied.
constexpr int kLayoutVersion = 2;

ui::WorkbenchSettings startupSettings(bool persist) {
  if (!persist) return ui::defaultSettings();
  QSettings store;
  ui::ApiKeyStore keys = ui::keyStoreBeside(store);
  return ui::loadSettings(store, ui::defaultSettings(), &keys);
}

}  // namespace

MainWindow::MainWindow(bool persist, QWidget* parent)
    : QMainWindow(parent), persist_(persist), workbench_(new ui::Workbench(startupSettings(persist), this)) {
  setWindowTitle(tr("Groundwork"));
  setWindowIcon(ui::icon(QStringLiteral("app")));
  setAcceptDrops(true);
  setDockNestingEnabled(true);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks | QMainWindow::AllowTabbedDocks);
  ui::Workbench& wb = *workbench_;
  taskBar_ = new ui::TaskBar(wb.loop(), wb.plan(), wb.scene(), wb.input(), wb.statuses(), wb.settings(), this);
  auto* bar = addToolBar(tr("Task"));
  bar->setObjectName(QStringLiteral("taskToolBar"));
  bar->setMovable(false);
  bar->addWidget(taskBar_);

  image_ = new ui::ImagePanel(wb.scene(), wb.loop(), wb.plan(), this);
  scene_ = new ui::ScenePanel(wb.scene(), wb.plan(), wb.settings(), this);
  dialogue_ = new ui::DialoguePanel(wb.loop(), wb.plan(), wb.settings(), this);
  plan_ = new ui::PlanEditor(wb.plan(), wb.loop(), wb.statuses(), this);
  frames_ = new ui::FramesPanel(wb.input(), wb.scene(), wb.loop(), wb.statuses(), this);
  execution_ = new ui::ExecutionPanel(wb.plan(), wb.statuses(), this);

  addDock(image_, tr("Image"), QStringLiteral("imageDock"), Qt::LeftDockWidgetArea);
  addDock(scene_, tr("3D view"), QStringLiteral("sceneDock"), Qt::LeftDockWidgetArea);
  addDock(dialogue_, tr("Dialogue"), QStringLiteral("dialogueDock"), Qt::RightDockWidgetArea);
  addDock(plan_, tr("Plan"), QStringLiteral("planDock"), Qt::RightDockWidgetArea);
  addDock(frames_, tr("Sessions and frames"), QStringLiteral("framesDock"), Qt::RightDockWidgetArea);
  addDock(execution_, tr("Execution"), QStringLiteral("executionDock"), Qt::RightDockWidgetArea);
  connect(&wb.plan(), &ui::PlanFacet::planSent, this, [this](const QString&) { docks_[5]->raise(); });
  connect(&wb.loop(), &ui::LoopFacet::loopStarted, this, [this] { docks_[2]->raise(); });  // the dialogue as it grows
  connect(&wb.input(), &ui::InputFacet::inputOpened, this, &MainWindow::updateTitle);
  connect(&wb.input(), &ui::InputFacet::sessionFileChanged, this, &MainWindow::updateTitle);
  connect(&wb.scene(), &ui::SceneFacet::sceneChanged, this, [this] {
    // Until a calibration is applied, the 3D view's "base" is the camera: its title says so.
    docks_[1]->setWindowTitle(workbench_->scene().baseIsCamera()
                                  ? tr("3D view: base frame = camera (no camera_to_base; Scene > Calibrate camera)")
                                  : tr("3D view"));
  });
  connect(&wb.input(), &ui::InputFacet::openRefused, this, &MainWindow::showOpenRefused);
  wb.input().setDiscardConfirmation([this](const QString& question) {
    return QMessageBox::question(this, tr("Open another input"), question, QMessageBox::Open | QMessageBox::Cancel,
                                 QMessageBox::Cancel) == QMessageBox::Open;
  });
  defaultLayout();
  status_ = new ui::StatusBoard([s = &wb.statuses()](document::Component c) { return s->status(c); }, this);
  connect(&wb.statuses(), &ui::StatusFacet::statusChanged, status_, &ui::StatusBoard::showStatus);
  statusBar()->addPermanentWidget(status_, 1);
  connect(&wb.statuses(), &ui::StatusFacet::message, this,
          [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  createMenus();
  if (persist_) {
    QSettings store;
    ui::restoreWindowLayout(store, *this, kLayoutVersion);
  }
}

MainWindow::~MainWindow() = default;

// "Groundwork - session.gwsession.json (folder)" once a session is saved or opened, else the input.
void MainWindow::updateTitle() {
  const QString session = workbench_->input().sessionFile();
  const document::OpenedInput* in = workbench_->input().opened();
  if (!session.isEmpty()) {
    const QFileInfo info(session);
    setWindowTitle(tr("Groundwork - %1 (%2)").arg(info.fileName(), QDir::toNativeSeparators(info.absolutePath())));
  } else if (in && !in->paths.empty()) {
    setWindowTitle(tr("Groundwork - %1 (no session file)").arg(QFileInfo(QString::fromStdString(in->paths.front())).fileName()));
  } else {
    setWindowTitle(tr("Groundwork"));
  }
}

// The whole message and what opens, in a box the operator closes (the status bar's line is cut).
void MainWindow::showOpenRefused(const QString& message) {
  auto* box = new QMessageBox(QMessageBox::Warning, tr("Not an input Groundwork opens"), message, QMessageBox::Ok, this);
  box->setObjectName(QStringLiteral("openRefusedBox"));
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setTextInteractionFlags(Qt::TextSelectableByMouse);
  box->open();
}

QDockWidget* MainWindow::addDock(QWidget* panel, const QString& title, const QString& name, Qt::DockWidgetArea area) {
  auto* dock = new QDockWidget(title, this);
  dock->setObjectName(name);  // saveState() finds docks by name
  dock->setWidget(panel);
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable | QDockWidget::DockWidgetClosable);
  addDockWidget(area, dock);
  docks_.append(dock);
  return dock;
}

// Image above the 3D view on the left; dialogue above the plan on the right, frames and the
// execution tabbed with the dialogue.
void MainWindow::defaultLayout() {
  for (QDockWidget* d : docks_) {
    d->setFloating(false);
    d->show();
  }
  addDockWidget(Qt::LeftDockWidgetArea, docks_[0]);
  splitDockWidget(docks_[0], docks_[1], Qt::Vertical);
  addDockWidget(Qt::RightDockWidgetArea, docks_[2]);
  splitDockWidget(docks_[2], docks_[3], Qt::Vertical);
  tabifyDockWidget(docks_[2], docks_[4]);
  tabifyDockWidget(docks_[2], docks_[5]);
  docks_[2]->raise();
  resizeDocks({docks_[0], docks_[2]}, {3, 2}, Qt::Horizontal);
  resizeDocks({docks_[0], docks_[1]}, {1, 1}, Qt::Vertical);
  resizeDocks({docks_[2], docks_[3]}, {3, 2}, Qt::Vertical);
}

void MainWindow::createMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(frames_->openAction());
  file->addAction(frames_->openSessionAction());
  file->addAction(frames_->saveSessionAction());
  file->addAction(frames_->openArchivedAction());
  QAction* live = file->addAction(ui::icon(QStringLiteral("open")), tr("Open live stream (rosbridge)..."));
  live->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_L));
  connect(live, &QAction::triggered, this, &MainWindow::openLiveStream);
  QAction* foxglove = file->addAction(ui::icon(QStringLiteral("open")), tr("Open live stream (Foxglove WebSocket)..."));
  foxglove->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_L));
  connect(foxglove, &QAction::triggered, this, &MainWindow::openFoxgloveStream);
  QAction* saveCase = file->addAction(tr("Save as evaluation case..."));
  saveCase->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
  saveCase->setToolTip(tr("The frame, the task and the plan in the editor (as the reference) for 'groundwork eval --cases'"));
  connect(saveCase, &QAction::triggered, this, &MainWindow::askEvaluationCaseFolder);
  file->addSeparator();
  QAction* settings = file->addAction(ui::icon(QStringLiteral("settings")), tr("Settings..."));
  settings->setShortcut(QKeySequence::Preferences);
  connect(settings, &QAction::triggered, this, &MainWindow::openSettings);
  file->addSeparator();
  QAction* quit = file->addAction(tr("Quit"));
  quit->setShortcut(QKeySequence::Quit);
  connect(quit, &QAction::triggered, this, &QWidget::close);
  QMenu* sceneMenu = menuBar()->addMenu(tr("&Scene"));
  QAction* calibrate = sceneMenu->addAction(tr("Calibrate camera..."));
  calibrate->setToolTip(tr("camera_to_base from a ChArUco board at a known pose, or a table-frame guess"));
  connect(calibrate, &QAction::triggered, this, [this] {
    ui::CalibrateDialog dialog(workbench_->scene(), this);
    dialog.exec();
  });
  QMenu* run = menuBar()->addMenu(tr("&Run"));
  for (QAction* a : {taskBar_->runAction(), taskBar_->cancelAction(), taskBar_->stopAction()}) run->addAction(a);
  QMenu* plan = menuBar()->addMenu(tr("&Plan"));
  for (QAction* a : {plan_->approveAction(), plan_->rejectAction(), plan_->approveAllAction()}) plan->addAction(a);
  plan->addSeparator();
  plan->addAction(plan_->undoAction());
  plan->addAction(plan_->redoAction());
  plan->addSeparator();
  // After a stopped run: re-plan the steps left, review the diff, confirm it (issue 25).
  plan->addAction(execution_->replanAction());
  plan->addAction(plan_->confirmReplanAction());
  plan->addAction(plan_->rejectReplanAction());
  plan->addSeparator();
  plan->addAction(plan_->sendAction());
  QMenu* view = menuBar()->addMenu(tr("&View"));
  for (QDockWidget* d : docks_) view->addAction(d->toggleViewAction());
  view->addSeparator();
  QAction* reset = view->addAction(tr("Reset layout"));
  connect(reset, &QAction::triggered, this, &MainWindow::defaultLayout);
}

// Camera topics as a RealSense driver publishes them (RosLiveSourceSettings' defaults); the URL is
// asked for, starting from the robot link's.
void MainWindow::openLiveStream() {
  bool ok = false;
  const QString url = QInputDialog::getText(
      this, tr("Open live stream"),
      tr("rosbridge server (colour, aligned depth and camera info of /camera/...):"), QLineEdit::Normal,
      QString::fromStdString(workbench_->settings().get().rosbridgeUrl), &ok);
  if (ok) (void)workbench_->input().openLive(url.trimmed(), rosbridge::RosLiveSourceSettings{});
}

// The same camera topics from a Foxglove WebSocket server (foxglove_bridge's default port 8765):
// their channels are subscribed once advertised, in cdr, ros1 or json.
void MainWindow::openFoxgloveStream() {
  bool ok = false;
  const QString url = QInputDialog::getText(
      this, tr("Open live stream"),
      tr("Foxglove WebSocket server (colour, aligned depth and camera info of /camera/...):"), QLineEdit::Normal,
      QStringLiteral("ws://127.0.0.1:8765"), &ok);
  if (ok)
    (void)workbench_->input().openLive(url.trimmed(), rosbridge::RosLiveSourceSettings{}, ui::LiveProtocol::Foxglove);
}

void MainWindow::openSettings() {
  ui::SettingsDialog dialog(workbench_->settings().get(), this);
  if (dialog.exec() != QDialog::Accepted) return;
  const ui::WorkbenchSettings s = dialog.settings();
  workbench_->settings().set(s);  // re-perceives the frame when the weights changed (Workbench::setSettings)
  taskBar_->syncFromSettings();
  if (persist_) {
    QSettings store;
    ui::ApiKeyStore keys = ui::keyStoreBeside(store);
    if (auto st = ui::saveSettings(store, s, &keys); !st)
      statusBar()->showMessage(tr("Settings saved, but %1").arg(QString::fromStdString(st.error())));
    else if (s.rememberApiKey && !s.vlm.apiKey.empty())
      statusBar()->showMessage(tr("API key kept in %1").arg(keys.lastLocation()), 8000);
  }
}

Status MainWindow::saveEvaluationCase(const QString& dir) {
  const auto scene = workbench_->scene().current();
  Status st = makeError("open and perceive a frame first: an evaluation case is a perceived scene");
  const document::PlanDraft& draft = workbench_->plan().draft();
  std::string moved;  // the workbench's own findings: steps aimed where a moved marker was
  for (const auto& f : draft.verification().findings)
    if (f.kind == "target_of_moved_marker") moved += (moved.empty() ? "" : "; ") + f.message;
  if (scene && !moved.empty()) {
    st = makeError("the reference plan was made before a marker moved, so it would not reach the goal the case "
                   "computes from the moved marker (" + moved + "): run the loop again or edit the steps, then save the case");
  } else if (scene) {
    eval::AuthoredCase c;
    c.taskText = workbench_->loop().task().trimmed().toStdString();
    c.reference = workbench_->plan().draft().toPlan();
    st = eval::writeAuthoredCase(dir.toStdString(), c, scene->perception(), scene->planScene(),
                                 workbench_->settings().get().verifierSettings());
  }
  statusBar()->showMessage(st ? tr("Evaluation case saved to %1 (run it: groundwork eval --cases %1 --out DIR)").arg(dir)
                              : tr("Evaluation case not saved: %1").arg(QString::fromStdString(st.error())),
                           12000);
  return st;
}

void MainWindow::askEvaluationCaseFolder() {
  const QString dir = QFileDialog::getSaveFileName(this, tr("Save as evaluation case (a new folder)"),
                                                   ui::dialogFolder(QStringLiteral("cases")) + QStringLiteral("/case"),
                                                   tr("Evaluation case folders (*)"), nullptr, QFileDialog::ShowDirsOnly);
  if (dir.isEmpty()) return;
  ui::rememberDialogFolder(QStringLiteral("cases"), QFileInfo(dir).absolutePath());
  if (auto st = saveEvaluationCase(dir); !st)  // the refusal says why in full: the status line is cut
    QMessageBox::warning(this, tr("Evaluation case not saved"), QString::fromStdString(st.error()));
}

void MainWindow::closeEvent(QCloseEvent* event) {
  workbench_->loop().cancel();
  if (persist_) {
    QSettings store;
    ui::saveWindowLayout(store, *this, kLayoutVersion);
    ui::ApiKeyStore keys = ui::keyStoreBeside(store);
    (void)ui::saveSettings(store, workbench_->settings().get(), &keys);  // closing: nowhere to report
  }
  event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (!ui::droppedPaths(event->mimeData()).isEmpty()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const QStringList paths = ui::droppedPaths(event->mimeData());
  if (paths.isEmpty()) return;
  event->acceptProposedAction();
  (void)workbench_->input().open(paths);  // a refusal reaches the status bar through message()
}

}  // namespace gw::app
