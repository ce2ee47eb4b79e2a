// Panels on fake facets: the plan editor and the execution dock run on a PlanFacet written here
// (no Workbench, no scene, no arm), so what they read and what they ask for goes through the
// facet interfaces alone. The editor shows the fake's draft, its Approve, Undo and Send call the
// fake, Undo follows the fake's undo state and waits while the loop runs; the execution dock
// follows the fake's events and link.
#include "execution/execution_panel.h"
#include "plan/plan_editor.h"
#include "plan/plan_table_model.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/status_facet.h"

#include "plan/action.h"
#include "plan/plan.h"
#include "plan/verifier.h"
#include "support/test_main.h"

#include <QAction>
#include <QListWidget>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableView>
#include <QtTest>

#include <array>
#include <string>
#include <vector>

namespace fake_facet_gui_test {

using namespace gw;

namespace {

plan::Plan planOf(const std::vector<std::string>& actions) {
  plan::Plan p;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    plan::PlanStep s;
    s.id = std::to_string(i + 1);
    s.actionText = actions[i];
    s.parse = plan::parseAction(actions[i]);
    p.steps.push_back(std::move(s));
  }
  return p;
}

// A plan facet that keeps a draft of its own and counts what the panels ask of it.
class FakePlan final : public ui::PlanFacet {
 public:
  FakePlan() {
    draft_.setListeners([this](bool s) { emit draftAboutToChange(s); }, [this](bool s) { emit draftChanged(s); });
    draft_.setVerifier([](const plan::Plan&) { return plan::Verification{}; });
  }

  document::PlanDraft draft_;
  std::vector<int> approved;
  std::vector<std::string> actionsSet;
  int sends = 0, undos = 0, redos = 0, stops = 0;
  bool undoable = false, redoable = false, running = false;
  int step = -1, selected = -1;

  const document::PlanDraft& draft() const override { return draft_; }
  bool setAction(int row, const QString& text) override {
    actionsSet.push_back(text.toStdString());
    return static_cast<bool>(draft_.setAction(static_cast<std::size_t>(row), text.toStdString()));
  }
  bool setDescription(int row, const QString& text) override {
    return static_cast<bool>(draft_.setDescription(static_cast<std::size_t>(row), text.toStdString()));
  }
  bool insertStep(int, const QString&) override { return false; }
  bool removeStep(int) override { return false; }
  bool moveStep(int, int) override { return false; }
  bool approve(int row) override {
    approved.push_back(row);
    return static_cast<bool>(draft_.approve(static_cast<std::size_t>(row)));
  }
  bool reject(int row) override { return static_cast<bool>(draft_.reject(static_cast<std::size_t>(row))); }
  bool approveAll() override { return static_cast<bool>(draft_.approveAll()); }
  bool rejectAll() override { return static_cast<bool>(draft_.rejectAll()); }
  bool canUndo() const override { return undoable; }
  bool canRedo() const override { return redoable; }
  QString undoText() const override { return undoable ? QStringLiteral("move the marker of mug") : QString(); }
  void undo() override { ++undos; }
  void redo() override { ++redos; }
  Status send() override {
    ++sends;
    emit planSent(QStringLiteral("/nowhere/outbox/plan.json"));
    return {};
  }
  QString lastSentPath() const override { return QString(); }
  void stop() override { ++stops; }
  QString targetDescription() const override { return QStringLiteral("the fake arm"); }
  bool executing() const override { return running; }
  int executingStep() const override { return step; }
  std::optional<robot::ArmState> armState() const override { return std::nullopt; }
  std::optional<robot::Approval> approvalInForce() const override {
    robot::Approval a;
    a.id = "0123456789abcdef0123456789abcdef";
    return a;
  }
  void selectStep(int row) override {
    selected = row;
    emit stepSelected(row);
  }
  int selectedStep() const override { return selected; }
  ui::StepTrace trace(int) const override { return {}; }
};

class FakeLoop final : public ui::LoopFacet {
 public:
  bool busy = false;
  QString task() const override { return QStringLiteral("pick up the mug"); }
  void setTask(const QString&) override {}
  Status run(const QString&) override { return makeError("the fake runs no loop"); }
  void cancel() override {}
  bool running() const override { return busy; }
  const document::DialogueLog& dialogue() const override { return log_; }
  const std::optional<loop::LoopOutcome>& outcome() const override { return outcome_; }

 private:
  document::DialogueLog log_;
  std::optional<loop::LoopOutcome> outcome_;
};

class FakeStatuses final : public ui::StatusFacet {
 public:
  document::ComponentStatus status(document::Component) const override {
    return {document::Health::Ok, QStringLiteral("fake link up")};
  }
};

}  // namespace

class FakeFacetTest : public QObject {
  Q_OBJECT

 private slots:
  void the_plan_editor_reads_and_edits_through_the_facet();
  void the_execution_dock_follows_the_facet();
};

void FakeFacetTest::the_plan_editor_reads_and_edits_through_the_facet() {
  FakePlan plan;
  FakeLoop loop;
  FakeStatuses statuses;
  plan.draft_.load(planOf({"move_to([0.40, 0.10, 0.30])", "grasp(\"mug\")", "release()"}), 1);
  ui::PlanEditor editor(plan, loop, statuses);
  editor.setConfirmation([](const QString&) { return true; });
  QCOMPARE(editor.model().rowCount(), 3);
  QCOMPARE(editor.model().data(editor.model().index(1, ui::PlanTableModel::ActionColumn)).toString(),
           QStringLiteral("grasp"));
  QVERIFY(!editor.sendAction()->isEnabled());
  QVERIFY(!editor.undoAction()->isEnabled());

  // A cell edit goes to the facet's setAction, the row's change comes back through draftChanged.
  const QModelIndex cell = editor.model().index(1, ui::PlanTableModel::ActionColumn);
  const QString composed = editor.model().composedAction(cell, QStringLiteral("release"));
  QVERIFY2(composed.startsWith(QStringLiteral("release(")), qPrintable(composed));
  QVERIFY(editor.model().setData(cell, QStringLiteral("release")));
  QCOMPARE(plan.actionsSet, std::vector<std::string>{composed.toStdString()});
  QCOMPARE(plan.draft_.step(1).actionText, composed.toStdString());
  QCOMPARE(editor.model().data(cell).toString(), QStringLiteral("release"));

  // Approve asks the facet for the selected row; Approve all makes the draft sendable.
  editor.table().setCurrentIndex(editor.model().index(0, ui::PlanTableModel::ActionColumn));
  QCOMPARE(plan.selected, 0);
  editor.approveAction()->trigger();
  QCOMPARE(plan.approved, std::vector<int>{0});
  QCOMPARE(plan.draft_.state(0), document::StepState::Approved);
  editor.approveAllAction()->trigger();
  QVERIFY2(plan.draft_.canSend(), plan.draft_.sendBlocker().c_str());
  QVERIFY2(editor.sendAction()->isEnabled(), qPrintable(editor.blockerText()));
  editor.sendAction()->trigger();
  QCOMPARE(plan.sends, 1);

  // Undo follows the facet's undo state, and calls it.
  plan.undoable = true;
  emit plan.undoChanged();
  QVERIFY(editor.undoAction()->isEnabled());
  QVERIFY2(editor.undoAction()->toolTip().contains(QStringLiteral("move the marker of mug")),
           qPrintable(editor.undoAction()->toolTip()));
  editor.undoAction()->trigger();
  QCOMPARE(plan.undos, 1);
  QVERIFY(!editor.redoAction()->isEnabled());
  plan.redoable = true;
  emit plan.undoChanged();
  editor.redoAction()->trigger();
  QCOMPARE(plan.redos, 1);

  // While the loop runs, Undo and Redo wait (a marker taken back would move under the loop).
  loop.busy = true;
  emit statuses.busyChanged(true);
  QVERIFY(!editor.undoAction()->isEnabled());
  QVERIFY(!editor.redoAction()->isEnabled());
  QVERIFY(!editor.sendAction()->isEnabled());
  loop.busy = false;
  emit statuses.busyChanged(false);
  QVERIFY(editor.undoAction()->isEnabled());

  // An executing plan disables Send and says where it runs.
  plan.running = true;
  emit plan.executionRunningChanged(true);
  QVERIFY(!editor.sendAction()->isEnabled());
  QVERIFY2(editor.blockerText().contains(QStringLiteral("the fake arm")), qPrintable(editor.blockerText()));
}

void FakeFacetTest::the_execution_dock_follows_the_facet() {
  FakePlan plan;
  FakeStatuses statuses;
  plan.draft_.load(planOf({"move_to([0.40, 0.10, 0.30])", "release()"}), 1);
  ui::ExecutionPanel panel(plan, statuses);
  QCOMPARE(panel.linkText(), QStringLiteral("fake link up"));
  emit plan.linkStatus(false, QStringLiteral("fake link lost"));
  QCOMPARE(panel.linkText(), QStringLiteral("fake link lost"));

  plan.running = true;
  plan.step = 0;
  emit plan.planSent(QStringLiteral("/nowhere/outbox/plan.json"));
  QCOMPARE(panel.steps().count(), 2);
  QVERIFY2(panel.steps().item(0)->text().endsWith(QStringLiteral("running")), qPrintable(panel.steps().item(0)->text()));
  QVERIFY2(panel.stateText().contains(QStringLiteral("the fake arm")) &&
               panel.stateText().contains(QStringLiteral("0123456789abcdef0123456789abcdef")),
           qPrintable(panel.stateText()));

  robot::ExecutionEvent started;
  started.kind = robot::ExecutionEvent::Kind::StepStarted;
  started.step = 1;
  started.message = "step 2 running";
  emit plan.executionProgressed(started);
  QVERIFY2(panel.steps().item(1)->text().endsWith(QStringLiteral("running")), qPrintable(panel.steps().item(1)->text()));

  panel.stopButton().click();
  QCOMPARE(plan.stops, 1);
}

GW_TEST_MAIN(FakeFacetTest)

}  // namespace fake_facet_gui_test

#include "fake_facet_gui_test.moc"
