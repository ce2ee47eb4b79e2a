// The re-plan's review (widgets/session/replan_review.h) on its own: rows classified from a real
// diff (loop::diffPlans) of a plan whose grasp approach moved, the old actions beside the new,
// removed steps listed, the executed prefix checked, and the confirmation's rules against a real
// PlanDraft (the changed and added steps approved, the prefix as it ran, the confirmation lapsing
// with an edit). Bad input: no plan, no remaining step, a prefix that is not the executed one.
#include "document/plan_draft.h"
#include "loop/replan.h"
#include "plan/plan.h"
#include "session/replan_review.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace replan_review_test {

using namespace gw;
using nlohmann::json;

namespace {

json planOf(const std::vector<std::string>& actions) {
  json steps = json::array();
  for (std::size_t i = 0; i < actions.size(); ++i) steps.push_back({{"step_id", std::to_string(i + 1)}, {"action", actions[i]}});
  return {{"scene_description", "test"}, {"task_steps", steps}};
}

const std::vector<std::string> kOld = {
    "move_to([0.378, 0.361, 0.248])", "move_to([0.378, 0.361, 0.148])", "grasp('headphone')",
    "move_to([0.378, 0.361, 0.248])", "move_to([0.392, 0.081, 0.491])", "release()", "move_to([0.392, 0.081, 0.437])"};
// After step 1 the headphone moved: a new approach above it, down to it (changed), the lift
// from there (changed), a pause added, the last retreat dropped.
const std::vector<std::string> kNew = {
    "move_to([0.378, 0.361, 0.248])", "move_to([0.417, 0.390, 0.248])", "move_to([0.417, 0.390, 0.148])",
    "grasp('headphone')", "move_to([0.417, 0.390, 0.248])", "move_to([0.392, 0.081, 0.491])", "release()"};

document::PlanDraft draftOf(const json& plan) {
  document::PlanDraft d;
  d.setVerifier([](const plan::Plan&) { return plan::Verification{}; });
  auto parsed = plan::planFromJson(plan);
  if (parsed) d.load(*parsed, 0);
  return d;
}

}  // namespace

class ReplanReviewTest : public QObject {
  Q_OBJECT

 private slots:
  void rows_follow_the_diff_with_the_old_actions_beside() {
    const json oldPlan = planOf(kOld), newPlan = planOf(kNew);
    const loop::PlanDiff diff = loop::diffPlans(oldPlan, newPlan, 1);
    ui::MovedObject moved;
    moved.name = "headphone";
    moved.byM = 0.05;
    auto review = ui::ReplanReview::make(oldPlan, newPlan, 1, diff, {moved});
    QVERIFY2(review, review ? "" : review.error().c_str());
    QCOMPARE(review->size(), kNew.size());
    QCOMPARE(review->row(0), ui::ReplanRow::Done);
    QCOMPARE(review->oldAction(0), kOld[0]);
    // Every remaining row is what the diff says, by the new plan's ids.
    for (std::size_t i = 1; i < kNew.size(); ++i) {
      const std::string id = std::to_string(i + 1);
      const bool changed = std::count(diff.changed.begin(), diff.changed.end(), id) > 0;
      const bool unchanged = std::count(diff.unchanged.begin(), diff.unchanged.end(), id) > 0;
      const ui::ReplanRow expected = changed ? ui::ReplanRow::Changed : unchanged ? ui::ReplanRow::Unchanged : ui::ReplanRow::Added;
      QVERIFY2(review->row(i) == expected, qPrintable(QString("row %1: %2").arg(i).arg(ui::replanRowName(review->row(i)))));
      if (expected == ui::ReplanRow::Unchanged) QCOMPARE(review->oldAction(i), kNew[i]);
      if (expected == ui::ReplanRow::Added) QVERIFY(review->oldAction(i).empty());
      if (expected == ui::ReplanRow::Changed) QVERIFY(!review->oldAction(i).empty() && review->oldAction(i) != kNew[i]);
    }
    // The grasp stays (renumbered 3 -> 4), the moves aimed at the old place do not.
    QCOMPARE(review->row(3), ui::ReplanRow::Unchanged);
    QCOMPARE(review->oldStepId(3), std::string("3"));
    QVERIFY(review->needsApproval(1) && review->needsApproval(2));
    QVERIFY(!review->removed().empty());
    QCOMPARE(review->removed().back().second, kOld.back());
    QCOMPARE(review->moved().size(), std::size_t(1));
    const std::string summary = review->summary();
    QVERIFY2(summary.rfind("after step 1: ", 0) == 0 && summary.find("removed") != std::string::npos, summary.c_str());
    const json j = review->toJson();
    QCOMPARE(j["after_step"].get<int>(), 1);
    QCOMPARE(j["moved"][0]["name"].get<std::string>(), std::string("headphone"));
    QVERIFY(j["diff"].contains("changed"));
  }

  void a_step_the_diff_does_not_name_needs_an_approval() {
    const json oldPlan = planOf(kOld), newPlan = planOf(kNew);
    auto review = ui::ReplanReview::make(oldPlan, newPlan, 1, loop::PlanDiff{});
    QVERIFY(review);
    for (std::size_t i = 1; i < review->size(); ++i) QCOMPARE(review->row(i), ui::ReplanRow::Changed);
    QCOMPARE(review->rowsToApprove().size(), kNew.size() - 1);
    QCOMPARE(review->rowsCarriedOver(), std::vector<std::size_t>{0});
  }

  void bad_plans_are_refused_naming_why() {
    const json oldPlan = planOf(kOld);
    auto notPlan = ui::ReplanReview::make(oldPlan, json::object(), 1, {});
    QVERIFY(!notPlan);
    QVERIFY2(QString::fromStdString(notPlan.error()).contains(QStringLiteral("the re-planned plan")), notPlan.error().c_str());
    auto nothingLeft = ui::ReplanReview::make(oldPlan, planOf({kOld[0]}), 1, {});
    QVERIFY(!nothingLeft);
    QVERIFY2(QString::fromStdString(nothingLeft.error()).contains(QStringLiteral("at least one must remain")), nothingLeft.error().c_str());
    std::vector<std::string> edited = kNew;
    edited[0] = "move_to([0.300, 0.300, 0.300])";
    auto prefix = ui::ReplanReview::make(oldPlan, planOf(edited), 1, {});
    QVERIFY(!prefix);
    QVERIFY2(QString::fromStdString(prefix.error()).contains(QStringLiteral("is not the executed step 1")), prefix.error().c_str());
  }

  void confirming_needs_every_changed_and_added_step_approved_and_the_prefix_as_it_ran() {
    const json oldPlan = planOf(kOld), newPlan = planOf(kNew);
    auto made = ui::ReplanReview::make(oldPlan, newPlan, 1, loop::diffPlans(oldPlan, newPlan, 1));
    QVERIFY(made);
    ui::ReplanReview review = *made;
    document::PlanDraft draft = draftOf(newPlan);
    QCOMPARE(draft.size(), review.size());
    for (std::size_t i : review.rowsCarriedOver()) QVERIFY(draft.approve(i));
    std::string why = review.confirmBlocker(draft);
    QVERIFY2(why.find("approve the changed and added steps 2, 3") == 0, why.c_str());
    for (std::size_t i : review.rowsToApprove()) QVERIFY(draft.approve(i));
    why = review.confirmBlocker(draft);
    QVERIFY2(why.empty(), why.c_str());
    QVERIFY(!review.confirmed());
    review.confirm(draft.revision());
    QVERIFY(review.confirmedAt(draft.revision()));
    QVERIFY(review.prefixProblem(draft).empty());
    // An edit of the executed step: the prefix is not the one that ran, the confirmation lapses.
    QVERIFY(draft.setAction(0, "move_to([0.300, 0.300, 0.300])"));
    QVERIFY(!review.confirmedAt(draft.revision()));
    const std::string p = review.prefixProblem(draft);
    QVERIFY2(p.find("executed step 1 was edited") == 0, p.c_str());
    why = review.confirmBlocker(draft);
    QVERIFY2(why.find("refused: executed step 1 was edited") == 0, why.c_str());
    // A draft that is not the review's plan any more.
    QVERIFY(draft.removeStep(6));
    why = review.confirmBlocker(draft);
    QVERIFY2(why.find("the plan has 6 steps, the re-plan under review 7") == 0, why.c_str());
    QVERIFY(!review.sent());
    review.markSent();
    QVERIFY(review.sent());
  }
};

GW_TEST_MAIN(ReplanReviewTest)

}  // namespace replan_review_test

#include "replan_review_test.moc"
