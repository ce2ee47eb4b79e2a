// The plan draft and its undoable edits: every edit is checked against the plan grammar and is
// one undo step, approvals are never undo steps (an undo or redo never gives one back), approvals
// go stale on any change of plan, frame or marker and are used up by a Send, and Send is enabled
// only when every step is approved at the current revision and the real verifier finds nothing.
#include "models/offline_planner.h"
#include "plan/verifier.h"
#include "session/plan_editing.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <random>

namespace plan_draft_gui_test {

using namespace gw;
using document::PlanDraft;
using ui::PlanEditing;
using document::StepState;

namespace {

const char* kTask = "pick up the mug";

plan::Scene tabletopScene() {
  const nlohmann::json j = {
      {"image_size", {640, 480}},
      {"objects",
       {{{"name", "mug"}, {"label", 1}, {"fragile", false}, {"marker_base", {0.41, 0.12, 0.05}},
         {"marker_px", {320, 240}}, {"confidence", 0.9},
         {"extent_base", {{"min", {0.37, 0.08, 0.0}}, {"max", {0.45, 0.16, 0.10}}}}}}},
      {"table_plane_base", {0, 0, 1, 0}}};
  auto scene = plan::sceneFromJson(j, "", false);
  return scene ? *scene : plan::Scene{};
}

PlanDraft::Verifier realVerifier() {
  auto scene = std::make_shared<plan::Scene>(tabletopScene());
  return [scene](const plan::Plan& p) { return plan::verifyPlan(p, *scene, kTask); };
}

// The offline planner's plan for the task: what the loop would hand the draft.
plan::Plan offlinePlan() {
  const nlohmann::json context = {
      {"kind", "vlm"}, {"strategy", "direct"}, {"task", kTask},
      {"objects", {{{"name", "mug"}, {"label", 1}, {"fragile", false}, {"position", {0.41, 0.12, 0.05}},
                    {"extent_min", {0.37, 0.08, 0.0}}, {"extent_max", {0.45, 0.16, 0.10}}}}},
      {"constraints", {{"max_grip_force_n", 10}, {"fragile_grip_force_n", 5}, {"min_obstacle_distance_m", 0.1},
                       {"safe_zone", {{"min", {0, -1, 0}}, {"max", {1, 1, 1}}}}}}};
  auto answer = models::planOffline(context);
  if (!answer) return {};
  auto p = plan::planFromJson(*answer);
  return p ? *p : plan::Plan{};
}

// What canSend() must equal, worked out independently of the draft's own code.
bool sendAllowed(const PlanDraft& d) {
  if (d.empty() || !d.verified() || !d.verification().clean()) return false;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto& s = d.step(i);
    if (!s.parse.ok() || s.approval != document::Approval::Approved || s.approvedAt != d.revision()) return false;
  }
  return true;
}

}  // namespace

class PlanDraftTest : public QObject {
  Q_OBJECT

 private slots:
  void the_offline_plan_verifies_clean_and_starts_unapproved();
  void cell_edits_are_checked_against_the_plan_grammar_data();
  void cell_edits_are_checked_against_the_plan_grammar();
  void each_edit_is_one_undo_step();
  void any_plan_change_makes_approvals_stale_data();
  void any_plan_change_makes_approvals_stale();
  void a_new_frame_or_a_moved_marker_makes_approvals_stale();
  void send_needs_every_step_approved_and_a_clean_verification();
  void a_verifier_finding_blocks_send_even_when_all_is_approved();
  void no_verifier_means_no_send();
  void rejected_steps_block_send();
  void approve_all_refuses_a_plan_with_an_unparsable_step();
  void approving_is_never_an_undo_step_and_redo_never_reapproves();
  void a_sent_plan_needs_approving_again_to_be_sent_again();
  void reorder_renumbers_and_findings_follow_positions();
  void refuses_out_of_range_rows_and_oversized_plans();
  void splits_and_joins_action_cells_data();
  void splits_and_joins_action_cells();
  void random_edit_sequences_never_enable_send_wrongly();
};

void PlanDraftTest::the_offline_plan_verifies_clean_and_starts_unapproved() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  const plan::Plan p = offlinePlan();
  QVERIFY2(p.steps.size() >= 3, "the offline planner gave no plan");
  e.loadPlan(p, 2);
  QCOMPARE(e.draft().size(), p.steps.size());
  QVERIFY2(e.draft().verification().clean(),
           e.draft().verification().findings.empty() ? "" : e.draft().verification().findings[0].message.c_str());
  for (std::size_t i = 0; i < e.draft().size(); ++i) {
    QCOMPARE(e.draft().state(i), StepState::Pending);
    QCOMPARE(e.draft().step(i).sourceIteration, 2);
  }
  QVERIFY(!e.draft().canSend());
  QCOMPARE(e.undoStack().count(), 0);  // loading is not an operator edit
}

void PlanDraftTest::cell_edits_are_checked_against_the_plan_grammar_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<bool>("accepted");
  QTest::newRow("move_to list") << "move_to([0.40, 0.12, 0.20])" << true;
  QTest::newRow("move_to in cm") << "move_to(40cm, 12cm, 20cm)" << true;
  QTest::newRow("grasp with force") << "grasp('mug', force=4)" << true;
  QTest::newRow("release") << "release()" << true;
  QTest::newRow("rotate") << "rotate(90)" << true;
  QTest::newRow("unknown function") << "teleport([0, 0, 0])" << false;
  QTest::newRow("unbalanced") << "move_to([0.4, 0.1, 0.2)" << false;
  QTest::newRow("empty") << "   " << false;
  QTest::newRow("code injection is only text") << "__import__('os').system('rm -rf /')" << false;
  QTest::newRow("too many arguments") << "release(1, 2, 3, 4)" << false;
  QTest::newRow("oversized") << QString(3000, QLatin1Char('x')) << false;
}

void PlanDraftTest::cell_edits_are_checked_against_the_plan_grammar() {
  QFETCH(QString, text);
  QFETCH(bool, accepted);
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  const auto before = e.draft().snapshot();
  const auto revision = e.draft().revision();
  QSignalSpy refused(&e, &PlanEditing::editRefused);
  QCOMPARE(e.setAction(0, text), accepted);
  QCOMPARE(e.undoStack().count(), accepted ? 1 : 0);
  if (accepted) {
    QCOMPARE(QString::fromStdString(e.draft().step(0).actionText), text.trimmed());
    QVERIFY(e.draft().revision() > revision);
  } else {
    QCOMPARE(refused.count(), 1);
    QVERIFY(refused.at(0).at(0).toString().contains(QStringLiteral("step 1")));
    QCOMPARE(e.draft().step(0).actionText, before[0].actionText);
    QCOMPARE(e.draft().revision(), revision);
  }
}

void PlanDraftTest::each_edit_is_one_undo_step() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  const auto original = e.draft().toJson();
  const std::size_t n = e.draft().size();
  QVERIFY(e.setAction(0, QStringLiteral("move_to([0.41, 0.12, 0.25])")));
  QVERIFY(e.insertStep(1, QStringLiteral("rotate(45)")));
  QVERIFY(e.moveStep(1, 2));
  QVERIFY(e.removeStep(0));
  QCOMPARE(e.undoStack().count(), 4);
  QCOMPARE(e.draft().size(), n);
  for (int i = 0; i < 4; ++i) e.undoStack().undo();
  QCOMPARE(e.draft().toJson(), original);
  for (int i = 0; i < 4; ++i) e.undoStack().redo();
  QCOMPARE(QString::fromStdString(e.draft().step(1).actionText), QStringLiteral("rotate(45)"));
  QCOMPARE(e.draft().size(), n);
}

void PlanDraftTest::any_plan_change_makes_approvals_stale_data() {
  QTest::addColumn<int>("change");
  QTest::newRow("edit a cell") << 0;
  QTest::newRow("add a step") << 1;
  QTest::newRow("delete a step") << 2;
  QTest::newRow("move a step") << 3;
  QTest::newRow("undo an earlier edit") << 4;
}

void PlanDraftTest::any_plan_change_makes_approvals_stale() {
  QFETCH(int, change);
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  if (change == 4) QVERIFY(e.setAction(0, QStringLiteral("move_to([0.41, 0.12, 0.16])")));
  const int undoSteps = e.undoStack().count();
  QVERIFY(e.approveAll());
  QVERIFY(e.draft().canSend());
  switch (change) {
    case 0: QVERIFY(e.setAction(0, QStringLiteral("move_to([0.41, 0.12, 0.17])"))); break;
    case 1: QVERIFY(e.insertStep(0, QStringLiteral("move_to([0.41, 0.12, 0.3])"))); break;
    case 2: QVERIFY(e.removeStep(static_cast<int>(e.draft().size()) - 1)); break;
    case 3: QVERIFY(e.moveStep(0, 1)); break;
    case 4: e.undoStack().undo(); break;  // the edit (the approval is no undo step)
  }
  QCOMPARE(e.undoStack().count(), undoSteps + (change == 4 ? 0 : 1));
  QVERIFY(!e.draft().canSend());
  for (std::size_t i = 0; i < e.draft().size(); ++i)
    QVERIFY(e.draft().state(i) == StepState::Stale || e.draft().state(i) == StepState::Pending);
  QVERIFY(!sendAllowed(e.draft()));
}

void PlanDraftTest::a_new_frame_or_a_moved_marker_makes_approvals_stale() {
  for (int which = 0; which < 3; ++which) {
    PlanEditing e;
    e.draft().setVerifier(realVerifier());
    e.loadPlan(offlinePlan(), 1);
    QVERIFY(e.approveAll());
    QVERIFY(e.draft().canSend());
    if (which == 0) e.draft().frameChanged(realVerifier());
    else if (which == 1) e.draft().markersChanged(realVerifier());
    else e.draft().revokeApprovals();
    QVERIFY(!e.draft().canSend());
    QCOMPARE(e.draft().state(0), StepState::Stale);
    QVERIFY(QString::fromStdString(e.draft().sendBlocker()).contains(QStringLiteral("stale")));
    QVERIFY(e.approveAll());  // approving again at the new revision counts
    QVERIFY(e.draft().canSend());
  }
}

void PlanDraftTest::send_needs_every_step_approved_and_a_clean_verification() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  const int n = static_cast<int>(e.draft().size());
  for (int i = 0; i < n; ++i) {
    QVERIFY(!e.draft().canSend());
    QVERIFY(e.approve(i));
  }
  QVERIFY(e.draft().canSend());
  QVERIFY(e.draft().sendBlocker().empty());
}

void PlanDraftTest::a_verifier_finding_blocks_send_even_when_all_is_approved() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  // Parses, but exceeds the gripper's maximum: the verifier must object.
  int grasp = -1;
  for (std::size_t i = 0; i < e.draft().size(); ++i)
    if (e.draft().step(i).actionText.rfind("grasp", 0) == 0) grasp = static_cast<int>(i);
  QVERIFY(grasp >= 0);
  QVERIFY(e.setAction(grasp, QStringLiteral("grasp('mug', force=40)")));
  QVERIFY(!e.draft().verification().clean());
  QVERIFY(!e.draft().findingsFor(static_cast<std::size_t>(grasp)).empty());
  QVERIFY(e.approveAll());
  QVERIFY(!e.draft().canSend());
  QVERIFY(QString::fromStdString(e.draft().sendBlocker()).contains(QStringLiteral("verifier")));
}

void PlanDraftTest::no_verifier_means_no_send() {
  PlanEditing e;
  e.loadPlan(offlinePlan(), 1);
  QVERIFY(e.approveAll());
  QVERIFY(!e.draft().verified());
  QVERIFY(!e.draft().canSend());
}

void PlanDraftTest::rejected_steps_block_send() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  QVERIFY(e.approveAll());
  QVERIFY(e.reject(1));
  QCOMPARE(e.draft().state(1), StepState::Rejected);
  QVERIFY(!e.draft().canSend());
  QVERIFY(e.approve(1));
  QVERIFY(e.draft().canSend());
  QVERIFY(e.rejectAll());
  QVERIFY(!e.draft().canSend());
}

void PlanDraftTest::approve_all_refuses_a_plan_with_an_unparsable_step() {
  plan::Plan p = offlinePlan();
  p.steps.push_back({"9", "", "fly_away()", plan::parseAction("fly_away()")});
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(p, 1);
  QSignalSpy refused(&e, &PlanEditing::editRefused);
  QVERIFY(!e.approveAll());
  QCOMPARE(refused.count(), 1);
  for (std::size_t i = 0; i < e.draft().size(); ++i) QCOMPARE(e.draft().state(i), StepState::Pending);
  QVERIFY(!e.approve(static_cast<int>(e.draft().size()) - 1));
  QCOMPARE(e.undoStack().count(), 0);
}

void PlanDraftTest::approving_is_never_an_undo_step_and_redo_never_reapproves() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  QVERIFY(e.approve(0));
  QCOMPARE(e.undoStack().count(), 0);  // an approval is no undo step ...
  e.undoStack().undo();
  QCOMPARE(e.draft().state(0), StepState::Approved);  // ... so undo does not touch it
  QVERIFY(e.reject(0));
  QCOMPARE(e.undoStack().count(), 0);
  // Edit, approve all, undo the edit, redo it: the approvals are stale (a plan change) and redo
  // never brings them back, though the plan is again the one that was approved.
  QVERIFY(e.setAction(0, QStringLiteral("move_to([0.41, 0.12, 0.16])")));
  QVERIFY(e.approveAll());
  QVERIFY(e.draft().canSend());
  e.undoStack().undo();
  for (std::size_t i = 0; i < e.draft().size(); ++i) QVERIFY(e.draft().state(i) != StepState::Approved);
  e.undoStack().redo();
  QCOMPARE(e.draft().step(0).actionText, std::string("move_to([0.41, 0.12, 0.16])"));
  for (std::size_t i = 0; i < e.draft().size(); ++i) QVERIFY(e.draft().state(i) != StepState::Approved);
  QVERIFY(!e.draft().canSend());
  QVERIFY(!sendAllowed(e.draft()));
  // Every decision is announced (for the archive): the approval, the edit, its undo and redo.
  std::vector<std::pair<std::string, std::string>> decided;
  e.setDecisionListener([&](const std::string& d, const std::string& note, const nlohmann::json&, const nlohmann::json&) {
    decided.emplace_back(d, note);
  });
  QVERIFY(e.approveAll());
  QVERIFY(e.reject(1));
  QVERIFY(e.setAction(0, QStringLiteral("move_to([0.41, 0.12, 0.17])")));
  e.undoStack().undo();
  QCOMPARE(decided.size(), std::size_t(4));
  QCOMPARE(decided[0].first, std::string("approve"));
  QCOMPARE(decided[1].first, std::string("reject"));
  QCOMPARE(decided[2].first, std::string("edit"));
  QCOMPARE(decided[3].first, std::string("edit"));
  QVERIFY(decided[3].second.rfind("undo: ", 0) == 0);
}

void PlanDraftTest::a_sent_plan_needs_approving_again_to_be_sent_again() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  QVERIFY(e.approveAll());
  QVERIFY(e.draft().canSend());
  const auto revision = e.draft().revision();
  e.draft().markSent();
  QCOMPARE(e.draft().revision(), revision);  // the run the approvals went out with goes on ...
  QVERIFY(e.draft().holdBlocker().empty());
  QVERIFY(!e.draft().canSend());  // ... but they never enable Send again
  QCOMPARE(e.draft().state(0), StepState::Used);
  QVERIFY2(QString::fromStdString(e.draft().sendBlocker()).contains(QStringLiteral("already used")),
           e.draft().sendBlocker().c_str());
  e.draft().revokeApprovals();  // Stop: the run must end, and Send stays off
  QVERIFY(!e.draft().holdBlocker().empty());
  QVERIFY(!e.draft().canSend());
  QVERIFY(e.approveAll());  // the operator's new approval
  QVERIFY(e.draft().canSend());
}

void PlanDraftTest::reorder_renumbers_and_findings_follow_positions() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  int grasp = -1;
  for (std::size_t i = 0; i < e.draft().size(); ++i)
    if (e.draft().step(i).actionText.rfind("grasp", 0) == 0) grasp = static_cast<int>(i);
  QVERIFY(grasp > 0);
  const std::string graspText = e.draft().step(static_cast<std::size_t>(grasp)).actionText;
  QVERIFY(e.moveStep(grasp, 0));  // grasp before the gripper ever reached the mug
  QCOMPARE(e.draft().step(0).actionText, graspText);
  const auto json = e.draft().toJson();
  for (std::size_t i = 0; i < json["task_steps"].size(); ++i)
    QCOMPARE(json["task_steps"][i]["step_id"].get<std::string>(), std::to_string(i + 1));
  QVERIFY(!e.draft().verification().clean());
  QVERIFY(!e.draft().findingsFor(0).empty());  // the finding names the grasp's new position
  e.undoStack().undo();
  QVERIFY(e.draft().verification().clean());
}

void PlanDraftTest::refuses_out_of_range_rows_and_oversized_plans() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  const int n = static_cast<int>(e.draft().size());
  QVERIFY(!e.setAction(n, QStringLiteral("release()")));
  QVERIFY(!e.setAction(-1, QStringLiteral("release()")));
  QVERIFY(!e.removeStep(n));
  QVERIFY(!e.moveStep(0, n));
  QVERIFY(!e.approve(-3));
  QVERIFY(!e.insertStep(n + 2, QStringLiteral("release()")));
  while (e.draft().size() < plan::kMaxPlanSteps) QVERIFY(e.insertStep(0, QStringLiteral("release()")));
  QVERIFY(!e.insertStep(0, QStringLiteral("release()")));
  QCOMPARE(e.draft().size(), plan::kMaxPlanSteps);
}

void PlanDraftTest::splits_and_joins_action_cells_data() {
  QTest::addColumn<QString>("text");
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("parameters");
  QTest::newRow("move_to") << "move_to([0.4, 0.1, 0.2])" << "move_to" << "[0.4, 0.1, 0.2]";
  QTest::newRow("grasp") << " grasp('mug', force=4) " << "grasp" << "'mug', force=4";
  QTest::newRow("no arguments") << "release()" << "release" << "";
  QTest::newRow("no parentheses") << "release" << "release" << "";
  QTest::newRow("comment after") << "rotate(90) # turn" << "rotate" << "90";
}

void PlanDraftTest::splits_and_joins_action_cells() {
  QFETCH(QString, text);
  QFETCH(QString, name);
  QFETCH(QString, parameters);
  QCOMPARE(QString::fromStdString(document::actionName(text.toStdString())), name);
  QCOMPARE(QString::fromStdString(document::actionParameters(text.toStdString())), parameters);
  const std::string joined = document::joinAction(name.toStdString(), parameters.toStdString());
  QVERIFY(plan::parseAction(joined).ok());
}

// A thousand random operations: after each, Send is enabled exactly when the rule says so. The
// loop's next plan and Approve all come often enough that both answers of the rule are reached.
void PlanDraftTest::random_edit_sequences_never_enable_send_wrongly() {
  PlanEditing e;
  e.draft().setVerifier(realVerifier());
  e.loadPlan(offlinePlan(), 1);
  std::mt19937 rng(12345);
  const QStringList texts = {QStringLiteral("move_to([0.41, 0.12, 0.15])"), QStringLiteral("grasp('mug')"),
                             QStringLiteral("release()"), QStringLiteral("grasp('mug', force=50)"),
                             QStringLiteral("move_to([3, 3, 3])"), QStringLiteral("nonsense(")};
  int sendable = 0, enabled = 0;  // operations after which Send was allowed; times it became allowed
  bool before = e.draft().canSend();
  for (int i = 0; i < 1000; ++i) {
    const int n = static_cast<int>(e.draft().size());
    const int row = n > 0 ? static_cast<int>(rng() % static_cast<unsigned>(n)) : 0;
    const QString& text = texts[static_cast<int>(rng() % static_cast<unsigned>(texts.size()))];
    switch (rng() % 12) {
      case 0: e.setAction(row, text); break;
      case 1: if (n < 12) e.insertStep(row, text); break;
      case 2: if (n > 2) e.removeStep(row); break;
      case 3: e.moveStep(row, n > 0 ? static_cast<int>(rng() % static_cast<unsigned>(n)) : 0); break;
      case 4: e.approve(row); break;
      case 5: e.approveAll(); break;
      case 6: e.reject(row); break;
      case 7: e.undoStack().undo(); break;
      case 8: e.undoStack().redo(); break;
      case 9:
        if (rng() % 4 == 0) e.draft().markersChanged();
        else if (rng() % 2 == 0) e.draft().markSent();
        break;
      case 10: e.loadPlan(offlinePlan(), i + 2); break;  // the loop's next answer replaces the plan
      case 11: e.approveAll(); break;
    }
    QCOMPARE(e.draft().canSend(), sendAllowed(e.draft()));
    sendable += e.draft().canSend() ? 1 : 0;
    enabled += e.draft().canSend() && !before ? 1 : 0;
    before = e.draft().canSend();
  }
  qInfo("Send was enabled after %d of 1000 random operations, and became enabled %d times", sendable, enabled);
  // Both answers of the rule were reached many times, and Send was enabled again and again after
  // being disabled: a sequence stuck on one side would test nothing.
  QVERIFY2(enabled >= 10, qPrintable(QString::number(enabled)));
  QVERIFY2(sendable >= 50 && sendable <= 950, qPrintable(QString::number(sendable)));
}

GW_TEST_GUILESS_MAIN(PlanDraftTest)

}  // namespace plan_draft_gui_test

#include "plan_draft_gui_test.moc"
