// The workbench's state follows its input and says why (issue 26): a new input starts a clean
// draft (asking first about unsent edits), every status is recomputed from the document after a
// session opens and after an edit, every reason that blocks Send is listed, a file that is not an
// input is refused in full and changes nothing, a frame without camera_to_base or objects says so,
// a marker drag is an undo step that flags the steps aimed at the old point, an evaluation case
// whose reference misses its goal is refused, and an applied calibration survives a session.
#include "archive/archive.h"
#include "dialogue/dialogue_panel.h"
#include "eval/authored_case.h"
#include "execution/execution_panel.h"
#include "plan/plan_editor.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"
#include "window/main_window.h"

#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QStatusBar>
#include <QtTest/QtTest>

#include <filesystem>

namespace workbench_state_gui_test {

using namespace gw;
using document::Component;
using document::Health;
using ui::Workbench;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

QString milkPcd() { return test::dataFile("pcd/milk_cartoon_all_small_clorox.pcd"); }

// The sample mug's stray points sit 5-6 cm from the descent: under the default clearance the
// verifier flags it (workbench_gui_test says so); 4 cm lets the offline plan be accepted.
ui::WorkbenchSettings acceptingSettings() {
  ui::WorkbenchSettings s = test::testSettings();
  s.limits.obstacleClearance = 0.04;
  return s;
}

bool runAndWait(Workbench& wb, const QString& task = kTask) {
  if (!wb.loop().run(task)) return false;
  return wb.waitUntilIdle(120000);
}

QString statusText(const Workbench& wb, Component c) { return wb.statuses().status(c).reason; }

Eigen::Isometry3d someCalibration() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(2.1, Eigen::Vector3d(1, 0.2, 0).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.1, -0.2, 0.8);
  return t;
}

}  // namespace

class WorkbenchStateTest : public QObject {
  Q_OBJECT

 private slots:
  void a_new_input_starts_a_clean_draft_and_asks_first_about_unsent_edits();
  void statuses_are_recomputed_after_open_session_and_after_an_edit();
  void the_send_blocker_lists_every_reason_and_names_stop_as_the_cause();
  void a_file_that_is_no_input_is_refused_in_full_and_changes_nothing();
  void a_raw_pcd_says_its_base_frame_is_the_camera_until_calibrated();
  void an_applied_calibration_is_saved_in_the_session_and_the_recovery_file();
  void a_frame_without_objects_says_so_and_run_refuses_with_the_reason();
  void the_default_outbox_sits_beside_the_archive_without_a_doubled_folder();
  void a_marker_drag_is_an_undo_step_and_flags_steps_aimed_at_the_old_point();
  void an_evaluation_case_whose_reference_misses_its_goal_is_refused();
  void the_window_raises_the_dialogue_on_run_and_titles_the_session();
};

void WorkbenchStateTest::a_new_input_starts_a_clean_draft_and_asks_first_about_unsent_edits() {
  GW_REQUIRE_DISPLAY();
  ui::WorkbenchSettings settings = acceptingSettings();
  const QString archivePath = test::scratch(QStringLiteral("fresh/archive.sqlite"));
  QFile::remove(archivePath);
  settings.archivePath = archivePath.toStdString();
  Workbench wb(settings);
  ui::ExecutionPanel execution(wb.plan(), wb.statuses());
  ui::DialoguePanel dialogue(wb.loop(), wb.plan(), wb.settings());
  ui::ScenePanel scene(wb.scene(), wb.plan());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(runAndWait(wb));
  QVERIFY(!wb.plan().draft().empty());
  QVERIFY(dialogue.cardCount() > 0);
  QVERIFY(!wb.input().hasUnsentEdits());  // the loop's plan as it came: nothing to ask about
  QVERIFY(wb.editing().setDescription(0, QStringLiteral("the operator's note")));
  QVERIFY(wb.input().hasUnsentEdits());
  scene.view().resize(400, 300);
  (void)scene.view().pickAt(QPoint(200, 150));

  int asked = 0;
  QString question;
  wb.input().setDiscardConfirmation([&](const QString& q) {
    ++asked;
    question = q;
    return false;
  });
  QVERIFY(!wb.input().open({milkPcd()}));  // the operator keeps the draft
  QCOMPARE(asked, 1);
  QVERIFY2(question.contains(QStringLiteral("not sent")), qPrintable(question));
  QCOMPARE(QString::fromStdString(wb.input().opened()->paths.front()), test::sampleScene());
  QCOMPARE(QString::fromStdString(wb.plan().draft().step(0).description), QStringLiteral("the operator's note"));
  QVERIFY(wb.scene().current());

  wb.input().setDiscardConfirmation([&](const QString&) { return ++asked, true; });
  QVERIFY(test::openAndWait(wb, {milkPcd()}));
  QCOMPARE(asked, 2);
  QVERIFY(wb.plan().draft().empty());
  QVERIFY(wb.loop().dialogue().entries().empty());
  QVERIFY(!wb.loop().outcome());
  QCOMPARE(dialogue.cardCount(), 0);
  QCOMPARE(execution.steps().count(), 0);
  QVERIFY2(execution.logText().contains(QStringLiteral("a new input was opened")), qPrintable(execution.logText()));
  QVERIFY(!scene.view().picked());
  QVERIFY2(statusText(wb, Component::Supervisor).startsWith(QStringLiteral("idle")), qPrintable(statusText(wb, Component::Supervisor)));
  QVERIFY(wb.editing().undoStack().count() == 0);  // the old edits cannot be undone into the new scene

  // The draft set aside is in the archive, as the operator's "reject".
  auto store = archive::Archive::open(archivePath.toStdString());
  QVERIFY(store.ok());
  auto sessions = (*store)->sessions();
  QVERIFY(sessions.ok() && !sessions->empty());
  bool archived = false;
  for (const auto& s : *sessions) {
    auto decisions = (*store)->operatorDecisions(s.id);
    QVERIFY(decisions.ok());
    for (const auto& d : *decisions) archived = archived || (d.decision == "reject" && d.note.find("set aside") != std::string::npos);
  }
  QVERIFY(archived);

  // No edits: a new input opens without a question.
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QCOMPARE(asked, 2);
}

void WorkbenchStateTest::statuses_are_recomputed_after_open_session_and_after_an_edit() {
  const QString session = test::scratch(QStringLiteral("statuses.gwsession.json"));
  {
    Workbench accepted(acceptingSettings());
    QVERIFY(test::openAndWait(accepted, {test::sampleScene()}));
    QVERIFY(runAndWait(accepted));
    QVERIFY(accepted.loop().outcome()->accepted());
    // "Accepted:" says why.
    const QString supervisor = statusText(accepted, Component::Supervisor);
    QVERIFY2(supervisor.startsWith(QStringLiteral("accepted: iteration ")), qPrintable(supervisor));
    QVERIFY2(supervisor.contains(QStringLiteral("would be reached")), qPrintable(supervisor));
    ui::DialoguePanel panel(accepted.loop(), accepted.plan(), accepted.settings());
    QVERIFY2(!panel.outcomeText().endsWith(QStringLiteral(": ")), qPrintable(panel.outcomeText()));
    QVERIFY2(panel.outcomeText().contains(QStringLiteral("the verifier found no problem")), qPrintable(panel.outcomeText()));
    auto* progress = panel.findChild<QProgressBar*>(QStringLiteral("loopProgress"));
    QVERIFY(progress);
    QCOMPARE(progress->value(), progress->maximum());  // the loop is done: the bar is full
    QVERIFY(accepted.input().saveSession(session));
    QCOMPARE(accepted.input().sessionFile(), QFileInfo(session).absoluteFilePath());
  }
  Workbench wb(acceptingSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(runAndWait(wb, QStringLiteral("pick up the banana")));  // no banana: the operator is needed
  QCOMPARE(wb.statuses().status(Component::Supervisor).health, Health::Warn);
  QVERIFY2(statusText(wb, Component::Supervisor).startsWith(QStringLiteral("needs the operator")),
           qPrintable(statusText(wb, Component::Supervisor)));

  QVERIFY(wb.input().openSession(session));
  QVERIFY(wb.waitUntilIdle(120000));
  QCOMPARE(wb.statuses().status(Component::Supervisor).health, Health::Ok);
  QVERIFY2(statusText(wb, Component::Supervisor).startsWith(QStringLiteral("accepted: iteration ")),
           qPrintable(statusText(wb, Component::Supervisor)));
  QCOMPARE(wb.input().sessionFile(), QFileInfo(session).absoluteFilePath());

  // An edit that brings findings: the supervisor no longer reads "accepted".
  QVERIFY(wb.editing().setAction(0, QStringLiteral("move_to([3.0, 3.0, 3.0])")));
  QVERIFY(!wb.plan().draft().verification().clean());
  QCOMPARE(wb.statuses().status(Component::Supervisor).health, Health::Warn);
  QVERIFY2(statusText(wb, Component::Supervisor).contains(QStringLiteral("finding")), qPrintable(statusText(wb, Component::Supervisor)));
  wb.editing().undoStack().undo();
  QCOMPARE(wb.statuses().status(Component::Supervisor).health, Health::Ok);
}

void WorkbenchStateTest::the_send_blocker_lists_every_reason_and_names_stop_as_the_cause() {
  Workbench wb(acceptingSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
  QVERIFY(runAndWait(wb));
  ui::PlanEditing& e = wb.editing();
  QVERIFY(wb.plan().draft().size() >= 4);
  QVERIFY(e.approveAll());
  QVERIFY(wb.plan().draft().canSend());

  // Stop voids the approvals: the cause named is Stop, not "the scene or the plan changed".
  wb.plan().stop();
  QString why = QString::fromStdString(wb.plan().draft().sendBlocker());
  QVERIFY2(why.contains(QStringLiteral("stale")) && why.contains(QStringLiteral("the operator pressed Stop")), qPrintable(why));
  QVERIFY2(!why.contains(QStringLiteral("the scene or the plan changed")), qPrintable(why));

  // Several causes at once: every one is listed.
  QVERIFY(e.approve(0));
  QVERIFY(e.reject(1));
  const int last = static_cast<int>(wb.plan().draft().size()) - 1;
  QVERIFY(e.setAction(last, QStringLiteral("move_to([3.0, 3.0, 3.0])")));  // outside the safe zone
  QVERIFY(e.approve(0));
  const std::vector<std::string> reasons = wb.plan().draft().sendBlockers();
  why = QString::fromStdString(wb.plan().draft().sendBlocker());
  QVERIFY2(reasons.size() >= 3, qPrintable(why));
  QVERIFY2(why.contains(QStringLiteral("1 step rejected (2)")), qPrintable(why));
  QVERIFY2(why.contains(QStringLiteral("the verifier found problems on")), qPrintable(why));
  QVERIFY2(why.contains(QStringLiteral("stale")) && why.contains(QStringLiteral("the plan was edited")), qPrintable(why));
  // The editor shows each reason on a line of its own.
  const QString shown = editor.blockerText();
  QVERIFY2(shown.count(QStringLiteral("&bull;")) == static_cast<int>(reasons.size()), qPrintable(shown));
  QVERIFY(!editor.sendAction()->isEnabled());
  editor.resize(900, 420);
  editor.show();
  QVERIFY(QTest::qWaitForWindowExposed(&editor));
  const QImage shot = editor.grab().toImage();
  shot.save(test::scratch(QStringLiteral("plan_editor_every_reason.png")));
  const QString mismatch = test::matchReference(shot, QStringLiteral("plan_editor_every_reason"), 8.0, 0.05);
  QVERIFY2(mismatch.isEmpty(), qPrintable(mismatch));
}

void WorkbenchStateTest::a_file_that_is_no_input_is_refused_in_full_and_changes_nothing() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  const auto before = wb.scene().current();
  const document::ComponentStatus sensor = wb.statuses().status(Component::Sensor);
  QSignalSpy refused(&wb.input(), &ui::InputFacet::openRefused);
  const QString readme = QStringLiteral(GW_SOURCE_DIR "/README.md");
  QVERIFY(!wb.input().open({readme}));
  QCOMPARE(refused.count(), 1);
  const QString message = refused.at(0).at(0).toString();
  QVERIFY2(message.contains(QStringLiteral("README.md")), qPrintable(message));
  QVERIFY2(message.contains(QStringLiteral("Groundwork opens:")), qPrintable(message));
  QVERIFY2(message.contains(QStringLiteral("stays open")), qPrintable(message));
  QVERIFY2(message.count(QStringLiteral("\n  - ")) >= 4, qPrintable(message));  // the formats, one a line
  // Nothing changed: the same scene under its own status, not an Error over an old scene.
  QCOMPARE(wb.scene().current(), before);
  QCOMPARE(wb.statuses().status(Component::Sensor).health, sensor.health);
  QCOMPARE(statusText(wb, Component::Sensor), sensor.reason);
  QCOMPARE(QString::fromStdString(wb.input().opened()->paths.front()), test::sampleScene());
}

void WorkbenchStateTest::a_raw_pcd_says_its_base_frame_is_the_camera_until_calibrated() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {milkPcd()}));
  QVERIFY(wb.scene().baseIsCamera());
  QCOMPARE(wb.statuses().status(Component::Sensor).health, Health::Warn);
  QVERIFY2(statusText(wb, Component::Sensor).contains(QStringLiteral("no camera_to_base")), qPrintable(statusText(wb, Component::Sensor)));
  QVERIFY(wb.scene().applyCameraToBase(someCalibration(), QStringLiteral("calibrated in the test")));
  QVERIFY(wb.waitUntilIdle(120000));
  QVERIFY(!wb.scene().baseIsCamera());
  QVERIFY(!statusText(wb, Component::Sensor).contains(QStringLiteral("no camera_to_base")));
  QVERIFY(wb.scene().current()->frame().cameraToBase.isApprox(someCalibration(), 1e-9));
  // The sample scene names its camera_to_base: nothing to say.
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(!wb.scene().baseIsCamera());
}

void WorkbenchStateTest::an_applied_calibration_is_saved_in_the_session_and_the_recovery_file() {
  const QString session = test::scratch(QStringLiteral("calibrated.gwsession.json"));
  const QString recovery = test::scratch(QStringLiteral("calibrated_recovery/session.json"));
  QFile::remove(recovery);
  {
    Workbench wb(test::testSettings());
    QVERIFY(test::openAndWait(wb, {milkPcd()}));
    QVERIFY(wb.scene().applyCameraToBase(someCalibration(), QStringLiteral("calibrated in the test")));
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(wb.input().saveSession(session));
    wb.enableRecovery(recovery);
    QVERIFY(wb.writeRecovery());
    QFile copy(recovery);  // the destructor removes the recovery file as a clean end would
    QFile::remove(recovery + QStringLiteral(".kept"));
    QVERIFY(copy.copy(recovery + QStringLiteral(".kept")));
  }
  for (const QString& file : {session, recovery + QStringLiteral(".kept")}) {
    Workbench wb(test::testSettings());
    QVERIFY(file == session ? static_cast<bool>(wb.input().openSession(file)) : static_cast<bool>(wb.restoreRecovery(file)));
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(wb.scene().current());
    QVERIFY2(wb.scene().current()->frame().cameraToBase.isApprox(someCalibration(), 1e-6), qPrintable(file));
    QVERIFY(!wb.scene().baseIsCamera());
    QVERIFY2(QString::fromStdString(wb.input().opened()->describe()).contains(QStringLiteral("calibrated in the test")),
             wb.input().opened()->describe().c_str());
  }
  // A session whose calibration is no rigid transform is refused, naming the key.
  QFile in(session);
  QVERIFY(in.open(QIODevice::ReadOnly));
  nlohmann::json doc = nlohmann::json::parse(in.readAll().toStdString());
  doc["calibration"]["correction"][0][0] = 7.0;
  const QString bad = test::scratch(QStringLiteral("bad_calibration.gwsession.json"));
  QFile out(bad);
  QVERIFY(out.open(QIODevice::WriteOnly));
  out.write(doc.dump().c_str());
  out.close();
  Workbench wb(test::testSettings());
  const Status st = wb.input().openSession(bad);
  QVERIFY(!st);
  QVERIFY2(QString::fromStdString(st.error()).contains(QStringLiteral("calibration.correction")), st.error().c_str());
}

void WorkbenchStateTest::a_frame_without_objects_says_so_and_run_refuses_with_the_reason() {
  ui::WorkbenchSettings settings = test::testSettings();
  settings.workspace = "5,5,5,5.1,5.1,5.1";  // a workspace far from every point: nothing in it
  Workbench wb(settings);
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(wb.scene().current()->markers().empty());
  QVERIFY2(statusText(wb, Component::Sensor).startsWith(QStringLiteral("the scene has no objects")),
           qPrintable(statusText(wb, Component::Sensor)));
  QSignalSpy messages(&wb.statuses(), &ui::StatusFacet::message);
  const Status st = wb.loop().run(kTask);
  QVERIFY(!st);
  QVERIFY2(QString::fromStdString(st.error()).startsWith(QStringLiteral("the scene has no objects")), st.error().c_str());
  QVERIFY(!wb.loop().running());

  // The TUM desk (2.4 m away): the segmenter's reason is in the status itself, not a tooltip.
  ui::WorkbenchSettings tum = test::testSettings();
  tum.rgbdDepthScale = 5000;
  tum.rgbdIntrinsics = "525,525,319.5,239.5";
  Workbench desk(tum);
  QVERIFY(test::openAndWait(desk, {test::dataFile("tum/TUM_color.png"), test::dataFile("tum/TUM_depth.png")}));
  const QString sensor = statusText(desk, Component::Sensor);
  if (desk.scene().current()->markers().empty()) {
    QVERIFY2(sensor.startsWith(QStringLiteral("the scene has no objects: ")), qPrintable(sensor));
    QVERIFY2(sensor.contains(QStringLiteral("segmenter")), qPrintable(sensor));
  }
  QVERIFY2(sensor.contains(QStringLiteral("no camera_to_base")), qPrintable(sensor));
}

void WorkbenchStateTest::the_default_outbox_sits_beside_the_archive_without_a_doubled_folder() {
  ui::WorkbenchSettings settings = acceptingSettings();
  settings.outboxFolder.clear();
  Workbench wb(settings);
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(runAndWait(wb));
  QVERIFY(wb.editing().approveAll());
  QVERIFY2(wb.plan().send(), wb.plan().draft().sendBlocker().c_str());
  const QString sent = wb.plan().lastSentPath();
  const QString expected = qEnvironmentVariable("XDG_DATA_HOME") + QStringLiteral("/groundwork/outbox/");
  QVERIFY2(sent.startsWith(expected), qPrintable(sent));
  QVERIFY2(!sent.contains(QStringLiteral("groundwork/groundwork")), qPrintable(sent));
  wb.plan().stop();
}

void WorkbenchStateTest::a_marker_drag_is_an_undo_step_and_flags_steps_aimed_at_the_old_point() {
  Workbench wb(acceptingSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(runAndWait(wb));
  QVERIFY(wb.plan().draft().verification().clean());
  const markers::ObjectMarker original = wb.scene().current()->markers()[0];
  const int stack = wb.editing().undoStack().count();
  const cv::Point px = original.marker().px;
  QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 70, px.y)));
  QCOMPARE(wb.editing().undoStack().count(), stack + 1);
  const Eigen::Vector3d moved = wb.scene().current()->markers()[0].marker().base;
  QVERIFY((moved - original.marker().base).head<2>().norm() > 0.03);
  bool flagged = false;
  for (const auto& f : wb.plan().draft().verification().findings)
    flagged = flagged || f.kind == "target_of_moved_marker";
  QVERIFY2(flagged, wb.plan().draft().sendBlocker().c_str());
  QVERIFY(wb.input().hasUnsentEdits());

  wb.editing().undoStack().undo();
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(original.marker().base));
  QVERIFY(!wb.scene().current()->markers()[0].operatorCorrected);
  QVERIFY(wb.scene().current()->corrections().empty());
  for (const auto& f : wb.plan().draft().verification().findings) QVERIFY(f.kind != "target_of_moved_marker");
  wb.editing().undoStack().redo();
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(moved));
  QVERIFY(wb.scene().current()->markers()[0].operatorCorrected);
}

void WorkbenchStateTest::an_evaluation_case_whose_reference_misses_its_goal_is_refused() {
  app::MainWindow window(false);
  Workbench& wb = window.workbench();
  wb.settings().set(acceptingSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(runAndWait(wb));
  QVERIFY(wb.plan().draft().verification().clean());
  const QString good = test::scratch(QStringLiteral("cases/good"));
  std::filesystem::remove_all(good.toStdString());
  QVERIFY(window.saveEvaluationCase(good));
  QVERIFY(QFileInfo::exists(good + QStringLiteral("/truth.json")));

  // The truth object follows the dragged marker; the reference plan keeps the old coordinates.
  const cv::Point px = wb.scene().current()->markers()[0].marker().px;
  QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 70, px.y)));
  const QString bad = test::scratch(QStringLiteral("cases/dragged"));
  std::filesystem::remove_all(bad.toStdString());
  const Status st = window.saveEvaluationCase(bad);
  QVERIFY(!st);
  qInfo("refused: %s", st.error().c_str());
  QVERIFY2(QString::fromStdString(st.error()).contains(QStringLiteral("before a marker moved")), st.error().c_str());
  QVERIFY(!QFileInfo::exists(bad));
  QVERIFY(window.statusBar()->currentMessage().startsWith(QStringLiteral("Evaluation case not saved")));

  // The rule's own home (eval::writeAuthoredCase): a marker that lies off its object's points
  // gives a truth whose object is not where its points are; refused, nothing left behind.
  wb.editing().undoStack().undo();  // the marker back
  perception::PerceptionResult off = wb.scene().current()->perception();
  auto& m = off.markers[0];
  m.candidates[static_cast<std::size_t>(m.best)].base += Eigen::Vector3d(0.25, 0, 0);
  eval::AuthoredCase c{kTask.toStdString(), wb.plan().draft().toPlan()};
  const Status offSt = eval::writeAuthoredCase(bad.toStdString(), c, off, wb.scene().current()->planScene(),
                                               wb.settings().get().verifierSettings());
  QVERIFY(!offSt);
  QVERIFY2(QString::fromStdString(offSt.error()).contains(QStringLiteral("own points")), offSt.error().c_str());
  QVERIFY(!QFileInfo::exists(bad));
  QVERIFY(!QFileInfo::exists(bad + QStringLiteral(".writing")));
}

void WorkbenchStateTest::the_window_raises_the_dialogue_on_run_and_titles_the_session() {
  GW_REQUIRE_DISPLAY();
  app::MainWindow window(false);
  Workbench& wb = window.workbench();
  wb.settings().set(acceptingSettings());
  window.resize(1366, 768);
  window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&window));
  auto dock = [&](const char* name) { return window.findChild<QDockWidget*>(QString::fromLatin1(name)); };

  // A raw PCD: the 3D view's title says its base is the camera.
  QVERIFY(test::openAndWait(wb, {milkPcd()}));
  QVERIFY2(dock("sceneDock")->windowTitle().contains(QStringLiteral("base frame = camera")), qPrintable(dock("sceneDock")->windowTitle()));
  QVERIFY(window.windowTitle().contains(QStringLiteral("milk_cartoon_all_small_clorox.pcd")));
  QApplication::processEvents();
  window.grab().save(test::scratch(QStringLiteral("window_uncalibrated_pcd.png")));

  // README.md: a box with the whole message; the scene stays.
  QVERIFY(!wb.input().open({QStringLiteral(GW_SOURCE_DIR "/README.md")}));
  QMessageBox* box = nullptr;
  QTRY_VERIFY((box = window.findChild<QMessageBox*>(QStringLiteral("openRefusedBox"))) != nullptr);
  QVERIFY(box->text().contains(QStringLiteral("Groundwork opens:")));
  QTest::qWait(200);
  box->grab().save(test::scratch(QStringLiteral("open_refused_box.png")));
  box->accept();
  QVERIFY(wb.scene().current());

  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QCOMPARE(dock("sceneDock")->windowTitle(), QStringLiteral("3D view"));
  dock("executionDock")->raise();
  QVERIFY(wb.loop().run(kTask));
  QApplication::processEvents();
  // The dialogue tab is in front while the loop runs.
  QVERIFY(!dock("dialogueDock")->visibleRegion().isEmpty());
  QVERIFY(dock("executionDock")->visibleRegion().isEmpty());
  QVERIFY(wb.waitUntilIdle(120000));

  const QString session = test::scratch(QStringLiteral("titled.gwsession.json"));
  QVERIFY(wb.input().saveSession(session));
  QVERIFY2(window.windowTitle().contains(QStringLiteral("titled.gwsession.json")), qPrintable(window.windowTitle()));
  QVERIFY2(window.statusBar()->currentMessage().contains(QFileInfo(session).absoluteFilePath()),
           qPrintable(window.statusBar()->currentMessage()));
  QApplication::processEvents();
  window.grab().save(test::scratch(QStringLiteral("window_after_run_saved.png")));
}

GW_TEST_MAIN(WorkbenchStateTest)

}  // namespace workbench_state_gui_test

#include "workbench_state_gui_test.moc"
