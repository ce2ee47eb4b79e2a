// The workbench end to end on real data: the mug scene from ../shared/data is perceived, the
// offline planner runs through the supervision loop on a worker thread, the dialogue fills, the
// operator edits a step, undoes it, approves all, sends, and a later marker move makes the
// approvals stale. Also every input form, bad inputs, sessions, and the settings' key rule.
#include "archive/archive.h"
#include "dialogue/confidence_chart.h"
#include "dialogue/dialogue_panel.h"
#include "image/image_panel.h"
#include "models/offline_planner.h"
#include "plan/plan_editor.h"
#include "plan/plan_table_model.h"
#include "robot/approval_ledger.h"
#include "robot/operator_keys.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QAction>
#include <QApplication>
#include <QFile>
#include <QSettings>
#include <QTableView>
#include <QtTest/QtTest>

namespace workbench_gui_test {

using namespace gw;
using document::StepState;
using ui::Workbench;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

int rowOf(const document::PlanDraft& d, const char* prefix) {
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.step(i).actionText.rfind(prefix, 0) == 0) return static_cast<int>(i);
  return -1;
}

QString writeRedwoodSequence() {
  nlohmann::json seq = {{"depth_scale", 1000},
                        {"intrinsics", test::dataFile("redwood_livingroom/camera_primesense.json").toStdString()},
                        {"rate_hz", 10}};
  for (int i = 0; i < 5; ++i) {
    seq["rgb"].push_back(test::dataFile(qPrintable(QStringLiteral("redwood_livingroom/color/%1.jpg").arg(i, 5, 10, QLatin1Char('0')))).toStdString());
    seq["depth"].push_back(test::dataFile(qPrintable(QStringLiteral("redwood_livingroom/depth/%1.png").arg(i, 5, 10, QLatin1Char('0')))).toStdString());
  }
  const QString path = test::scratch(QStringLiteral("redwood_sequence.json"));
  QFile f(path);
  if (f.open(QIODevice::WriteOnly)) f.write(nlohmann::json{{"name", "living room"}, {"sequence", seq}}.dump(2).c_str());
  return path;
}

}  // namespace

class WorkbenchTest : public QObject {
  Q_OBJECT

 private slots:
  void opens_the_sample_scene_and_reports_the_sensor_ok();
  void runs_the_offline_planner_on_a_worker_thread_and_fills_the_dialogue();
  void edit_undo_approve_all_send_then_a_marker_move_makes_it_stale();
  void a_plan_that_ran_or_was_stopped_never_enables_send_again_and_decisions_are_archived();
  void send_signs_with_the_operators_key_and_refuses_unsigned_once_keys_exist();
  void edits_and_marker_moves_are_autosaved_and_restored();
  void hover_shows_the_3d_point_in_both_frames_and_h1_to_h4();
  void dragging_a_marker_repicks_it_and_marks_it_operator_corrected();
  void selecting_a_step_highlights_its_marker_and_dialogue_entry();
  void saves_and_reopens_a_session_without_its_approvals();
  void replays_a_run_from_the_archive();
  void opens_each_input_form_data();
  void opens_each_input_form();
  void refuses_bad_inputs_without_crashing_data();
  void refuses_bad_inputs_without_crashing();
  void steps_through_a_frame_sequence_and_each_new_frame_voids_approvals();
  void robot_link_settings_persist_and_bad_names_are_refused();
  void settings_never_store_the_api_key();
};

void WorkbenchTest::opens_the_sample_scene_and_reports_the_sensor_ok() {
  Workbench wb(test::testSettings());
  QSignalSpy changed(&wb.scene(), &ui::SceneFacet::sceneChanged);
  QVERIFY(wb.input().open({test::sampleScene()}));
  QVERIFY(wb.input().perceiving());
  QVERIFY(wb.waitUntilIdle(120000));
  QCOMPARE(changed.count(), 1);
  QVERIFY(wb.scene().current());
  QCOMPARE(wb.scene().current()->frame().width(), 640);
  QCOMPARE(wb.statuses().status(document::Component::Sensor).health, document::Health::Ok);
  QVERIFY(wb.statuses().status(document::Component::Sensor).reason.contains(QStringLiteral("1 object")));
  QCOMPARE(wb.loop().task(), kTask);  // the scene file's task
  const auto& markers = wb.scene().current()->markers();
  QVERIFY(!markers.empty());
  QCOMPARE(QString::fromStdString(markers[0].object.name), QStringLiteral("mug"));
  QVERIFY(markers[0].hasMarker());
}

void WorkbenchTest::runs_the_offline_planner_on_a_worker_thread_and_fills_the_dialogue() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::DialoguePanel panel(wb.loop(), wb.plan(), wb.settings());
  QSignalSpy entries(&wb.loop(), &ui::LoopFacet::dialogueChanged);
  QSignalSpy finished(&wb.loop(), &ui::LoopFacet::loopFinished);
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.loop().running());  // run() returned while the loop goes on elsewhere
  QVERIFY(finished.wait(120000));
  QVERIFY(!wb.loop().running());
  QVERIFY(entries.count() >= 4);  // started, asked, answered, checked, supervised ...
  const auto& log = wb.loop().dialogue().entries();
  QVERIFY(!log.empty());
  const document::DialogueEntry& first = log.front();
  QCOMPARE(first.iteration, 1);
  QVERIFY(!first.prompt.empty());
  QVERIFY(QString::fromStdString(first.prompt).contains(QStringLiteral("mug")));
  QVERIFY(!first.raw.empty());
  QVERIFY(first.parsed.contains("task_steps"));
  QVERIFY(first.usage.has_value());
  QVERIFY(first.latencyMs >= 0);
  QVERIFY(first.confidence >= 0);
  QCOMPARE(first.images.size(), std::size_t(1));
  QCOMPARE(QString::fromStdString(first.model), QString::fromLatin1(models::kOfflinePlannerModel));
  QCOMPARE(panel.cardCount(), static_cast<int>(log.size()));
  QCOMPARE(panel.chart().pointCount(), static_cast<int>(log.size()));
  QVERIFY(!panel.card(0)->promptExpanded());  // collapsed by default
  QVERIFY(wb.loop().outcome().has_value());
  qInfo("outcome %s after %zu iteration(s): %s", wb.loop().outcome()->outcome.c_str(), log.size(), wb.loop().outcome()->reason.c_str());
  QVERIFY(!wb.plan().draft().empty());
  QVERIFY(wb.plan().draft().step(0).sourceIteration >= 1);
}

void WorkbenchTest::edit_undo_approve_all_send_then_a_marker_move_makes_it_stale() {
  // The sample mug has stray points 5-6 cm from the straight descent onto it: under the default
  // 0.10 m clearance the verifier flags the approach and nothing may be sent (the views test
  // shows those findings). Here the operator's clearance setting is 0.04 m.
  ui::WorkbenchSettings settings = test::testSettings();
  settings.limits.obstacleClearance = 0.04;
  Workbench wb(settings);
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.waitUntilIdle(120000));
  QVERIFY(!wb.plan().draft().empty());
  QVERIFY2(wb.plan().draft().verification().clean(), wb.plan().draft().sendBlocker().c_str());
  const std::string original = wb.plan().draft().step(0).actionText;

  // Edit the first step's parameters through the table, as the delegate would commit them.
  ui::PlanTableModel& model = editor.model();
  const QModelIndex params = model.index(0, ui::PlanTableModel::ParametersColumn);
  QVERIFY(model.setData(params, QStringLiteral("[0.30, 0.10, 0.40]")));
  QCOMPARE(QString::fromStdString(wb.plan().draft().step(0).actionText), QStringLiteral("move_to([0.30, 0.10, 0.40])"));
  QVERIFY(!model.setData(params, QStringLiteral("[0.30, 0.10")));  // refused on the spot
  QCOMPARE(wb.editing().undoStack().count(), 1);
  editor.undoAction()->trigger();
  QCOMPARE(wb.plan().draft().step(0).actionText, original);

  QVERIFY(!editor.sendAction()->isEnabled());
  editor.approveAllAction()->trigger();
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) QCOMPARE(wb.plan().draft().state(i), StepState::Approved);
  QVERIFY2(editor.sendAction()->isEnabled(), qPrintable(editor.blockerText()));
  QSignalSpy sent(&wb.plan(), &ui::PlanFacet::planSent);
  QString asked;
  editor.setConfirmation([&](const QString& q) { return asked = q, false; });
  editor.sendAction()->trigger();  // the operator answers Cancel: nothing is sent
  QCOMPARE(sent.count(), 0);
  QVERIFY2(asked.contains(QStringLiteral("the simulated arm")), qPrintable(asked));
  editor.setConfirmation([](const QString&) { return true; });
  editor.sendAction()->trigger();
  QCOMPARE(sent.count(), 1);
  QVERIFY(wb.execution().running());
  QFile file(wb.plan().lastSentPath());
  QVERIFY(file.open(QIODevice::ReadOnly));
  const auto doc = nlohmann::json::parse(file.readAll().toStdString());
  QCOMPARE(doc["plan"]["task_steps"].size(), wb.plan().draft().size());
  QCOMPARE(doc["task"].get<std::string>(), kTask.toStdString());

  // The approvals went out with the send: used up, whatever becomes of the run.
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) QCOMPARE(wb.plan().draft().state(i), StepState::Used);
  // The operator moves the mug's marker: the approval in force is stale, Send stays disabled.
  const cv::Point px = wb.scene().current()->markers()[0].marker().px;
  QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 6, px.y + 4)));
  QVERIFY(!editor.sendAction()->isEnabled());
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) QVERIFY(wb.plan().draft().state(i) != StepState::Approved);
  QVERIFY(!wb.plan().send());
  QCOMPARE(sent.count(), 1);
  // ... and the arm, which was still running the plan, stopped before its next step.
  QTRY_VERIFY(!wb.execution().running());
  QVERIFY(!wb.execution().authority().current());
}

void WorkbenchTest::a_plan_that_ran_or_was_stopped_never_enables_send_again_and_decisions_are_archived() {
  ui::WorkbenchSettings settings = test::testSettings();
  settings.limits.obstacleClearance = 0.04;  // as above: the sample mug's stray points
  settings.operatorName = "alice";
  const QString archivePath = test::scratch(QStringLiteral("decisions/archive.sqlite"));
  QFile::remove(archivePath);
  settings.archivePath = archivePath.toStdString();
  Workbench wb(settings);
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
  editor.setConfirmation([](const QString&) { return true; });
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.waitUntilIdle(120000));
  QVERIFY2(wb.plan().draft().verification().clean(), wb.plan().draft().sendBlocker().c_str());

  editor.approveAllAction()->trigger();
  QSignalSpy sent(&wb.plan(), &ui::PlanFacet::planSent);
  editor.sendAction()->trigger();
  QCOMPARE(sent.count(), 1);
  const auto first = wb.execution().authority().current();
  QVERIFY(first);
  // The approval went into the user's ledger before anything moved.
  auto ledger = robot::ApprovalLedger::open(robot::defaultLedgerPath());
  QVERIFY(ledger.ok());
  QVERIFY(*(*ledger)->used(first->id));
  QVERIFY(wb.execution().running());
  QVERIFY(!editor.sendAction()->isEnabled());
  wb.execution().advanceSimulation(3600);  // the run to its end
  QVERIFY(!wb.execution().running());
  // The plan ran: the same approvals never enable Send again (issue 23, row 12).
  QVERIFY(!editor.sendAction()->isEnabled());
  QVERIFY2(editor.blockerText().contains(QStringLiteral("already used")), qPrintable(editor.blockerText()));
  QVERIFY(!wb.plan().send());
  QCOMPARE(sent.count(), 1);
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) QCOMPARE(wb.plan().draft().state(i), StepState::Used);

  // A new approval is a new decision: it sends, under another id; Stop ends it and Send stays off.
  editor.approveAllAction()->trigger();
  QVERIFY(editor.sendAction()->isEnabled());
  editor.sendAction()->trigger();
  QCOMPARE(sent.count(), 2);
  const auto second = wb.execution().authority().current();
  QVERIFY(second && second->id != first->id);
  wb.plan().stop();
  QTRY_VERIFY(!wb.execution().running());
  QVERIFY(!editor.sendAction()->isEnabled());
  QVERIFY(!wb.plan().send());

  // Every decision reached the archive, with the loop's session.
  auto store = archive::Archive::open(archivePath.toStdString());
  QVERIFY(store.ok());
  auto sessions = (*store)->sessions();
  QVERIFY(sessions.ok());
  QCOMPARE(sessions->size(), std::size_t(1));
  auto decisions = (*store)->operatorDecisions(sessions->front().id);
  QVERIFY(decisions.ok());
  QStringList seen;
  for (const auto& d : *decisions) seen << QString::fromStdString(d.decision + " " + d.note);
  QCOMPARE(decisions->size(), std::size_t(5));  // approve, send, approve, send, stop
  QVERIFY2(seen[0].startsWith(QStringLiteral("approve Approve all steps")), qPrintable(seen.join('\n')));
  QVERIFY2(seen[1].startsWith(QStringLiteral("approve send: approval ") + QString::fromStdString(first->id)),
           qPrintable(seen.join('\n')));
  QVERIFY2(seen[3].startsWith(QStringLiteral("approve send: approval ") + QString::fromStdString(second->id)),
           qPrintable(seen.join('\n')));
  QVERIFY2(seen[4].startsWith(QStringLiteral("reject stop: ")) && seen[4].contains(QString::fromStdString(second->id)),
           qPrintable(seen.join('\n')));
  QVERIFY(seen[4].contains(QStringLiteral("(by alice)")));
  QVERIFY((*decisions)[1].after.contains("approval"));
  QVERIFY((*decisions)[1].iteration.has_value());
}

void WorkbenchTest::send_signs_with_the_operators_key_and_refuses_unsigned_once_keys_exist() {
  ui::WorkbenchSettings settings = test::testSettings();
  settings.limits.obstacleClearance = 0.04;
  settings.operatorName = "alice";
  const std::string config = robot::defaultConfigDir();  // the test's XDG_CONFIG_HOME
  QVERIFY(QString::fromStdString(config).startsWith(test::scratch(QStringLiteral("xdg_config"))));
  std::filesystem::remove_all(config);
  QVERIFY(robot::createOperatorKey(config, "alice").ok());
  Workbench wb(settings);
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.waitUntilIdle(120000));
  QVERIFY(wb.editing().approveAll());
  QVERIFY(wb.plan().send());
  auto signedOne = wb.execution().authority().current();
  QVERIFY(signedOne && !signedOne->signature.empty());  // the workbench signs when it has the key
  QVERIFY(robot::verifySignature({signedOne->signatureKey, signedOne->signature}, robot::approvalSigningText(*signedOne)));
  wb.plan().stop();
  QTRY_VERIFY(!wb.execution().running());

  // The private key gone, alice.pub still trusted: an unsigned Send is refused ...
  std::filesystem::remove(robot::operatorKeyFiles(config, "alice").privateKey);
  QVERIFY(wb.editing().approveAll());
  const Status refused = wb.plan().send();
  QVERIFY(!refused);
  QVERIFY2(refused.error().find("is not signed, and operators' keys exist") != std::string::npos, refused.error().c_str());
  QVERIFY(!wb.execution().running());
  // ... unless the operator's setting allows it (off by default).
  QVERIFY(!ui::defaultSettings().allowUnsignedApprovals);
  settings.allowUnsignedApprovals = true;
  wb.settings().set(settings);
  QVERIFY(wb.editing().approveAll());
  const Status allowed = wb.plan().send();
  QVERIFY2(allowed.ok(), allowed.ok() ? "" : allowed.error().c_str());
  QVERIFY(wb.execution().authority().current()->signature.empty());
  wb.plan().stop();
  std::filesystem::remove_all(config);
}

void WorkbenchTest::edits_and_marker_moves_are_autosaved_and_restored() {
  const QString path = test::scratch(QStringLiteral("recovery/session.json"));
  const QString kept = test::scratch(QStringLiteral("recovery/kept.json"));
  QFile::remove(path);
  QFile::remove(kept);
  cv::Point moved;
  {
    Workbench wb(test::testSettings());
    wb.enableRecovery(path);
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    QVERIFY(wb.loop().run(kTask));
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(wb.editing().setAction(0, QStringLiteral("move_to([0.31, 0.11, 0.41])")));
    QVERIFY(wb.editing().approveAll());
    const cv::Point px = wb.scene().current()->markers()[0].marker().px;
    moved = {px.x + 6, px.y + 4};
    QVERIFY(wb.scene().moveMarker(0, QPoint(moved.x, moved.y)));
    // Written shortly after the last change, without any save by the operator.
    auto hasEdits = [&] {
      QFile f(path);
      if (!f.open(QIODevice::ReadOnly)) return false;
      auto doc = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);  // not const: [] on a gap is null
      return doc.is_object() && doc["plan"]["task_steps"][0]["action"] == "move_to([0.31, 0.11, 0.41])" &&
             doc["marker_corrections"].size() == 1 && doc["task"] == kTask.toStdString();
    };
    QTRY_VERIFY_WITH_TIMEOUT(hasEdits(), 5000);
    QVERIFY(QFile::copy(path, kept));  // what a crash would leave
  }
  QVERIFY2(!QFile::exists(path), "a clean end left the recovery file behind");
  Workbench again(test::testSettings());
  QVERIFY(again.restoreRecovery(kept));
  QVERIFY(again.waitUntilIdle(120000));
  QTRY_VERIFY(!again.plan().draft().empty());
  QCOMPARE(again.plan().draft().step(0).actionText, std::string("move_to([0.31, 0.11, 0.41])"));
  QCOMPARE(again.loop().task(), kTask);
  const auto& corrections = again.scene().current()->corrections();
  QCOMPARE(corrections.size(), std::size_t(1));
  QCOMPARE(corrections.begin()->second, moved);
  // Restored approvals are never in force: the operator approves again.
  for (std::size_t i = 0; i < again.plan().draft().size(); ++i)
    QVERIFY(again.plan().draft().state(i) != StepState::Approved);
  QVERIFY(!again.plan().draft().canSend());
}

void WorkbenchTest::hover_shows_the_3d_point_in_both_frames_and_h1_to_h4() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::ImagePanel panel(wb.scene(), wb.loop(), wb.plan());
  panel.resize(800, 640);
  panel.show();
  QVERIFY(QTest::qWaitForWindowExposed(&panel));
  const cv::Point px = wb.scene().current()->markers()[0].marker().px;
  const QPointF at = panel.view().toWidget(QPointF(px.x, px.y));
  QTest::mouseMove(&panel.view(), at.toPoint());
  QTRY_VERIFY(panel.readoutText().contains(QStringLiteral("base [")));
  const QPointF img = panel.view().toImage(at.toPoint());
  const document::PixelReadout r = wb.scene().current()->readout(static_cast<int>(std::floor(img.x() + 0.5)), static_cast<int>(std::floor(img.y() + 0.5)));
  QVERIFY(r.hasPoint);
  QCOMPARE(panel.readoutText(), QString::fromStdString(r.text()));
  for (const char* term : {"camera [", "H1 ", "H2 ", "H3 ", "H4 ", "mug"}) QVERIFY(panel.readoutText().contains(QLatin1String(term)));
  QVERIFY((r.base - wb.scene().current()->frame().cameraToBase * r.camera).norm() < 1e-9);
}

void WorkbenchTest::dragging_a_marker_repicks_it_and_marks_it_operator_corrected() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::ImagePanel panel(wb.scene(), wb.loop(), wb.plan());
  panel.resize(800, 640);
  panel.show();
  QVERIFY(QTest::qWaitForWindowExposed(&panel));
  const markers::ObjectMarker before = wb.scene().current()->markers()[0];
  const QPointF from = panel.view().toWidget(QPointF(before.marker().px.x, before.marker().px.y));
  const QPoint target(before.marker().px.x - 12, before.marker().px.y + 10);
  const QPointF to = panel.view().toWidget(QPointF(target));
  QSignalSpy changed(&wb.scene(), &ui::SceneFacet::sceneChanged);
  QTest::mousePress(&panel.view(), Qt::LeftButton, Qt::NoModifier, from.toPoint());
  QTest::mouseMove(&panel.view(), ((from + to) / 2).toPoint());
  QTest::mouseMove(&panel.view(), to.toPoint());
  QTest::mouseRelease(&panel.view(), Qt::LeftButton, Qt::NoModifier, to.toPoint());
  QCOMPARE(changed.count(), 1);
  QCOMPARE(changed.at(0).at(0).toBool(), false);  // the markers changed, not the frame
  const markers::ObjectMarker& after = wb.scene().current()->markers()[0];
  QVERIFY(after.operatorCorrected);
  QVERIFY(after.hasMarker());
  QVERIFY(std::hypot(after.marker().px.x - target.x(), after.marker().px.y - target.y()) < 15);
  QVERIFY(after.marker().px != before.marker().px);
  // The verifier's scene follows the corrected marker.
  QVERIFY((wb.scene().current()->planScene().objects[0].marker - after.marker().base).norm() < 1e-3);
}

void WorkbenchTest::selecting_a_step_highlights_its_marker_and_dialogue_entry() {
  Workbench wb(test::testSettings());
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
  ui::DialoguePanel dialogue(wb.loop(), wb.plan(), wb.settings());
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.waitUntilIdle(120000));
  const int grasp = rowOf(wb.plan().draft(), "grasp");
  QVERIFY(grasp >= 0);
  QSignalSpy selected(&wb.plan(), &ui::PlanFacet::stepSelected);
  editor.table().setCurrentIndex(editor.model().index(grasp, ui::PlanTableModel::ActionColumn));
  QCOMPARE(selected.count(), 1);
  QCOMPARE(wb.plan().selectedStep(), grasp);
  const ui::StepTrace t = wb.plan().trace(grasp);
  QCOMPARE(t.objectIndex, 0);  // the mug
  QVERIFY(t.target.has_value());
  QVERIFY(t.closedAfter);
  QCOMPARE(t.iteration, wb.plan().draft().step(static_cast<std::size_t>(grasp)).sourceIteration);
  bool highlighted = false;
  for (int i = 0; i < dialogue.cardCount(); ++i)
    highlighted |= dialogue.card(i)->iteration() == t.iteration && !dialogue.card(i)->styleSheet().isEmpty();
  QVERIFY(highlighted);
}

void WorkbenchTest::saves_and_reopens_a_session_without_its_approvals() {
  const QString path = test::scratch(QStringLiteral("mug.gwsession.json"));
  std::size_t steps = 0, entries = 0;
  cv::Point moved;
  {
    Workbench wb(test::testSettings());
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    QVERIFY(wb.loop().run(kTask));
    QVERIFY(wb.waitUntilIdle(120000));
    const cv::Point px = wb.scene().current()->markers()[0].marker().px;
    QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 5, px.y)));
    moved = wb.scene().current()->markers()[0].marker().px;
    QVERIFY(wb.editing().approveAll());
    steps = wb.plan().draft().size();
    entries = wb.loop().dialogue().entries().size();
    QVERIFY(wb.input().saveSession(path));
  }
  Workbench wb(test::testSettings());
  QVERIFY(wb.input().openSession(path));
  QVERIFY(wb.waitUntilIdle(120000));
  QCOMPARE(wb.plan().draft().size(), steps);
  QCOMPARE(wb.loop().dialogue().entries().size(), entries);
  QVERIFY(wb.scene().current()->markers()[0].operatorCorrected);
  QCOMPARE(wb.scene().current()->markers()[0].marker().px, moved);
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) QCOMPARE(wb.plan().draft().state(i), StepState::Pending);
  QVERIFY(!wb.plan().draft().canSend());
  QVERIFY(!wb.input().openSession(test::sampleScene()));  // a scene is not a session
}

void WorkbenchTest::replays_a_run_from_the_archive() {
  const QString archivePath = test::scratch(QStringLiteral("archive.sqlite"));
  QFile::remove(archivePath);
  ui::WorkbenchSettings s = test::testSettings();
  s.archivePath = archivePath.toStdString();
  std::size_t entries = 0, steps = 0;
  {
    Workbench wb(s);
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    QVERIFY(wb.loop().run(kTask));
    QVERIFY(wb.waitUntilIdle(120000));
    const auto& warnings = wb.loop().outcome()->warnings;
    const std::string last = warnings.empty() ? std::string() : warnings.back();
    QVERIFY2(!QString::fromStdString(last).contains(QStringLiteral("archive")), last.c_str());
    entries = wb.loop().dialogue().entries().size();
    steps = wb.plan().draft().size();
  }
  Workbench wb(s);
  auto sessions = wb.input().archivedSessions();
  QVERIFY2(sessions, sessions ? "" : sessions.error().c_str());
  QCOMPARE(sessions->size(), std::size_t(1));
  QVERIFY(sessions->front().second.contains(kTask));
  QVERIFY(wb.input().openArchivedSession(sessions->front().first));
  QVERIFY(wb.waitUntilIdle(120000));
  QCOMPARE(wb.loop().dialogue().entries().size(), entries);
  QVERIFY(!wb.loop().dialogue().entries().front().prompt.empty());
  QCOMPARE(wb.plan().draft().size(), steps);
  QCOMPARE(wb.loop().task(), kTask);
  QVERIFY(!wb.input().openArchivedSession(sessions->front().first + 100));
}

void WorkbenchTest::opens_each_input_form_data() {
  QTest::addColumn<QStringList>("paths");
  QTest::addColumn<QString>("kind");
  QTest::addColumn<int>("width");
  QTest::newRow("scene file") << QStringList{test::sampleScene()} << "scene" << 640;
  QTest::newRow("organized PCD") << QStringList{test::dataFile("pcd/milk_cartoon_all_small_clorox.pcd")} << "pcd" << 640;
  QTest::newRow("RGB-D pair, depth first") << QStringList{test::dataFile("tum/TUM_depth.png"), test::dataFile("tum/TUM_color.png")}
                                           << "rgbd" << 640;
  QTest::newRow("KITTI frame folder") << QStringList{test::dataFile("kitti/000008")} << "kitti" << 1242;
  QTest::newRow("a file of a KITTI frame") << QStringList{test::dataFile("kitti/000008/velodyne.bin")} << "kitti" << 1242;
}

void WorkbenchTest::opens_each_input_form() {
  QFETCH(QStringList, paths);
  QFETCH(QString, kind);
  QFETCH(int, width);
  Workbench wb(test::testSettings());
  QVERIFY2(test::openAndWait(wb, paths), qPrintable(wb.statuses().status(document::Component::Sensor).reason));
  QCOMPARE(QString::fromStdString(wb.input().opened()->kind), kind);
  QCOMPARE(wb.scene().current()->frame().width(), width);
  QVERIFY(wb.statuses().status(document::Component::Sensor).health != document::Health::Error);
}

void WorkbenchTest::refuses_bad_inputs_without_crashing_data() {
  QTest::addColumn<QStringList>("paths");
  QTest::addColumn<QString>("contents");  // written to the first path when not empty
  QTest::newRow("missing file") << QStringList{test::scratch(QStringLiteral("nothing.pcd"))} << "";
  QTest::newRow("garbage PCD") << QStringList{test::scratch(QStringLiteral("garbage.pcd"))} << "not a point cloud\n";
  QTest::newRow("JSON that is no scene") << QStringList{test::scratch(QStringLiteral("noscene.json"))} << "{\"hello\": 1}";
  QTest::newRow("truncated JSON") << QStringList{test::scratch(QStringLiteral("truncated.json"))} << "{\"input\": {";
  QTest::newRow("an image alone") << QStringList{test::dataFile("tum/TUM_color.png")} << "";
  QTest::newRow("two colour images") << QStringList{test::dataFile("tum/TUM_color.png"), test::dataFile("redwood_livingroom/color/00000.jpg")} << "";
  QTest::newRow("three files") << QStringList{test::sampleScene(), test::sampleScene(), test::sampleScene()} << "";
  QTest::newRow("unknown extension") << QStringList{test::scratch(QStringLiteral("scan.xyz"))} << "1 2 3\n";
}

void WorkbenchTest::refuses_bad_inputs_without_crashing() {
  QFETCH(QStringList, paths);
  QFETCH(QString, contents);
  if (!contents.isEmpty()) {
    QFile f(paths.first());
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(contents.toUtf8());
  }
  Workbench wb(test::testSettings());
  const bool started = static_cast<bool>(wb.input().open(paths));
  QVERIFY(wb.waitUntilIdle(60000));
  QVERIFY(!wb.scene().current());
  QCOMPARE(wb.statuses().status(document::Component::Sensor).health, document::Health::Error);
  QVERIFY(!wb.statuses().status(document::Component::Sensor).reason.isEmpty());
  qInfo("%s: %s", started ? "perception refused" : "open refused", qPrintable(wb.statuses().status(document::Component::Sensor).reason));
  QVERIFY(!wb.loop().run(kTask));
}

void WorkbenchTest::steps_through_a_frame_sequence_and_each_new_frame_voids_approvals() {
  Workbench wb(test::testSettings());
  QVERIFY2(test::openAndWait(wb, {writeRedwoodSequence()}), qPrintable(wb.statuses().status(document::Component::Sensor).reason));
  QCOMPARE(wb.input().frameCount(), 5);
  QCOMPARE(wb.input().frameIndex(), 0);
  QCOMPARE(wb.input().frameRateHz(), 10.0);
  QVERIFY(wb.editing().insertStep(0, QStringLiteral("move_to([0.4, 0.0, 0.5])")));
  QVERIFY(wb.editing().approveAll());
  QCOMPARE(wb.plan().draft().state(0), StepState::Approved);
  QVERIFY(wb.input().showFrame(1));
  QVERIFY(!wb.input().showFrame(2));  // one frame at a time
  QVERIFY(wb.waitUntilIdle(120000));
  QCOMPARE(wb.input().frameIndex(), 1);
  QCOMPARE(wb.scene().current()->perception().historyFrames, 1);
  QCOMPARE(wb.plan().draft().state(0), StepState::Stale);
  QVERIFY(!wb.input().showFrame(5));
}

void WorkbenchTest::robot_link_settings_persist_and_bad_names_are_refused() {
  const QString path = test::scratch(QStringLiteral("robot.ini"));
  QFile::remove(path);
  ui::WorkbenchSettings s = test::testSettings();
  s.robotTarget = "rosbridge";
  s.rosbridgeUrl = "ws://10.0.0.7:9090";
  s.rosPlanTopic = "/cell/plan";
  s.rosTargetsTopic = "/cell/targets";
  s.rosStartService = "/cell/start";
  s.rosStopService = "/cell/halt";
  s.operatorName = "alice";
  s.imageFormat = "jpeg";
  QVERIFY(s.validate().ok());
  {
    QSettings store(path, QSettings::IniFormat);
    QVERIFY(ui::saveSettings(store, s).ok());
  }
  {
    QSettings store(path, QSettings::IniFormat);
    const ui::WorkbenchSettings back = ui::loadSettings(store, test::testSettings());
    QCOMPARE(back.imageFormat, std::string("jpeg"));
    QCOMPARE(back.robotTarget, std::string("rosbridge"));
    QCOMPARE(back.rosbridgeUrl, std::string("ws://10.0.0.7:9090"));
    QCOMPARE(back.rosPlanTopic, std::string("/cell/plan"));
    QCOMPARE(back.rosTargetsTopic, std::string("/cell/targets"));
    QCOMPARE(back.rosStartService, std::string("/cell/start"));
    QCOMPARE(back.rosStopService, std::string("/cell/halt"));
    QCOMPARE(back.operatorOrLogin(), std::string("alice"));
  }
  ui::WorkbenchSettings bad = s;
  bad.rosStopService = "halt";
  QVERIFY(!bad.validate().ok());
  bad = s;
  bad.rosbridgeUrl = "http://10.0.0.7:9090";
  QVERIFY(!bad.validate().ok());
  bad = s;
  bad.robotTarget = "ur5";
  QVERIFY(!bad.validate().ok());
}

void WorkbenchTest::settings_never_store_the_api_key() {
  const QString path = test::scratch(QStringLiteral("settings.ini"));
  QFile::remove(path);
  ui::WorkbenchSettings s = test::testSettings();
  s.vlm.kind = "openai";
  s.vlm.apiKey = "sk-test-secret-key";
  s.limits.maxForceN = 8;
  {
    QSettings store(path, QSettings::IniFormat);
    QVERIFY(ui::saveSettings(store, s).ok());
  }
  QFile raw(path);
  QVERIFY(raw.open(QIODevice::ReadOnly));
  const QByteArray text = raw.readAll();
  QVERIFY(!text.contains("sk-test-secret-key"));
  QVERIFY(text.contains("max_grip_force_n=8"));
  raw.close();
  {
    QSettings store(path, QSettings::IniFormat);
    const ui::WorkbenchSettings back = ui::loadSettings(store, test::testSettings());
    QCOMPARE(back.limits.maxForceN, 8.0);
    QVERIFY(back.vlm.apiKey.empty());
    QCOMPARE(QString::fromStdString(back.vlm.kind), QStringLiteral("openai"));
  }
  s.rememberApiKey = true;
  {
    QSettings store(path, QSettings::IniFormat);
    QVERIFY(ui::saveSettings(store, s).ok());
  }
  QVERIFY(raw.open(QIODevice::ReadOnly));
  QVERIFY(!raw.readAll().contains("sk-test-secret-key"));  // a remembered key goes to the key store
  raw.close();
  {  // a hand-edited, contradictory store falls back to the defaults
    QSettings store(path, QSettings::IniFormat);
    store.setValue("robot/fragile_grip_force_n", 50);
    store.sync();
    QCOMPARE(ui::loadSettings(store, test::testSettings()).limits.fragileForceN,
             test::testSettings().limits.fragileForceN);
  }
}

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  WorkbenchTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace workbench_gui_test

#include "workbench_gui_test.moc"
