// The Workbench's one undo stack, with the session library alone (gw_session, no QtWidgets, no
// QApplication): a plan edit, a marker drag and an object name are three steps on the same stack,
// undone newest first and redone in order; undo and redo wait while the loop runs (a marker or a
// name taken back would change the scene under the loop). And the process loads no QtWidgets.
#include "session/workbench.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QSignalSpy>
#include <QtTest>

#include <string>

namespace undo_stack_test {

using gw::ui::Workbench;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

QString scratch(const QString& name) {
  const QString path = QString::fromStdString(gw::test::scratchRoot()) + QLatin1Char('/') + name;
  QDir().mkpath(path);
  return path;
}

gw::ui::WorkbenchSettings offlineSettings() {
  // The user's ledger of used approvals and operator keys: the test's own, never the real ones.
  qputenv("XDG_DATA_HOME", scratch(QStringLiteral("xdg_data")).toUtf8());
  qputenv("XDG_CONFIG_HOME", scratch(QStringLiteral("xdg_config")).toUtf8());
  gw::ui::WorkbenchSettings s = gw::ui::defaultSettings();
  s.vlm.kind = "offline";
  s.supervisorKind = "none";
  s.outboxFolder = scratch(QStringLiteral("outbox")).toStdString();
  s.archivePath = "";
  s.limits.obstacleClearance = 0.04;  // the sample mug's stray points
  return s;
}

bool openSampleAndPlan(Workbench& wb) {
  if (!wb.input().open({QStringLiteral(GW_SOURCE_DIR "/resources/samples/mug_scene.json")})) return false;
  if (!wb.waitUntilIdle(120000) || !wb.scene().current()) return false;
  if (!wb.loop().run(kTask)) return false;
  return wb.waitUntilIdle(120000) && !wb.plan().draft().empty();
}

}  // namespace

class UndoStackTest : public QObject {
  Q_OBJECT

 private slots:
  void plan_edits_marker_moves_and_names_are_steps_of_one_undo_stack();
  void undo_waits_while_the_loop_runs();
  void the_session_library_loads_no_qt_widgets();
};

void UndoStackTest::plan_edits_marker_moves_and_names_are_steps_of_one_undo_stack() {
  Workbench wb(offlineSettings());
  QVERIFY(openSampleAndPlan(wb));
  gw::ui::PlanFacet& plan = wb.plan();
  QVERIFY(!plan.canUndo());  // a plan from the loop starts the history
  QSignalSpy undoChanged(&plan, &gw::ui::PlanFacet::undoChanged);

  const std::string description = plan.draft().step(0).description;
  const gw::markers::ObjectMarker original = wb.scene().current()->markers()[0];
  const cv::Point px = original.marker().px;

  QVERIFY(plan.setDescription(0, QStringLiteral("the operator's words")));
  QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 70, px.y)));
  const Eigen::Vector3d moved = wb.scene().current()->markers()[0].marker().base;
  QVERIFY((moved - original.marker().base).head<2>().norm() > 0.03);
  QVERIFY(wb.scene().renameObject(0, QStringLiteral("blue mug"), true));
  QCOMPARE(wb.editing().undoStack().count(), 3);
  QCOMPARE(plan.undoText(), QStringLiteral("name blue mug"));
  QVERIFY(undoChanged.count() >= 3);
  QVERIFY(wb.input().hasUnsentEdits());

  // Newest first: the name, then the marker, then the plan edit.
  plan.undo();
  QCOMPARE(wb.scene().current()->markers()[0].object.name, original.object.name);
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(moved));
  QCOMPARE(plan.draft().step(0).description, std::string("the operator's words"));
  QVERIFY2(plan.undoText().startsWith(QStringLiteral("move the marker of")), qPrintable(plan.undoText()));
  plan.undo();
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(original.marker().base));
  QVERIFY(!wb.scene().current()->markers()[0].operatorCorrected);
  QCOMPARE(plan.draft().step(0).description, std::string("the operator's words"));
  plan.undo();
  QCOMPARE(plan.draft().step(0).description, description);
  QVERIFY(!plan.canUndo());
  QVERIFY(plan.canRedo());

  // Redone in order: the plan edit, the marker, the name.
  plan.redo();
  QCOMPARE(plan.draft().step(0).description, std::string("the operator's words"));
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(original.marker().base));
  plan.redo();
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(moved));
  QVERIFY(wb.scene().current()->markers()[0].operatorCorrected);
  QCOMPARE(wb.scene().current()->markers()[0].object.name, original.object.name);
  plan.redo();
  QCOMPARE(wb.scene().current()->markers()[0].object.name, std::string("blue mug"));
  QVERIFY(wb.scene().current()->markers()[0].object.fragile);
  QVERIFY(!plan.canRedo());
}

void UndoStackTest::undo_waits_while_the_loop_runs() {
  Workbench wb(offlineSettings());
  QVERIFY(openSampleAndPlan(wb));
  const gw::markers::ObjectMarker original = wb.scene().current()->markers()[0];
  const cv::Point px = original.marker().px;
  QVERIFY(wb.scene().moveMarker(0, QPoint(px.x + 70, px.y)));
  const Eigen::Vector3d moved = wb.scene().current()->markers()[0].marker().base;
  QSignalSpy said(&wb.statuses(), &gw::ui::StatusFacet::message);
  QVERIFY(wb.loop().run(kTask));
  QVERIFY(wb.loop().running());  // its end comes back as a queued call: no events run here
  wb.plan().undo();
  QVERIFY(wb.scene().current()->markers()[0].marker().base.isApprox(moved));
  QCOMPARE(wb.editing().undoStack().index(), 1);
  QVERIFY(!said.isEmpty());
  QVERIFY2(said.last().at(0).toString().contains(QStringLiteral("the loop is running")),
           qPrintable(said.last().at(0).toString()));
  QVERIFY(wb.waitUntilIdle(120000));
}

void UndoStackTest::the_session_library_loads_no_qt_widgets() {
  QFile maps(QStringLiteral("/proc/self/maps"));
  QVERIFY(maps.open(QIODevice::ReadOnly));
  const QByteArray text = maps.readAll();
  QVERIFY(text.contains("libQt6Core"));  // the check reads what it should
  QVERIFY2(!text.contains("libQt6Widgets"), "the session library's test loads QtWidgets");
  QVERIFY2(!text.contains("libvtk"), "the session library's test loads VTK");
}

GW_TEST_GUILESS_MAIN(UndoStackTest)

}  // namespace undo_stack_test

#include "undo_stack_test.moc"
