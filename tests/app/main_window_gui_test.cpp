// The workbench's main window (app/window) driven through QTest as an operator drives it: its
// six docks hold their panels and the View menu shows and hides each; a scene file dropped on the
// window is opened and perceived; the Run and Plan menus run the loop, approve every step and send
// the plan, which raises the execution dock, whose steps then run on the simulated arm one by one
// (the first marked running from the moment it is sent);
// Stop there voids the approval; an evaluation case saved from the window is one `groundwork eval
// --cases` runs. Widgets are found by type and object name, never by their texts.
#include "support/groundwork_process.h"

#include "document/execution_controller.h"
#include "execution/execution_panel.h"
#include "image/image_panel.h"
#include "plan/plan_editor.h"
#include "support/test_main.h"
#include "taskbar/task_bar.h"
#include "window/main_window.h"

#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMimeData>
#include <QPushButton>
#include <QUrl>
#include <QtTest/QtTest>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace main_window_gui_test {

using namespace gw;

namespace {

const QStringList kDocks = {"imageDock", "sceneDock", "dialogueDock", "planDock", "framesDock", "executionDock"};

QString sampleScene() { return gw::test::sourcePath("resources/samples/mug_scene.json"); }

// The offline planner, the outbox in the scratch folder, no archive; the sample mug's stray
// points lie 5-6 cm from its straight descent, so the clearance is 4 cm for the plan to verify clean.
ui::WorkbenchSettings settingsForTests() {
  ui::WorkbenchSettings s = ui::defaultSettings();
  s.vlm.kind = "offline";
  s.supervisorKind = "none";
  s.outboxFolder = gw::test::tmpPath("outbox").toStdString();
  s.archivePath = "";
  s.limits.obstacleClearance = 0.04;
  return s;
}

std::unique_ptr<app::MainWindow> window() {
  auto w = std::make_unique<app::MainWindow>(false);
  w->workbench().settings().set(settingsForTests());
  w->resize(1400, 900);
  w->show();
  return w;
}

bool openSample(app::MainWindow& w) {
  if (!w.workbench().input().open({sampleScene()})) return false;
  return w.workbench().waitUntilIdle(120000) && w.workbench().scene().current() != nullptr;
}

QMenu* menuHolding(app::MainWindow& w, QAction* action) {
  for (QAction* top : w.menuBar()->actions())
    if (top->menu() && top->menu()->actions().contains(action)) return top->menu();
  return nullptr;
}

QStringList stepStates(ui::ExecutionPanel& panel) {
  QStringList out;
  for (int i = 0; i < panel.steps().count(); ++i) out << panel.steps().item(i)->text().section(QStringLiteral("  -  "), -1);
  return out;
}

QStringList repeated(int n, const QString& text) {
  QStringList out;
  for (int i = 0; i < n; ++i) out << text;
  return out;
}

}  // namespace

class MainWindowGuiTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    // The ledger of used approvals and the operator keys: the test's own, never the user's.
    qputenv("XDG_DATA_HOME", gw::test::tmpPath("xdg_data").toUtf8());
    qputenv("XDG_CONFIG_HOME", gw::test::tmpPath("xdg_config").toUtf8());
    std::filesystem::remove_all(gw::test::tmpPath("xdg_data").toStdString());
  }

  void composes_six_docks_each_with_its_panel_and_a_view_toggle() {
    auto w = window();
    QList<QDockWidget*> docks;
    for (const QString& name : kDocks) {
      auto* dock = w->findChild<QDockWidget*>(name);
      QVERIFY2(dock, qPrintable(name));
      QVERIFY2(dock->isVisible(), qPrintable(name));
      docks << dock;
    }
    QVERIFY(qobject_cast<ui::ImagePanel*>(docks[0]->widget()));
    QVERIFY(qobject_cast<ui::PlanEditor*>(docks[3]->widget()));
    QVERIFY(qobject_cast<ui::ExecutionPanel*>(docks[5]->widget()));
    QVERIFY(w->findChild<ui::TaskBar*>());
    // The View menu holds each dock's toggle: unchecking one hides its dock, Reset layout shows
    // every dock again.
    QMenu* view = menuHolding(*w, docks[1]->toggleViewAction());
    QVERIFY(view);
    for (QDockWidget* d : docks) QVERIFY(view->actions().contains(d->toggleViewAction()));
    docks[1]->toggleViewAction()->trigger();
    QVERIFY(!docks[1]->isVisible());
    docks[4]->toggleViewAction()->trigger();
    QVERIFY(!docks[4]->isVisible());
    QAction* reset = view->actions().last();  // after the toggles and a separator
    QVERIFY(!view->actions().mid(0, docks.size()).contains(reset));
    reset->trigger();
    for (QDockWidget* d : docks) QVERIFY2(d->isVisible(), qPrintable(d->objectName()));
    // The run and plan actions are in the menus, so they reach the keyboard.
    auto* editor = w->findChild<ui::PlanEditor*>();
    for (QAction* a : {w->taskBar().runAction(), w->taskBar().stopAction(), editor->approveAllAction(),
                       editor->sendAction(), editor->undoAction()})
      QVERIFY2(menuHolding(*w, a), qPrintable(a->text()));
  }

  void a_scene_file_dropped_on_the_window_is_opened_and_perceived() {
    auto w = window();
    QVERIFY(!w->workbench().scene().current());
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(sampleScene())});
    QDragEnterEvent enter(QPoint(50, 50), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w.get(), &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(50, 50), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w.get(), &drop);
    QVERIFY(w->workbench().waitUntilIdle(120000));
    QVERIFY(w->workbench().scene().current());
    QCOMPARE(w->workbench().scene().current()->frame().width(), 640);
    QCOMPARE(QString::fromStdString(w->workbench().scene().current()->markers().at(0).object.name), QStringLiteral("mug"));
    // A dropped remote URL is not a file to open: the drag is refused.
    QMimeData remote;
    remote.setUrls({QUrl(QStringLiteral("https://example.org/scene.json"))});
    QDragEnterEvent refused(QPoint(50, 50), Qt::CopyAction, &remote, Qt::LeftButton, Qt::NoModifier);
    refused.setAccepted(false);
    QApplication::sendEvent(w.get(), &refused);
    QVERIFY(!refused.isAccepted());
  }

  // Run (task bar), Approve all and Send (Plan menu): the execution dock comes to the front and
  // lists the sent steps, the first running, the rest pending; the simulated arm then runs them in
  // order, each marked done, until the run finishes.
  void run_approve_and_send_from_the_menus_then_the_arm_runs_each_step() {
    auto w = window();
    QVERIFY(openSample(*w));
    ui::Workbench& wb = w->workbench();
    w->taskBar().runAction()->trigger();
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(!wb.plan().draft().empty());
    auto* editor = w->findChild<ui::PlanEditor*>();
    editor->setConfirmation([](const QString&) { return true; });
    QVERIFY(!editor->sendAction()->isEnabled());
    editor->approveAllAction()->trigger();
    QVERIFY2(editor->sendAction()->isEnabled(), qPrintable(editor->blockerText()));
    auto* executionDock = w->findChild<QDockWidget*>(QStringLiteral("executionDock"));
    auto* dialogueDock = w->findChild<QDockWidget*>(QStringLiteral("dialogueDock"));
    dialogueDock->raise();  // the execution dock shares its tab group
    QApplication::processEvents();
    QVERIFY(executionDock->visibleRegion().isEmpty());
    editor->sendAction()->trigger();
    QVERIFY(wb.execution().running());
    QApplication::processEvents();
    QVERIFY2(!executionDock->visibleRegion().isEmpty(), "Send did not bring the execution dock to the front");

    auto* panel = qobject_cast<ui::ExecutionPanel*>(executionDock->widget());
    const int steps = static_cast<int>(wb.plan().draft().size());
    QCOMPARE(panel->steps().count(), steps);
    for (int i = 0; i < steps; ++i)
      QVERIFY(panel->steps().item(i)->text().contains(QString::fromStdString(wb.plan().draft().step(i).actionText)));
    // Sending started the arm on the first step; the rest wait.
    QCOMPARE(wb.execution().currentStep(), 0);
    QCOMPARE(stepStates(*panel), QStringList{QStringLiteral("running")} + repeated(steps - 1, QStringLiteral("pending")));
    QVERIFY(panel->stateText().contains(QString::fromStdString(wb.execution().authority().current()->id)));
    // Step by step: as each step starts (this runs after the panel's own slot for the event), the
    // steps before it are marked done and it is marked running.
    int lastStep = 0;
    QStringList wrong;
    connect(&wb.execution(), &document::ExecutionController::progressed, this, [&](const robot::ExecutionEvent& e) {
      if (e.kind != robot::ExecutionEvent::Kind::StepStarted) return;
      QStringList want = repeated(e.step, QStringLiteral("done")) << QStringLiteral("running");
      want += repeated(steps - e.step - 1, QStringLiteral("pending"));
      if (e.step != lastStep + 1 || stepStates(*panel) != want || panel->steps().currentRow() != e.step)
        wrong << QStringLiteral("step %1: %2").arg(e.step).arg(stepStates(*panel).join(QStringLiteral(", ")));
      lastStep = e.step;
    });
    for (int tick = 0; tick < 4000 && wb.execution().running(); ++tick) wb.execution().advanceSimulation(0.05);
    QVERIFY2(wrong.isEmpty(), qPrintable(wrong.join(QStringLiteral("; "))));
    QVERIFY(!wb.execution().running());
    QCOMPARE(lastStep, steps - 1);
    QCOMPARE(stepStates(*panel), repeated(steps, QStringLiteral("done")));
    QVERIFY2(panel->stateText().startsWith(QStringLiteral("finished")), qPrintable(panel->stateText()));
  }

  void stop_in_the_execution_dock_stops_the_arm_and_voids_the_approval() {
    auto w = window();
    QVERIFY(openSample(*w));
    ui::Workbench& wb = w->workbench();
    w->taskBar().runAction()->trigger();
    QVERIFY(wb.waitUntilIdle(120000));
    auto* editor = w->findChild<ui::PlanEditor*>();
    editor->setConfirmation([](const QString&) { return true; });
    editor->approveAllAction()->trigger();
    editor->sendAction()->trigger();
    QVERIFY(wb.execution().running());
    wb.execution().advanceSimulation(0.5);
    const std::uint64_t started = wb.execution().simulatedStepsStarted();
    QVERIFY(started >= 1);
    auto* panel = w->findChild<ui::ExecutionPanel*>();
    QTest::mouseClick(&panel->stopButton(), Qt::LeftButton);
    QVERIFY(!wb.execution().running());
    QVERIFY(!wb.execution().authority().current());
    QVERIFY2(panel->stateText().startsWith(QStringLiteral("stopped")), qPrintable(panel->stateText()));
    wb.execution().advanceSimulation(5);
    QCOMPARE(wb.execution().simulatedStepsStarted(), started);  // nothing more reached the arm
    QVERIFY(!editor->sendAction()->isEnabled());
  }

  // File > Save as evaluation case writes the frame, the task and the plan; `groundwork eval
  // --cases` runs it and scores the loop's plan against that reference: the same plan, so ROUGE-L 1.
  void an_evaluation_case_saved_from_the_window_is_run_by_eval() {
    auto w = window();
    const QString dir = gw::test::tmpPath("authored_case");
    std::filesystem::remove_all(dir.toStdString());
    QVERIFY(!w->saveEvaluationCase(dir));  // nothing perceived yet
    QVERIFY(openSample(*w));
    w->taskBar().runAction()->trigger();
    QVERIFY(w->workbench().waitUntilIdle(120000));
    QVERIFY(!w->workbench().plan().draft().empty());
    const Status saved = w->saveEvaluationCase(dir);
    QVERIFY2(saved, saved ? "" : saved.error().c_str());
    const QString out = gw::test::tmpPath("authored_case_eval");
    std::filesystem::remove_all(out.toStdString());
    const gw::test::Run r = gw::test::groundwork({"eval", "--cases", dir, "--jobs", "1", "--paper", "", "--out", out}, 120000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    std::ifstream in((out + "/results.json").toStdString());
    const auto results = nlohmann::json::parse(in, nullptr, false);
    QVERIFY2(results.is_object() && results["trials"].size() == 1, qPrintable(QString::fromStdString(results.dump())));
    const auto& trial = results["trials"][0];
    QCOMPARE(QString::fromStdString(trial["task_text"].get<std::string>()), w->workbench().loop().task().trimmed());
    QCOMPARE(trial["rouge_l"].get<double>(), 1.0);
  }
};

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  MainWindowGuiTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace main_window_gui_test

#include "main_window_gui_test.moc"
