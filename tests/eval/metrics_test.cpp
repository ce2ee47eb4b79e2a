// The four metrics on hand-computed cases: ROUGE-L from the longest common subsequence, the
// voxel IoU of a shifted point set, the 0.2 localisation limit, mIoU over objects, the step
// tokens, executability and task success.
#include "eval/metrics.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace metrics_test {

using namespace gw;
using namespace gw::eval;

namespace {

plan::Plan planOf(const std::vector<std::string>& actions) {
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < actions.size(); ++i) steps.push_back({{"step_id", i + 1}, {"action", actions[i]}});
  return plan::planFromJson({{"task_steps", steps}}).value();
}

}  // namespace

class MetricsTest : public QObject {
  Q_OBJECT

 private slots:
  void rouge_l_is_twice_the_lcs_over_both_lengths() {
    // LCS("a b c d", "a c d e f") = "a c d": 2 * 3 / (4 + 5).
    QCOMPARE(lcsLength({"a", "b", "c", "d"}, {"a", "c", "d", "e", "f"}), std::size_t(3));
    QCOMPARE(rougeL({"a", "b", "c", "d"}, {"a", "c", "d", "e", "f"}), 6.0 / 9.0);
    QCOMPARE(rougeL({"a", "b"}, {"a", "b"}), 1.0);
    QCOMPARE(rougeL({"b", "a"}, {"a", "b"}), 0.5);  // LCS 1: 2 * 1 / 4
    QCOMPARE(rougeL({}, {"a"}), 0.0);
    QCOMPARE(rougeL({}, {}), 1.0);
  }

  void a_shifted_point_set_overlaps_by_its_common_voxels() {
    // Two points in neighbouring 1 cm voxels, shifted by one voxel: {0, 1} vs {1, 2}: IoU 1/3.
    const std::vector<Eigen::Vector3d> points = {{0.005, 0.005, 0.005}, {0.015, 0.005, 0.005}};
    QCOMPARE(shiftedIou(points, Eigen::Vector3d(0.01, 0, 0)), 1.0 / 3.0);
    QCOMPARE(shiftedIou(points, Eigen::Vector3d::Zero()), 1.0);
    QCOMPARE(shiftedIou(points, Eigen::Vector3d(0.002, 0, 0)), 1.0);  // still the same voxels
    QCOMPARE(shiftedIou(points, Eigen::Vector3d(0, 0.05, 0)), 0.0);
    QCOMPARE(shiftedIou({}, Eigen::Vector3d::Zero()), 0.0);
  }

  void an_error_of_a_fifth_of_the_object_counts_as_a_miss() {
    // A 10 cm bar of points 1 cm apart: size 0.10 m, the limit is an error of 0.02 m.
    ObjectTruth bar{"bar", {}, Eigen::Vector3d(0.005, 0.005, 0.005)};
    for (int i = 0; i <= 10; ++i) bar.points.emplace_back(0.005 + 0.01 * i, 0.005, 0.005);
    QVERIFY(std::fabs(objectSize(bar.points) - 0.1) < 1e-12);
    QCOMPARE(localisationIou(bar, bar.reference), 1.0);
    // 1 cm along the bar: 10 of 12 voxels shared.
    QCOMPARE(localisationIou(bar, bar.reference + Eigen::Vector3d(0.01, 0, 0)), 10.0 / 12.0);
    QCOMPARE(localisationIou(bar, bar.reference + Eigen::Vector3d(0.0201, 0, 0)), 0.0);
    QCOMPARE(localisationIou(bar, std::nullopt), 0.0);
  }

  void miou_averages_over_the_objects_and_a_missing_one_scores_zero() {
    ObjectTruth a{"headphone", {{0.005, 0.005, 0.005}, {0.105, 0.005, 0.005}}, {0.005, 0.005, 0.005}};
    ObjectTruth b{"stand", {{0.5, 0.5, 0.005}, {0.5, 0.5, 0.305}}, {0.5, 0.5, 0.1}};
    std::map<std::string, Eigen::Vector3d> predicted = {{"Headphones", a.reference}};
    QCOMPARE(meanIou({a, b}, predicted), 0.5);
    predicted["stand"] = b.reference;
    QCOMPARE(meanIou({a, b}, predicted), 1.0);
    QCOMPARE(meanIou({}, predicted), 0.0);
  }

  void each_step_becomes_its_action_and_nearest_named_place() {
    const std::vector<NamedPlace> places = {{"headphone", {0.4, 0.2, 0.15}}, {"above headphone", {0.4, 0.2, 0.25}},
                                            {"hook", {0.5, 0.3, 0.34}}};
    const auto tokens = stepTokens(planOf({"move_to([0.41, 0.2, 0.26])", "move_to([0.4, 0.2, 0.15])", "grasp('headphone')",
                                           "move_to([0.9, 0.9, 0.9])", "move_to([0.5, 0.3, 0.36])", "release()",
                                           "rotate(90)", "liftTo([0.5, 0.3, 0.5])"}),
                                   places);
    const std::vector<std::string> expected = {"move_to:above headphone", "move_to:headphone", "grasp", "move_to:free",
                                               "move_to:hook", "release", "rotate", "invalid:liftTo"};
    QCOMPARE(tokens, expected);
  }

  void of_two_places_within_the_radius_the_nearer_names_the_step() {
    // Both places lie within 5 cm of each target; the nearer one must win whichever comes first
    // in the list: [0.42, 0.2, 0.2] is 0.5 cm from "cup" and 3.5 cm from "cup rim".
    const std::vector<NamedPlace> cupFirst = {{"cup", {0.42, 0.2, 0.195}}, {"cup rim", {0.42, 0.2, 0.235}}};
    const std::vector<NamedPlace> rimFirst = {cupFirst[1], cupFirst[0]};
    const plan::Plan p = planOf({"move_to([0.42, 0.2, 0.2])", "move_to([0.42, 0.2, 0.23])"});
    const std::vector<std::string> expected = {"move_to:cup", "move_to:cup rim"};
    QCOMPARE(stepTokens(p, cupFirst), expected);
    QCOMPARE(stepTokens(p, rimFirst), expected);
    // Exactly on the radius still names the place; just past it, the move is "free".
    const std::vector<NamedPlace> one = {{"cup", {0.42, 0.2, 0.25}}};
    QCOMPARE(stepTokens(planOf({"move_to([0.42, 0.2, 0.2])"}), one, 0.05 + 1e-9),
             std::vector<std::string>{"move_to:cup"});
    QCOMPARE(stepTokens(planOf({"move_to([0.42, 0.2, 0.19])"}), one),
             std::vector<std::string>{"move_to:free"});
  }

  void executability_and_success_follow_the_verifier() {
    plan::Verification v;
    QCOMPARE(executability(v), 0.0);
    QVERIFY(!trialSucceeded(v));
    v.steps.resize(4);
    for (auto& s : v.steps) s.parsed = s.executable = true;
    v.executability = 0.75;
    v.taskSuccess = true;
    QCOMPARE(executability(v), 0.75);
    QVERIFY(trialSucceeded(v));
    v.steps[2].executable = false;
    QVERIFY(!trialSucceeded(v));
    v.steps[2].executable = true;
    v.taskSuccess = false;
    QVERIFY(!trialSucceeded(v));
  }
};

GW_TEST_GUILESS_MAIN(MetricsTest)

}  // namespace metrics_test

#include "metrics_test.moc"
