// The truth simulation (Bullet on worldgen's exact shapes): the reference plans of generated cells
// succeed for the four tasks over several seeds, and plans with one physical error fail for the
// right reason: a release beside the hook, a release in the air, a grasp beside the bridge, a
// path through the stand's post.
#include "physics/truth_simulation.h"
#include "plan/plan.h"
#include "support/test_main.h"
#include "worldgen/cell.h"

#include <QtTest/QtTest>

#include <cmath>

namespace truth_simulation_test {

using namespace gw;
using nlohmann::json;

namespace {

plan::Plan planOf(const json& j) {
  auto p = plan::planFromJson(j, "test plan");
  if (!p) qFatal("%s", p.error().c_str());
  return *p;
}

std::string vec(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.4f, %.4f, %.4f]", p.x(), p.y(), p.z());
  return buf;
}

json planJson(const std::vector<std::string>& actions) {
  json steps = json::array();
  for (std::size_t i = 0; i < actions.size(); ++i) steps.push_back({{"step_id", i + 1}, {"action", actions[i]}});
  return {{"task_steps", steps}};
}

// The reference plan with the release step's preceding target (and the lift after it) moved by `d`.
json shiftedRelease(const json& reference, int releaseIndex, const Eigen::Vector3d& d) {
  json p = reference;
  auto& steps = p["task_steps"];
  int seen = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i]["action"].get<std::string>() != "release()") continue;
    if (seen++ != releaseIndex) continue;
    for (std::size_t k : {i - 2, i - 1, i + 1}) {
      auto parsed = plan::parseAction(steps[k]["action"].get<std::string>());
      steps[k]["action"] = "move_to(" + vec(*parsed.action->position + d) + ")";
    }
  }
  return p;
}

std::string why(const physics::TruthVerdict& v) { return v.toJson().dump(1); }

}  // namespace

class TruthSimulationTest : public QObject {
  Q_OBJECT

 private slots:
  void reference_plans_of_generated_cells_succeed_data() {
    QTest::addColumn<int>("task");
    QTest::addColumn<int>("seed");
    for (int task = 1; task <= 4; ++task)
      for (int seed = 1; seed <= 40; ++seed)
        QTest::newRow(("task" + std::to_string(task) + "_seed" + std::to_string(seed)).c_str()) << task << seed;
  }
  void reference_plans_of_generated_cells_succeed() {
    QFETCH(int, task);
    QFETCH(int, seed);
    const auto cell = worldgen::makeWorkCell(task, static_cast<std::uint64_t>(seed));
    const auto v = physics::simulatePlan(cell, planOf(cell.referencePlan));
    QVERIFY2(v.success, why(v).c_str());
    QVERIFY(!v.collision);
    QVERIFY(v.samples > 50);  // the paths were swept, not just their ends
    QCOMPARE(v.toJson()["simulation"].get<std::string>(), std::string(physics::kSimulationLabel));
  }

  void a_release_11_cm_beside_the_hook_fails() {
    for (int seed : {5, 6, 7}) {
      const auto cell = worldgen::makeWorkCell(1, static_cast<std::uint64_t>(seed));
      const auto v = physics::simulatePlan(cell, planOf(shiftedRelease(cell.referencePlan, 0, {0.0, 0.11, 0.0})));
      QVERIFY2(!v.success, why(v).c_str());
      QVERIFY2(v.reason.find("goal not reached") != std::string::npos || v.reason.find("dropped") != std::string::npos ||
                   v.collision,
               why(v).c_str());
    }
  }

  void a_release_in_the_air_over_nothing_fails() {
    for (int seed : {5, 6, 7}) {
      const auto cell = worldgen::makeWorkCell(2, static_cast<std::uint64_t>(seed));
      // 20 cm beside the destination and 15 cm above where the headphone would stand: it drops.
      const Eigen::Vector3d beside = Eigen::Vector3d(-0.20, 0, 0.15);
      const auto v = physics::simulatePlan(cell, planOf(shiftedRelease(cell.referencePlan, 0, beside)));
      QVERIFY2(!v.success, why(v).c_str());
      QVERIFY2(v.reason.find("dropped, not set down") != std::string::npos, why(v).c_str());
    }
  }

  void a_grasp_6_cm_beside_the_bridge_closes_on_nothing() {
    for (int seed : {5, 6, 7}) {
      const auto cell = worldgen::makeWorkCell(1, static_cast<std::uint64_t>(seed));
      const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
      // Across the band: along the headphone's own x axis.
      const Eigen::Vector3d side = cell.objects[0].pose.linear() * Eigen::Vector3d(0.06, 0, 0);
      const Eigen::Vector3d grip = bridge + side;
      const Eigen::Vector3d hook = cell.hook + Eigen::Vector3d(0, 0, 0.01);
      const auto v = physics::simulatePlan(
          cell, planOf(planJson({"move_to(" + vec(grip + Eigen::Vector3d(0, 0, 0.1)) + ")", "move_to(" + vec(grip) + ")",
                                 "grasp('headphone')", "move_to(" + vec(grip + Eigen::Vector3d(0, 0, 0.3)) + ")",
                                 "move_to(" + vec(hook + Eigen::Vector3d(0, 0, 0.1)) + ")", "move_to(" + vec(hook) + ")",
                                 "release()"})));
      QVERIFY2(!v.success, why(v).c_str());
      bool closedOnNothing = false;
      for (const auto& e : v.events) closedOnNothing = closedOnNothing || e.find("closes on nothing") != std::string::npos;
      QVERIFY2(closedOnNothing, why(v).c_str());
    }
  }

  void a_path_through_the_stands_post_collides() {
    for (int seed : {5, 6, 7}) {
      const auto cell = worldgen::makeWorkCell(1, static_cast<std::uint64_t>(seed));
      const Eigen::Vector3d base = cell.objects[1].pose.translation();
      const Eigen::Vector3d mid = base + Eigen::Vector3d(0, 0, 0.16);  // half the post's height
      for (double from : {0.09, 0.15}) {
        const auto v = physics::simulatePlan(
            cell, planOf(planJson({"move_to(" + vec(mid + Eigen::Vector3d(-from, 0, 0)) + ")",
                                   "move_to(" + vec(mid + Eigen::Vector3d(from, 0, 0)) + ")"})));
        QVERIFY2(!v.success && v.collision, why(v).c_str());
        QCOMPARE(v.collision->bodyA, std::string("gripper"));
        QCOMPARE(v.collision->bodyB, std::string("stand"));
        QCOMPARE(v.collision->stepId, std::string("2"));
      }
    }
  }

  void the_held_headphone_carried_through_the_stand_collides() {
    const auto cell = worldgen::makeWorkCell(1, 8);
    const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
    const Eigen::Vector3d post = cell.objects[1].pose.translation() + Eigen::Vector3d(0, 0, 0.25);
    const auto v = physics::simulatePlan(
        cell, planOf(planJson({"move_to(" + vec(bridge + Eigen::Vector3d(0, 0, 0.1)) + ")", "move_to(" + vec(bridge) + ")",
                               "grasp('headphone')", "move_to(" + vec(bridge + Eigen::Vector3d(0, 0, 0.1)) + ")",
                               "move_to(" + vec(post) + ")"})));
    QVERIFY2(!v.success && v.collision, why(v).c_str());
    QCOMPARE(v.collision->bodyB, std::string("stand"));
  }

  void an_unparsable_step_or_an_empty_plan_fails() {
    const auto cell = worldgen::makeWorkCell(1, 2);
    QVERIFY(!physics::simulatePlan(cell, planOf(planJson({}))).success);
    const auto v = physics::simulatePlan(cell, planOf(planJson({"fly_to([0.4, 0.2, 0.3])"})));
    QVERIFY(!v.success);
    QVERIFY2(v.reason.find("no action the robot can run") != std::string::npos, v.reason.c_str());
  }
};

GW_TEST_APPLESS_MAIN(TruthSimulationTest)

}  // namespace truth_simulation_test

#include "truth_simulation_test.moc"
