// The change flow in the workbench (issue 25, section 2), on a generated cell at a seed no other
// test uses (worldgen, task 1, seed 4646) with its headphone (the target) moved 4 cm in x and 3 cm
// in y (DIR/changed): the cell is perceived and planned offline, approved and sent to the
// simulated arm, which the test's clock drives; after step 1 the watch sees the changed cell and
// stops the arm before step 2. "Re-plan from step 2" (the execution dock's action) re-plans on the
// watched view in the background; the plan editor shows the diff (the diff's changed and added
// rows marked, the old action struck through beside the new, step 1 done and locked), the
// headphone is ringed in the image and 3D views; Send waits until every changed and added step is
// approved and the whole confirmed; undo takes no approval back; Send goes on from step 2 and the
// run finishes with the grasp within 3 cm of the moved headphone's true grasp point. Each decision
// is in the archive. A rejected re-plan puts the old plan and scene back, the run stopped. On a
// robot behind rosbridge (the rosbridge test peer playing the arm) the same flow sends steps 2..
// with the prefix's record, and refuses while another robot target is set than the one step 1
// ran on. After a crash (the recovery file copied before the clean end removed it) a new
// workbench restores the stopped run with the session and re-plans from step 2 again; a recovery
// file whose stopped run does not hold is said and dropped, the session restored all the same.
// Screenshots (plan editor with the diff, image view and 3D view with the highlight) go to the
// scratch folder and are compared with tests/widgets/references/ with a tolerance.
#include "archive/archive.h"
#include "execution/execution_panel.h"
#include "image/image_panel.h"
#include "image/image_view.h"
#include "plan/plan_editor.h"
#include "plan/plan_table_model.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"
#include "worldgen/cell.h"
#include "worldgen/writer.h"

#include <QAction>
#include <QApplication>
#include <QFont>
#include <QPushButton>
#include <QTableView>
#include <QVector2D>
#include <QtTest/QtTest>

#include <cstdio>
#include <fstream>
#include <memory>

namespace replan_flow_gui_test {

using namespace gw;
using robot::ExecutionEvent;

namespace {

constexpr std::uint64_t kSeed = 4646;

nlohmann::json readJson(const QString& path) {
  std::ifstream in(path.toStdString());
  return nlohmann::json::parse(in, nullptr, false);
}

bool writeCells(const std::string& dir) {
  worldgen::WorldgenOptions options;
  options.task = 1;
  options.seed = kSeed;
  if (!worldgen::writeWorkCell(options, dir)) return false;
  auto moved = worldgen::cellWithObjectMoved(worldgen::makeWorkCell(1, kSeed), "headphone", {0.04, 0.03, 0});
  return moved && worldgen::writeCell(*moved, options, dir + "/changed");
}

bool moveTarget(const std::string& action, Eigen::Vector3d& p) {
  double x = 0, y = 0, z = 0;
  if (std::sscanf(action.c_str(), "move_to([%lf, %lf, %lf])", &x, &y, &z) != 3) return false;
  p = {x, y, z};
  return true;
}

double nearestGraspPoint(const nlohmann::json& truth, const std::string& name, const Eigen::Vector3d& at) {
  double best = 1e9;
  for (const auto& o : truth["objects"]) {
    if (o["name"] != name) continue;
    for (const auto& g : o["grasp_points"]) best = std::min(best, (Eigen::Vector3d(g[0], g[1], g[2]) - at).norm());
  }
  return best;
}

// The workbench and its panels, stopped by the watch after step 1 of the cell's plan.
struct Bench {
  ui::WorkbenchSettings settings = test::testSettings();
  std::unique_ptr<ui::Workbench> wb;
  std::unique_ptr<ui::PlanEditor> editor;
  std::unique_ptr<ui::ExecutionPanel> execution;
  std::unique_ptr<ui::ImagePanel> image;
  std::unique_ptr<ui::ScenePanel> scene;
  std::vector<ExecutionEvent> events;
  QStringList log;
  QString dir;
};

bool connected(ui::Workbench& wb) {
  return QTest::qWaitFor([&] { return wb.execution().client() && wb.execution().client()->isConnected(); }, 20000);
}

// With `robot`, the plan goes to the rosbridge test peer, whose arm waits for the test to report
// step 1 (it acknowledges the start an hour later otherwise).
bool stopAfterStep1(Bench& b, const QString& name, test::RosbridgeTestServer* robot = nullptr) {
  b.dir = test::scratch(name);
  QDir(b.dir).removeRecursively();
  if (!writeCells(b.dir.toStdString())) return qWarning("worldgen failed"), false;
  b.settings.archivePath = test::scratch(name + "_archive.db").toStdString();
  QFile::remove(QString::fromStdString(b.settings.archivePath));
  if (robot) {
    b.settings.robotTarget = "rosbridge";
    b.settings.rosbridgeUrl = robot->url().toString().toStdString();
    robot->setArm(test::ArmScript::SlowAck);
    robot->slowAckMs = 3600 * 1000;
  }
  b.wb = std::make_unique<ui::Workbench>(b.settings);
  ui::Workbench& wb = *b.wb;
  document::RobotTarget target = wb.execution().target();
  target.simulationSpeed = 0;  // the simulated arm moves on the test's clock alone
  if (!wb.execution().setTarget(target)) return false;
  if (robot && !connected(wb)) return qWarning("the workbench did not connect to the rosbridge peer"), false;
  if (!test::openAndWait(wb, {b.dir + "/scene.json"})) return false;
  b.editor = std::make_unique<ui::PlanEditor>(wb.plan(), wb.loop(), wb.statuses());
  b.editor->setConfirmation([](const QString&) { return true; });
  b.execution = std::make_unique<ui::ExecutionPanel>(wb.plan(), wb.statuses());
  b.image = std::make_unique<ui::ImagePanel>(wb.scene(), wb.loop(), wb.plan());
  b.scene = std::make_unique<ui::ScenePanel>(wb.scene(), wb.plan());
  QObject::connect(&wb.execution(), &document::ExecutionController::progressed, &wb,
                   [&b](const ExecutionEvent& e) { b.events.push_back(e); });
  QObject::connect(&wb.statuses(), &ui::StatusFacet::message, &wb, [&b](const QString& line) { b.log << line; });
  const QString task = QString::fromStdString(readJson(b.dir + "/scene.json")["task"].get<std::string>());
  if (!wb.loop().run(task) || !wb.waitUntilIdle(180000)) return qWarning("the loop did not run"), false;
  if (!wb.loop().outcome() || !wb.loop().outcome()->accepted())
    return qWarning("the plan was not accepted: %s", qPrintable(b.log.join('\n'))), false;
  b.editor->approveAllAction()->trigger();
  b.editor->sendAction()->trigger();
  if (!wb.execution().running()) return qWarning("not sent: %s", qPrintable(b.editor->blockerText())), false;
  if (b.execution->replanAction()->isEnabled()) return qWarning("re-plan offered while the arm runs"), false;
  const auto approval = wb.plan().approvalInForce();
  if (!approval) return qWarning("no approval in force"), false;
  if (robot) {  // the arm acknowledges the start within the executor's 5 s: step 1 is running
    if (!QTest::qWaitFor([&] { return !b.events.empty(); }, 10000)) return qWarning("the run did not start"), false;
    robot->publishStatus(approval->id, "1", "running");
  }
  if (auto st = wb.watchView({b.dir + "/changed/scene.json"}); !st) return qWarning("%s", st.error().c_str()), false;
  if (!QTest::qWaitFor([&] { return wb.sceneWatch().framesPerceived() == 1; }, 120000))
    return qWarning("the watch did not perceive the changed cell: %s", qPrintable(b.log.join('\n'))), false;
  if (robot) {  // step 1 is done; the watch stops the arm before step 2
    robot->publishStatus(approval->id, "1", "done");
  } else {
    wb.execution().advanceSimulation(3600);  // step 1 runs; the watch stops the arm before step 2
  }
  if (!QTest::qWaitFor([&] { return !wb.execution().running(); }, 30000)) return false;
  if (b.events.empty() || b.events.back().kind != ExecutionEvent::Kind::Stopped)
    return qWarning("the watch did not stop the run: %s", b.events.empty() ? "" : b.events.back().message.c_str()), false;
  return true;
}

bool replanAndWait(Bench& b) {
  b.execution->replanAction()->trigger();
  if (!b.wb->loop().running()) return qWarning("the re-plan did not start: %s", qPrintable(b.log.join('\n'))), false;
  if (!b.wb->waitUntilIdle(180000)) return qWarning("the re-plan did not end"), false;
  if (!b.wb->plan().replanReview()) return qWarning("no review: %s", qPrintable(b.log.join('\n'))), false;
  return true;
}

void shoot(QWidget& w, QSize size) {
  w.resize(size);
  w.show();
  QApplication::processEvents();
  QTest::qWait(100);
  QApplication::processEvents();
}

QStringList archivedNotes(const std::string& path) {
  QStringList notes;
  auto store = archive::Archive::open(path);
  if (!store) return notes;
  auto sessions = (*store)->sessions();
  if (!sessions) return notes;
  for (const auto& s : *sessions)
    if (auto decisions = (*store)->operatorDecisions(s.id))
      for (const auto& d : *decisions) notes << QString::fromStdString(d.decision + ": " + d.note);
  return notes;
}

}  // namespace

class ReplanFlowGuiTest : public QObject {
  Q_OBJECT

 private slots:
  void a_stopped_run_is_replanned_reviewed_confirmed_and_goes_on_from_step_2() {
    GW_REQUIRE_DISPLAY();
    Bench b;
    QVERIFY(stopAfterStep1(b, QStringLiteral("replan_cell_4646")));
    ui::Workbench& wb = *b.wb;
    ui::PlanFacet& plan = wb.plan();
    // The dock's action names the step the run goes on from.
    QVERIFY2(plan.canReplan(), qPrintable(plan.replanBlocker()));
    QCOMPARE(b.execution->replanAction()->text(), QStringLiteral("Re-plan from step 2"));
    QVERIFY(b.execution->replanButton().isEnabled());
    QCOMPARE(b.execution->replanAction()->shortcut(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R));
    const auto oldScene = wb.scene().current();
    QVERIFY(replanAndWait(b));
    const ui::ReplanReview& review = *plan.replanReview();
    QCOMPARE(review.executed(), std::size_t(1));
    std::printf("FIGURE seed %llu: %s\n", static_cast<unsigned long long>(kSeed), review.summary().c_str());
    // The re-plan runs on the watched view: the views show it.
    QVERIFY(wb.scene().current() != oldScene);

    // The diff in the editor: the diff's changed and added steps marked, the old action beside
    // the new, step 1 done and locked.
    const ui::PlanTableModel& model = b.editor->model();
    QCOMPARE(model.columnCount(), int(ui::PlanTableModel::ColumnCount) + 1);
    QCOMPARE(model.headerData(ui::PlanTableModel::BeforeReplanColumn, Qt::Horizontal).toString(), QStringLiteral("Before re-plan"));
    const loop::PlanDiff& diff = review.diff();
    QVERIFY2(!diff.changed.empty(), "the moved target changes the steps aimed at it");
    QStringList marked;
    for (int r = 0; r < model.rowCount(); ++r)
      marked << model.data(model.index(r, ui::PlanTableModel::StepColumn)).toString();
    for (const std::string& id : diff.changed) {
      const int row = std::stoi(id) - 1;
      QVERIFY2(marked[row].endsWith(QStringLiteral("changed")), qPrintable(marked.join(", ")));
      const QModelIndex old = model.index(row, ui::PlanTableModel::BeforeReplanColumn);
      QVERIFY(!model.data(old).toString().isEmpty());
      QVERIFY(model.data(old, Qt::FontRole).value<QFont>().strikeOut());
      QVERIFY(model.data(model.index(row, ui::PlanTableModel::ActionColumn), Qt::BackgroundRole).isValid());
      // The changed steps are the motions that followed the headphone: the same kind, moved by
      // about the 5 cm the headphone moved.
      Eigen::Vector3d was, now;
      QVERIFY(moveTarget(review.oldAction(static_cast<std::size_t>(row)), was));
      QVERIFY(moveTarget(plan.draft().step(static_cast<std::size_t>(row)).actionText, now));
      const double by = (now - was).head<2>().norm();
      QVERIFY2(by > 0.03 && by < 0.07, qPrintable(QString("step %1 moved %2 m").arg(row + 1).arg(by)));
    }
    for (const auto& a : diff.added)
      QVERIFY2(marked[std::stoi(a["step_id"].get<std::string>()) - 1].endsWith(QStringLiteral("added")), qPrintable(marked.join(", ")));
    QVERIFY2(marked[0].endsWith(QStringLiteral("done")), qPrintable(marked.join(", ")));
    QCOMPARE(model.data(model.index(0, ui::PlanTableModel::ApprovalColumn)).toString(), QStringLiteral("done (locked)"));
    QVERIFY(!(model.flags(model.index(0, ui::PlanTableModel::ActionColumn)) & Qt::ItemIsEditable));
    QVERIFY(model.flags(model.index(1, ui::PlanTableModel::ActionColumn)) & Qt::ItemIsEditable);
    QVERIFY2(b.editor->legendText().contains(QStringLiteral("done (ran, locked)")), qPrintable(b.editor->legendText()));
    QVERIFY2(b.editor->legendText().contains(QStringLiteral("headphone by")), qPrintable(b.editor->legendText()));

    // The moved headphone, ringed in both views: its old place ghosted, an arrow to the new one.
    QCOMPARE(review.moved().size(), std::size_t(1));
    const ui::MovedObject& moved = review.moved().front();
    QCOMPARE(moved.name, std::string("headphone"));
    QVERIFY2(std::abs(moved.byM - 0.05) < 0.015, qPrintable(QString::number(moved.byM)));
    QCOMPARE(b.image->view().movedObjects().size(), std::size_t(1));
    QVERIFY((QVector2D(b.image->view().movedObjects()[0].to - b.image->view().movedObjects()[0].from)).length() > 5);
    QCOMPARE(b.scene->view().movedObjects().size(), std::size_t(1));

    // Send waits: the changed and added steps are not approved, the whole not confirmed.
    QVERIFY(!b.editor->sendAction()->isEnabled());
    QVERIFY(!plan.send());
    QVERIFY(!b.editor->approveAllAction()->isEnabled());  // each changed and added step on its own
    const auto toApprove = review.rowsToApprove();
    QVERIFY(!toApprove.empty());
    for (std::size_t r : review.rowsCarriedOver())
      QCOMPARE(plan.draft().state(r), document::StepState::Approved);
    const Status early = plan.confirmReplan();
    QVERIFY2(!early && QString::fromStdString(early.error()).contains(QStringLiteral("approve the changed and added")),
             early ? "confirmed" : early.error().c_str());

    // Screenshots: the plan editor with the diff, the image and 3D views with the highlight.
    shoot(*b.editor, QSize(1100, 560));
    const QImage editorShot = b.editor->grab().toImage();
    shoot(*b.image, QSize(760, 600));
    const QImage imageShot = b.image->grab().toImage();
    shoot(*b.scene, QSize(760, 600));
    QVERIFY(QTest::qWaitFor([&] { return b.scene->view().renders() > 0; }, 20000));
    QApplication::processEvents();
    const QImage sceneShot = b.scene->grab().toImage();
    const QString e1 = test::matchReference(editorShot, QStringLiteral("replan_plan_editor"), 8.0, 0.05);
    const QString e2 = test::matchReference(imageShot, QStringLiteral("replan_image_view"), 8.0, 0.05);
    const QString e3 = test::matchReference(sceneShot, QStringLiteral("replan_scene_view"), 10.0, 0.08);

    // After the shots (a refusal replaces the editor's list of what Send waits for).
    QVERIFY(!plan.setAction(0, QStringLiteral("move_to([0.3, 0.0, 0.3])")));  // the executed step is locked
    QVERIFY(!plan.insertStep(3, QStringLiteral("release()")));                // rows stay the review's
    QVERIFY(!plan.approveAll());

    // The operator approves each changed and added step; undo takes no approval back.
    for (std::size_t r : toApprove) QVERIFY(plan.approve(static_cast<int>(r)));
    const std::uint64_t revision = plan.draft().revision();
    plan.undo();
    QCOMPARE(plan.draft().revision(), revision);
    for (std::size_t r : toApprove) QCOMPARE(plan.draft().state(r), document::StepState::Approved);
    QVERIFY(!b.editor->sendAction()->isEnabled());  // not confirmed yet
    QVERIFY(b.editor->confirmReplanAction()->isEnabled());
    b.editor->confirmReplanAction()->trigger();
    QVERIFY(review.confirmedAt(plan.draft().revision()));
    QVERIFY2(b.editor->sendAction()->isEnabled(), qPrintable(b.editor->blockerText()));

    // Send goes on from step 2, the arm standing where step 1 left it.
    b.events.clear();
    b.editor->sendAction()->trigger();
    QVERIFY2(wb.execution().running(), qPrintable(b.log.join('\n')));
    const auto approval = plan.approvalInForce();
    QVERIFY(approval.has_value());
    QVERIFY(QTest::qWaitFor([&] { return !b.events.empty(); }, 5000));
    std::optional<Eigen::Vector3d> graspedAt;
    int firstStarted = -1;
    QObject::connect(&wb.execution(), &document::ExecutionController::progressed, &wb, [&](const ExecutionEvent& e) {
      if (e.kind == ExecutionEvent::Kind::StepDone && e.step >= 0 &&
          plan.draft().step(static_cast<std::size_t>(e.step)).actionText.rfind("grasp(", 0) == 0 && !graspedAt)
        if (auto arm = plan.armState()) graspedAt = arm->tcp.translation();
    });
    // Small ticks, so that the arm's state at the grasp's end is where the grasp closed.
    for (int tick = 0; tick < 100000 && wb.execution().running(); ++tick) wb.execution().advanceSimulation(0.05);
    QVERIFY(!wb.execution().running());
    for (const auto& e : b.events)
      if (e.kind == ExecutionEvent::Kind::StepStarted && firstStarted < 0) firstStarted = e.step;
    QCOMPARE(firstStarted, 1);  // step 2, 0-based 1: step 1 is not run again
    QVERIFY2(b.events.back().kind == ExecutionEvent::Kind::Finished, b.events.back().message.c_str());
    QVERIFY(graspedAt.has_value());
    const nlohmann::json truth = readJson(b.dir + "/changed/truth.json");
    const double d = nearestGraspPoint(truth, "headphone", *graspedAt);
    std::printf("FIGURE seed %llu: the resumed run grasped %.4f m from the moved headphone's true grasp point\n",
                static_cast<unsigned long long>(kSeed), d);
    QVERIFY2(d < 0.03, qPrintable(QString::number(d)));
    QVERIFY(!b.execution->replanAction()->isEnabled());  // the run finished: nothing to re-plan

    // Every decision went to the archive.
    const QString notes = archivedNotes(b.settings.archivePath).join('\n');
    QVERIFY2(notes.contains(QStringLiteral("approve: re-plan from step 2")), qPrintable(notes));
    QVERIFY2(notes.contains(QStringLiteral("approve: confirm re-plan")), qPrintable(notes));
    QVERIFY2(notes.contains(QStringLiteral("approve: send: approval")), qPrintable(notes));
    QVERIFY2(e1.isEmpty(), qPrintable(e1));
    QVERIFY2(e2.isEmpty(), qPrintable(e2));
    QVERIFY2(e3.isEmpty(), qPrintable(e3));
  }

  void on_a_robot_behind_rosbridge_the_replan_goes_on_from_step_2_with_the_prefix_record() {
    test::RosbridgeTestServer robot;
    QVERIFY(robot.listen());
    Bench b;
    QVERIFY(stopAfterStep1(b, QStringLiteral("replan_rosbridge_cell_4646"), &robot));
    ui::Workbench& wb = *b.wb;
    ui::PlanFacet& plan = wb.plan();
    QVERIFY(QTest::qWaitFor([&] { return robot.stopsReceived() > 0; }, 10000));  // the watch's stop reached the arm
    const auto firstPlans = robot.published(robot.planTopic);
    QCOMPARE(firstPlans.size(), std::size_t(1));
    const nlohmann::json first = nlohmann::json::parse(firstPlans[0]["data"].get<std::string>());
    QCOMPARE(first["from_step"].get<int>(), 1);

    QVERIFY(replanAndWait(b));
    const ui::ReplanReview& review = *plan.replanReview();
    QCOMPARE(review.executed(), std::size_t(1));
    for (std::size_t r : review.rowsToApprove()) QVERIFY(plan.approve(static_cast<int>(r)));
    QVERIFY(plan.confirmReplan());

    // Another robot target than the one step 1 ran on: refused, nothing sent.
    const ui::WorkbenchSettings onRobot = wb.settings().get();
    ui::WorkbenchSettings onSim = onRobot;
    onSim.robotTarget = "sim";
    wb.settings().set(onSim);
    const Status elsewhere = plan.send();
    QVERIFY2(!elsewhere && QString::fromStdString(elsewhere.error()).contains(QStringLiteral("the executed steps ran on the robot at")),
             elsewhere ? "sent" : elsewhere.error().c_str());
    QVERIFY(!wb.execution().running());
    QCOMPARE(wb.execution().simulatedStepsStarted(), std::uint64_t(0));
    wb.settings().set(onRobot);
    QVERIFY(connected(wb));

    // Back on the robot: steps 2.. go out with the record of step 1, and the arm runs them.
    robot.setArm(test::ArmScript::Execute);
    b.events.clear();
    QVERIFY2(plan.send(), qPrintable(b.log.join('\n')));
    QVERIFY(QTest::qWaitFor([&] { return !wb.execution().running(); }, 30000));
    QVERIFY(!b.events.empty());
    QVERIFY2(b.events.back().kind == ExecutionEvent::Kind::Finished, b.events.back().message.c_str());
    int firstStarted = -1;
    for (const auto& e : b.events)
      if (e.kind == ExecutionEvent::Kind::StepStarted && firstStarted < 0) firstStarted = e.step;
    QCOMPARE(firstStarted, 1);  // step 2, 0-based 1: step 1 is not run again
    const auto plans = robot.published(robot.planTopic);
    QCOMPARE(plans.size(), std::size_t(2));
    const nlohmann::json resumed = nlohmann::json::parse(plans[1]["data"].get<std::string>());
    const std::size_t steps = plan.draft().size();
    QCOMPARE(resumed["from_step"].get<int>(), 2);
    QCOMPARE(resumed["steps_total"].get<std::size_t>(), steps);
    QCOMPARE(resumed["prefix_steps"].size(), std::size_t(1));
    QCOMPARE(resumed["prefix_steps"][0]["step_id"].get<std::string>(), first["task_steps"][0]["step_id"].get<std::string>());
    QCOMPARE(resumed["prefix_steps"][0]["action"], first["task_steps"][0]["action"]);
    QCOMPARE(resumed["task_steps"].size(), steps - 1);
    QCOMPARE(resumed["task_steps"][0]["step_id"].get<std::string>(), std::string("2"));
    QVERIFY(resumed.contains("prefix_sha256"));
    QCOMPARE(wb.execution().simulatedStepsStarted(), std::uint64_t(0));  // nothing ran on the simulation
    const QString notes = archivedNotes(b.settings.archivePath).join('\n');
    QVERIFY2(notes.contains(QStringLiteral("approve: confirm re-plan")), qPrintable(notes));
    QVERIFY2(notes.contains(QStringLiteral("(rosbridge)")), qPrintable(notes));
  }

  void after_a_crash_the_stopped_run_is_restored_and_replanned_from_step_2() {
    Bench b;
    QVERIFY(stopAfterStep1(b, QStringLiteral("replan_recovery_cell_4646")));
    QVERIFY(replanAndWait(b));  // a re-plan under review when the process ends
    const QString path = test::scratch(QStringLiteral("replan_recovery/session.json"));
    const QString kept = test::scratch(QStringLiteral("replan_recovery/kept.json"));
    QFile::remove(path);
    QFile::remove(kept);
    b.wb->enableRecovery(path);
    QVERIFY(b.wb->writeRecovery());
    nlohmann::json written = readJson(path);
    const nlohmann::json& run = written["recovery"]["stopped_run"];
    QVERIFY2(run.is_object(), written.dump().substr(0, 400).c_str());
    QCOMPARE(run["steps_done"].get<int>(), 1);
    QVERIFY(run["ended"].get<bool>());
    QVERIFY(run["replan_under_review"].get<bool>());
    QVERIFY2(run["target"].get<std::string>().find("simulated arm") != std::string::npos, run.dump().c_str());
    QVERIFY(QFile::copy(path, kept));  // what a crash would leave
    const ui::WorkbenchSettings settings = b.settings;
    b.editor.reset(), b.execution.reset(), b.image.reset(), b.scene.reset();
    b.wb.reset();  // the clean end removes the recovery file; the copy stays
    QVERIFY(!QFile::exists(path));

    // A stopped run that does not hold (steps_done past the plan's end): said, dropped.
    {
      nlohmann::json broken = readJson(kept);
      broken["recovery"]["stopped_run"]["steps_done"] = 99;
      const QString brokenPath = test::scratch(QStringLiteral("replan_recovery/broken.json"));
      std::ofstream(brokenPath.toStdString()) << broken.dump();
      ui::Workbench wb(settings);
      QStringList said;
      QObject::connect(&wb.statuses(), &ui::StatusFacet::message, &wb, [&](const QString& line) { said << line; });
      QVERIFY(wb.restoreRecovery(brokenPath));
      QVERIFY(wb.waitUntilIdle(120000));
      QTRY_VERIFY(!wb.plan().draft().empty());  // the session itself came back
      QVERIFY2(said.join('\n').contains(QStringLiteral("stopped run is not restored: steps_done must be")), qPrintable(said.join('\n')));
      QVERIFY(!wb.plan().canReplan());
    }

    ui::Workbench again(settings);
    document::RobotTarget target = again.execution().target();
    target.simulationSpeed = 0;
    QVERIFY(again.execution().setTarget(target));
    QStringList said;
    QObject::connect(&again.statuses(), &ui::StatusFacet::message, &again, [&](const QString& line) { said << line; });
    QVERIFY(again.restoreRecovery(kept));
    QVERIFY(again.waitUntilIdle(120000));
    QTRY_VERIFY(!again.plan().draft().empty());
    QVERIFY2(said.join('\n').contains(QStringLiteral("steps 1..1 of the last run ran on the simulated arm")), qPrintable(said.join('\n')));
    QVERIFY2(again.plan().canReplan(), qPrintable(again.plan().replanBlocker()));
    QCOMPARE(again.plan().replanFromStepNumber(), 2);
    QVERIFY(again.plan().replanFromStep());
    QVERIFY(again.waitUntilIdle(180000));
    const ui::ReplanReview* review = again.plan().replanReview();
    QVERIFY2(review, qPrintable(said.join('\n')));
    QCOMPARE(review->executed(), std::size_t(1));
    for (std::size_t r : review->rowsToApprove()) QVERIFY(again.plan().approve(static_cast<int>(r)));
    QVERIFY(again.plan().confirmReplan());
    std::vector<ExecutionEvent> events;
    QObject::connect(&again.execution(), &document::ExecutionController::progressed, &again,
                     [&](const ExecutionEvent& e) { events.push_back(e); });
    QVERIFY2(again.plan().send(), qPrintable(said.join('\n')));
    for (int tick = 0; tick < 100000 && again.execution().running(); ++tick) again.execution().advanceSimulation(0.05);
    QVERIFY(!events.empty());
    QVERIFY2(events.back().kind == ExecutionEvent::Kind::Finished, events.back().message.c_str());
    int firstStarted = -1;
    for (const auto& e : events)
      if (e.kind == ExecutionEvent::Kind::StepStarted && firstStarted < 0) firstStarted = e.step;
    QCOMPARE(firstStarted, 1);  // step 1 ran before the crash and is not run again
  }

  void a_rejected_replan_restores_the_old_plan_and_scene() {
    GW_REQUIRE_DISPLAY();
    Bench b;
    QVERIFY(stopAfterStep1(b, QStringLiteral("replan_reject_cell_4646")));
    ui::Workbench& wb = *b.wb;
    const nlohmann::json before = wb.plan().draft().toJson();
    const auto oldScene = wb.scene().current();
    // A re-plan that fails (a model that cannot start) says why in the dialogue and changes nothing.
    const ui::WorkbenchSettings good = wb.settings().get();
    ui::WorkbenchSettings bad = good;
    bad.vlm.kind = "replay";
    bad.vlm.replayPath = (b.dir + "/no_such_session.json").toStdString();
    wb.settings().set(bad);
    b.execution->replanAction()->trigger();
    QVERIFY(wb.waitUntilIdle(60000));
    QVERIFY(!wb.plan().replanReview());
    QCOMPARE(wb.plan().draft().toJson(), before);
    QCOMPARE(wb.scene().current(), oldScene);
    QString warnings;
    for (const auto& w : wb.loop().dialogue().warnings()) warnings += QString::fromStdString(w) + '\n';
    QVERIFY2(warnings.contains(QStringLiteral("re-plan failed")) && warnings.contains(QStringLiteral("no_such_session.json")),
             qPrintable(warnings));
    QVERIFY2(wb.plan().canReplan(), qPrintable(wb.plan().replanBlocker()));  // nothing lost: ask again
    wb.settings().set(good);
    QVERIFY(replanAndWait(b));
    QVERIFY(wb.plan().draft().toJson() != before);
    QVERIFY(b.editor->rejectReplanAction()->isEnabled());
    b.editor->rejectReplanAction()->trigger();
    QVERIFY(!wb.plan().replanReview());
    QCOMPARE(wb.plan().draft().toJson(), before);
    QCOMPARE(wb.scene().current(), oldScene);
    QVERIFY(!wb.execution().running());  // the run stays stopped
    QVERIFY(!b.editor->sendAction()->isEnabled());
    QCOMPARE(b.editor->model().columnCount(), int(ui::PlanTableModel::ColumnCount));
    QVERIFY(b.image->view().movedObjects().empty());
    QVERIFY(b.scene->view().movedObjects().empty());
    QVERIFY2(archivedNotes(b.settings.archivePath).join('\n').contains(QStringLiteral("reject: re-plan rejected")),
             qPrintable(archivedNotes(b.settings.archivePath).join('\n')));
    // Nothing was lost: the re-plan can be asked for again.
    QVERIFY2(wb.plan().canReplan(), qPrintable(wb.plan().replanBlocker()));
  }
};

GW_TEST_MAIN(ReplanFlowGuiTest)

}  // namespace replan_flow_gui_test

#include "replan_flow_gui_test.moc"
