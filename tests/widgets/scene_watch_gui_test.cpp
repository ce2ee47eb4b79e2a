// Watching the cell while a plan executes, in the workbench on generated cells (worldgen --change,
// seeds no other test uses): the cell is perceived, its reference plan is typed in, the operator
// approves all and sends to the simulated arm; then a newer view of the cell reaches the
// watch. The headphone (the plan's target) moved 5 cm: the arm stops before its next step, with
// the change in the reason, and no step starts after the watch saw it. A distractor far from
// every motion moved 5 cm: the change is logged and the run finishes. Screenshots of the plan
// editor and the execution panel after each run go to the scratch folder.
#include "execution/execution_panel.h"
#include "plan/plan_editor.h"
#include "settings/settings_dialog.h"
#include "support/changed_cells.h"
#include "support/gui_support.h"
#include "support/test_main.h"
#include "worldgen/cell.h"
#include "worldgen/writer.h"

#include <QAction>
#include <QApplication>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QSettings>
#include <QTabWidget>
#include <QSignalSpy>
#include <QtTest/QtTest>

#include <fstream>

namespace scene_watch_gui_test {

using namespace gw;
using robot::ExecutionEvent;

namespace {

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}



struct Outcome {
  std::vector<ExecutionEvent> events;
  QStringList log;
  int stepsStartedAfterTheWatchSaw = -1;
};

// Perceives DIR, plans, approves all, sends to the simulated arm, hands the watch DIR/changed and
// lets the run end; screenshots named after `shot`.
bool runWatched(const QString& dir, const QString& shot, Outcome& out) {
  ui::Workbench wb(test::testSettings());
  if (!test::openAndWait(wb, {dir + "/scene.json"})) return false;
  ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
  editor.setConfirmation([](const QString&) { return true; });
  ui::ExecutionPanel panel(wb.plan(), wb.statuses());
  // The cell's reference plan, typed in as the operator's plan (the offline planner's hang of the
  // headphone does not pass the release check on every generated cell).
  const nlohmann::json truth = readJson((dir + "/truth.json").toStdString());
  int row = 0;
  for (const auto& step : truth["reference_plan"]["task_steps"])
    if (!wb.editing().insertStep(row++, QString::fromStdString(step["action"].get<std::string>()))) return false;
  if (!wb.plan().draft().verification().clean()) {
    qWarning("the plan does not verify: %s", wb.plan().draft().sendBlocker().c_str());
    for (const auto& f : wb.plan().draft().verification().findings)
      qWarning("  step %s: %s: %s", f.stepId.c_str(), f.kind.c_str(), f.message.c_str());
    return false;
  }
  int started = 0, startedAtSight = -1;
  QObject::connect(&wb.execution(), &document::ExecutionController::progressed, &wb,
                   [&](const ExecutionEvent& e) {
                     out.events.push_back(e);
                     started += e.kind == ExecutionEvent::Kind::StepStarted ? 1 : 0;
                   });
  QObject::connect(&wb.statuses(), &ui::StatusFacet::message, &wb, [&](const QString& line) { out.log << line; });
  QObject::connect(&wb.sceneWatch(), &document::SceneWatch::framePerceived, &wb, [&](int) {
    if (startedAtSight < 0) startedAtSight = started;
  });
  editor.approveAllAction()->trigger();
  editor.sendAction()->trigger();
  if (!wb.execution().running()) {
    qWarning("not sent: %s", qPrintable(editor.blockerText()));
    return false;
  }
  if (auto st = wb.watchView({dir + "/changed/scene.json"}); !st) {
    qWarning("%s", st.error().c_str());
    return false;
  }
  if (!QTest::qWaitFor([&] { return wb.sceneWatch().framesPerceived() == 1; }, 120000)) return false;
  wb.execution().advanceSimulation(3600);  // the rest of the run at once
  if (!QTest::qWaitFor([&] { return !wb.execution().running(); }, 30000)) return false;
  out.stepsStartedAfterTheWatchSaw = started - startedAtSight;
  editor.resize(1000, 520);
  panel.resize(700, 420);
  editor.show();
  panel.show();
  QApplication::processEvents();
  editor.grab().save(test::scratch(shot + "_plan_editor.png"));
  panel.grab().save(test::scratch(shot + "_execution_panel.png"));
  return true;
}

}  // namespace

class SceneWatchGuiTest : public QObject {
  Q_OBJECT

 private slots:
  // The watch's rate and tolerance persist with the other settings, and reach the watch.
  void the_watch_rate_and_tolerance_persist_and_bad_values_are_refused() {
    ui::WorkbenchSettings s = test::testSettings();
    QCOMPARE(s.watchRateHz, 5.0);
    QCOMPARE(s.watchToleranceM, 0.02);
    s.watchRateHz = 2.5;
    s.watchToleranceM = 0.035;
    QVERIFY(s.validate());
    {
      QSettings store(test::scratch(QStringLiteral("watch_settings.ini")), QSettings::IniFormat);
      QVERIFY(ui::saveSettings(store, s));
    }
    QSettings store(test::scratch(QStringLiteral("watch_settings.ini")), QSettings::IniFormat);
    const ui::WorkbenchSettings back = ui::loadSettings(store, test::testSettings());
    QCOMPARE(back.watchRateHz, 2.5);
    QCOMPARE(back.watchToleranceM, 0.035);
    ui::Workbench wb(back);
    QCOMPARE(wb.sceneWatch().settings().rateHz, 2.5);
    QCOMPARE(wb.sceneWatch().settings().moveToleranceM, 0.035);
    ui::WorkbenchSettings bad = back;
    bad.watchRateHz = 0;
    QVERIFY2(QString::fromStdString(bad.validate().error()).contains(QStringLiteral("watch rate")), bad.validate().error().c_str());
    bad = back;
    bad.watchToleranceM = 1;
    QVERIFY2(QString::fromStdString(bad.validate().error()).contains(QStringLiteral("move tolerance")), bad.validate().error().c_str());
    QVERIFY(!wb.watchView({test::sampleScene()}));  // nothing executes: nothing to watch
    // The settings dialog edits both on the robot link page (the tolerance in cm).
    ui::SettingsDialog dialog(back);
    auto* rate = dialog.findChild<QDoubleSpinBox*>(QStringLiteral("watchRate"));
    auto* tolerance = dialog.findChild<QDoubleSpinBox*>(QStringLiteral("watchTolerance"));
    QVERIFY(rate && tolerance);
    QCOMPARE(tolerance->value(), 3.5);
    rate->setValue(10);
    tolerance->setValue(1.5);
    QCOMPARE(dialog.settings().watchRateHz, 10.0);
    QCOMPARE(dialog.settings().watchToleranceM, 0.015);
    auto* tabs = dialog.findChild<QTabWidget*>(QStringLiteral("settingsTabs"));
    auto* group = dialog.findChild<QGroupBox*>(QStringLiteral("watchGroup"));
    QVERIFY(tabs && group);
    for (int i = 0; i < tabs->count(); ++i)
      if (tabs->widget(i)->isAncestorOf(group)) tabs->setCurrentIndex(i);
    dialog.resize(720, 760);
    dialog.show();
    QApplication::processEvents();
    dialog.grab().save(test::scratch(QStringLiteral("settings_watch_page.png")));
  }

  void a_moved_target_stops_the_arm_before_its_next_step() {
    const QString dir = test::scratch(QStringLiteral("cell_6464_headphone"));
    QVERIFY(test::writeChangedCells(6464, "headphone", {0.04, 0.03, 0}, dir.toStdString()));
    Outcome out;
    QVERIFY(runWatched(dir, QStringLiteral("moved_target"), out));
    QVERIFY(!out.events.empty());
    const ExecutionEvent& last = out.events.back();
    QVERIFY2(last.kind == ExecutionEvent::Kind::Stopped, last.message.c_str());
    QVERIFY2(last.message.find("stopped before step") != std::string::npos, last.message.c_str());
    QVERIFY2(last.message.find("headphone moved") != std::string::npos, last.message.c_str());
    QCOMPARE(out.stepsStartedAfterTheWatchSaw, 0);
    QVERIFY2(out.log.join('\n').contains(QStringLiteral("the arm stops before its next step")), qPrintable(out.log.join('\n')));
  }

  void a_moved_bystander_far_from_every_path_does_not_stop_the_run() {
    for (const std::uint64_t seed : {2727u, 3131u, 5858u}) {
      const QString base = test::scratch(QStringLiteral("cell_%1").arg(seed));
      worldgen::WorldgenOptions options;
      options.seed = seed;
      QVERIFY(worldgen::writeWorkCell(options, base.toStdString()));
      const auto [bystander, distance] = test::farBystander(readJson((base + "/truth.json").toStdString()));
      if (bystander.empty() || distance < 0.2) continue;  // no distractor far enough off the path
      const QString dir = base + "_" + QString::fromStdString(bystander);
      QVERIFY(test::writeChangedCells(seed, bystander, {0.04, 0.03, 0}, dir.toStdString()));
      Outcome out;
      QVERIFY(runWatched(dir, QStringLiteral("moved_bystander"), out));
      QVERIFY(!out.events.empty());
      QVERIFY2(out.events.back().kind == ExecutionEvent::Kind::Finished, out.events.back().message.c_str());
      QVERIFY2(out.log.join('\n').contains(QString::fromStdString(bystander + " moved")), qPrintable(out.log.join('\n')));
      return;
    }
    QFAIL("none of the seeds has a distractor 20 cm off the reference path");
  }
};

GW_TEST_MAIN(SceneWatchGuiTest)

}  // namespace scene_watch_gui_test

#include "scene_watch_gui_test.moc"
