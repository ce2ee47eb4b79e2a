// The simulated Panda running approved plans: a pick and place to the end, smooth joint motion
// within the limits, injected faults at their steps, approvals that go stale, stop, and refusal.
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"
#include "robot/approval.h"
#include "robot/sim_arm.h"
#include "support/test_main.h"

#include <QtTest>

#include <memory>

namespace sim_arm_test {

using namespace gw;
using namespace gw::robot;
using Kind = ExecutionEvent::Kind;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.01;
constexpr int kMaxTicks = 20000;  // 200 s simulated: far beyond any plan here

plan::Scene tabletop() {
  return plan::sceneFromJson(nlohmann::json::parse(R"json({"objects": [
      {"name": "cube", "marker_base": [0.5, 0.3, 0.05],
       "extent_base": {"min": [0.475, 0.275, 0.0], "max": [0.525, 0.325, 0.06]}},
      {"name": "tray", "marker_base": [0.3, 0.6, 0.01],
       "extent_base": {"min": [0.2, 0.5, 0.0], "max": [0.4, 0.7, 0.02]}}],
      "table_plane_base": [0, 0, 1, 0]})json"),
                             "", false)
      .value();
}

plan::Plan makePlan(const std::vector<std::string>& actions) {
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < actions.size(); ++i)
    steps.push_back({{"step_id", std::to_string(i + 1)}, {"action", actions[i]}});
  return plan::planFromJson({{"task_steps", steps}}).value();
}

const std::vector<std::string> kPickAndPlace = {
    "move_to([0.5, 0.3, 0.2])",  "move_to('cube')",           "grasp('cube', force=5)",
    "move_to([0.5, 0.3, 0.25], speed=0.2)", "rotate(45)",    "move_to([0.3, 0.6, 0.25])",
    "move_to([0.3, 0.6, 0.08])", "release()",                "move_to([0.3, 0.6, 0.25])"};

std::shared_ptr<const ArmModel> panda() {
  static const auto model = std::make_shared<const ArmModel>(ArmModel::panda());
  return model;
}

// One approved run: the arm, the authority and the approval under which it was started.
struct Run {
  ExecutionAuthority authority;
  Approval approval;
  std::unique_ptr<SimulatedArm> arm;
  plan::Plan plan;
  std::vector<ExecutionEvent> events;
};

std::unique_ptr<Run> startRun(const std::vector<std::string>& actions, SimFaults faults = {}) {
  auto run = std::make_unique<Run>();
  run->plan = makePlan(actions);
  run->approval = makeApproval(run->plan, "scene", "", "tester").value();
  run->authority.grant(run->approval);
  run->arm = std::make_unique<SimulatedArm>(panda(), tabletop(), faults);
  if (!run->arm->start(run->plan, run->approval.id, run->authority)) return nullptr;
  return run;
}

// Advances until the run ends (or `until` says stop early); returns the events it saw.
template <typename Until>
void advanceRun(Run& run, Until until) {
  for (int tick = 0; tick < kMaxTicks && !until(run); ++tick) {
    for (auto& e : run.arm->advance(kDt)) run.events.push_back(e);
    if (!run.arm->running()) break;
  }
}

void advanceToEnd(Run& run) {
  advanceRun(run, [](const Run&) { return false; });
}

const ExecutionEvent* last(const Run& run) {
  return run.events.empty() ? nullptr : &run.events.back();
}

int count(const Run& run, Kind kind) {
  int n = 0;
  for (const auto& e : run.events) n += e.kind == kind ? 1 : 0;
  return n;
}

bool sawStepStart(const Run& run, int step) {
  for (const auto& e : run.events)
    if (e.kind == Kind::StepStarted && e.step == step) return true;
  return false;
}

}  // namespace

class SimArmTest : public QObject {
  Q_OBJECT

 private slots:
  void pick_and_place_runs_to_the_end_with_the_cube_on_the_tray() {
    auto run = startRun(kPickAndPlace);
    QVERIFY(run);
    const ArmModel& model = *panda();
    const Eigen::VectorXd maxStep = 0.5 * model.maxVelocities() * kDt;
    Eigen::VectorXd previous = run->arm->state().joints;
    double worstShare = 0;  // largest joint step over its allowed step, over the run
    bool heldSeen = false;
    for (int tick = 0; tick < kMaxTicks && run->arm->running(); ++tick) {
      for (auto& e : run->arm->advance(kDt)) run->events.push_back(e);
      const ArmState s = run->arm->state();
      QVERIFY(model.withinLimits(s.joints));
      worstShare = std::max(worstShare,
                            ((s.joints - previous).cwiseAbs().array() / maxStep.array()).maxCoeff());
      previous = s.joints;
      if (!s.heldObject.empty()) {
        heldSeen = true;
        QCOMPARE(s.heldObject, std::string("cube"));
        QVERIFY((*s.heldPosition - s.tcp.translation()).norm() < 1e-3);
        QVERIFY(std::fabs(s.gripperOpening - 0.05) < 1e-9 || s.step == 7);  // 7: releasing
      }
    }
    QVERIFY(last(*run));
    QCOMPARE(last(*run)->kind, Kind::Finished);
    QCOMPARE(run->events.front().kind, Kind::Started);
    QCOMPARE(count(*run, Kind::StepStarted), 9);
    QCOMPARE(count(*run, Kind::StepDone), 9);
    QVERIFY(heldSeen);
    QVERIFY2(worstShare <= 1 + 1e-9, qPrintable(QString::number(worstShare)));
    const ArmState s = run->arm->state();
    QVERIFY(s.heldObject.empty());
    QVERIFY(std::fabs(s.gripperOpening - 0.08) < 1e-12);
    const auto& cube = run->arm->world().objects[0];
    QVERIFY2((cube.position - Eigen::Vector3d(0.3, 0.6, 0.08)).norm() < 1e-3,
             qPrintable(QString("cube at %1 %2 %3").arg(cube.position.x()).arg(cube.position.y())
                            .arg(cube.position.z())));
    QVERIFY((s.tcp.translation() - Eigen::Vector3d(0.3, 0.6, 0.25)).norm() < 1e-4);
    // The tool turned 45 degrees about its own z axis and kept pointing down.
    const Eigen::Isometry3d want =
        toolPose({0.3, 0.6, 0.25}, Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ()).matrix());
    QVERIFY(Eigen::AngleAxisd(s.tcp.linear().transpose() * want.linear()).angle() < 1e-3);
    qInfo("pick and place: worst joint step %.3f of the allowed %.0f%% of max speed per tick",
          worstShare, 50.0);
  }

  void the_verifier_with_the_arm_model_passes_the_plan_the_arm_runs() {
    plan::VerifierSettings settings;
    settings.reachable = reachabilityCheck(panda());
    const plan::Verification v =
        plan::verifyPlan(makePlan(kPickAndPlace), tabletop(), "put the cube on the tray", settings);
    for (const auto& f : v.findings) QVERIFY2(f.kind != "unreachable", f.message.c_str());
    QVERIFY(v.taskSuccess);
  }

  void one_long_advance_ends_where_many_short_ones_do() {
    auto ticked = startRun(kPickAndPlace);
    auto once = startRun(kPickAndPlace);
    QVERIFY(ticked && once);
    advanceToEnd(*ticked);
    once->events = once->arm->advance(1000.0);
    QCOMPARE(last(*once)->kind, Kind::Finished);
    QCOMPARE(once->events.size(), ticked->events.size());
    QCOMPARE(once->arm->state().joints, ticked->arm->state().joints);
    QCOMPARE(once->arm->world().objects[0].position, ticked->arm->world().objects[0].position);
  }

  void a_step_speed_slows_the_move() {
    auto fast = startRun({"move_to([0.5, 0.3, 0.2])", "move_to([0.5, 0.3, 0.05])"});
    auto slow = startRun({"move_to([0.5, 0.3, 0.2])", "move_to([0.5, 0.3, 0.05], speed=0.02)"});
    QVERIFY(fast && slow);
    auto ticks = [](Run& run) {
      int n = 0;
      for (; n < kMaxTicks && run.arm->running(); ++n) run.arm->advance(kDt);
      return n;
    };
    const int fastTicks = ticks(*fast), slowTicks = ticks(*slow);
    // 0.15 m at 0.02 m/s peak takes at least 7.5 s more than the bare first move.
    QVERIFY2(slowTicks > fastTicks + 700, qPrintable(QString("%1 vs %2").arg(slowTicks).arg(fastTicks)));
  }

  void each_fault_fails_its_step_data() {
    QTest::addColumn<QString>("faultsJson");
    QTest::addColumn<int>("step");  // 0-based index that fails
    QTest::addColumn<QString>("words");
    QTest::newRow("unreachable") << R"({"unreachable_step": "2"})" << 1 << "cannot reach";
    QTest::newRow("missed grasp") << R"({"missed_grasp_step": 3})" << 2 << "grasp missed";
    QTest::newRow("stall") << R"({"stall_step": "6"})" << 5 << "stalled";
  }

  void each_fault_fails_its_step() {
    QFETCH(QString, faultsJson);
    QFETCH(int, step);
    QFETCH(QString, words);
    const auto faults = simFaultsFromJson(nlohmann::json::parse(faultsJson.toStdString()));
    QVERIFY2(faults.ok(), faults.error().c_str());
    auto run = startRun(kPickAndPlace, *faults);
    QVERIFY(run);
    advanceToEnd(*run);
    QVERIFY(!run->arm->running());
    const ExecutionEvent* end = last(*run);
    QVERIFY(end);
    QCOMPARE(end->kind, Kind::StepFailed);
    QCOMPARE(end->step, step);
    QCOMPARE(end->stepId, std::to_string(step + 1));
    QVERIFY2(end->message.find(words.toStdString()) != std::string::npos, end->message.c_str());
    QVERIFY(!sawStepStart(*run, step + 1));
    QCOMPARE(count(*run, Kind::StepDone), step);
  }

  void a_stalled_motion_holds_half_way_until_the_timeout() {
    SimFaults faults;
    faults.stallStep = "1";
    auto run = startRun({"move_to([0.5, 0.3, 0.2])"}, faults);
    QVERIFY(run);
    const Eigen::VectorXd from = run->arm->state().joints;
    const auto to = panda()->inverse(toolPose({0.5, 0.3, 0.2}, Eigen::Matrix3d::Identity()), from);
    QVERIFY(to.ok());
    int ticks = 0;
    Eigen::VectorXd held;
    for (; ticks < kMaxTicks && run->arm->running(); ++ticks) {
      for (auto& e : run->arm->advance(kDt)) run->events.push_back(e);
      if (run->arm->running()) held = run->arm->state().joints;
    }
    QCOMPARE(last(*run)->kind, Kind::StepFailed);
    QVERIFY((held - (from + *to) / 2).norm() < 1e-9);  // smoothstep(0.5) is one half
    QVERIFY(ticks * kDt >= faults.stallTimeout);
  }

  void real_failures_fail_in_the_ik_and_gripper_words_data() {
    QTest::addColumn<QString>("action");
    QTest::addColumn<QString>("words");
    QTest::newRow("beyond reach") << "move_to([0.9, 0.8, 0.3])" << "beyond the arm's reach";
    QTest::newRow("nothing to grasp") << "grasp()" << "grasp missed: the gripper closed on nothing";
    // The cube named, but 0.40 m from the gripper: out of its reach, it closes on nothing.
    QTest::newRow("named object out of reach") << "grasp('cube', force=5)"
                                               << "grasp missed: the gripper closed on nothing at [0.30, 0.00, 0.30]; "
                                                  "the nearest object, cube, is 0.40 m away";
    QTest::newRow("unknown object") << "move_to('vase')" << "not in the scene";
  }

  void real_failures_fail_in_the_ik_and_gripper_words() {
    QFETCH(QString, action);
    QFETCH(QString, words);
    auto run = startRun({"move_to([0.3, 0.0, 0.3])", action.toStdString()});
    QVERIFY(run);
    advanceToEnd(*run);
    QCOMPARE(last(*run)->kind, Kind::StepFailed);
    QCOMPARE(last(*run)->stepId, std::string("2"));
    QVERIFY2(last(*run)->message.find(words.toStdString()) != std::string::npos,
             last(*run)->message.c_str());
  }

  void fault_json_with_unknown_keys_or_bad_values_is_refused_data() {
    QTest::addColumn<QString>("json");
    QTest::addColumn<QString>("words");
    QTest::newRow("unknown key") << R"({"unreachable": "3"})" << "unknown key 'unreachable'";
    QTest::newRow("list as step") << R"({"stall_step": [4]})" << "must be a step id";
    QTest::newRow("negative timeout") << R"({"stall_timeout": -1})" << "stall_timeout";
    QTest::newRow("not an object") << R"(["stall_step"])" << "expected a JSON object";
  }

  void fault_json_with_unknown_keys_or_bad_values_is_refused() {
    QFETCH(QString, json);
    QFETCH(QString, words);
    const auto f = simFaultsFromJson(nlohmann::json::parse(json.toStdString()));
    QVERIFY(!f.ok());
    QVERIFY2(f.error().find(words.toStdString()) != std::string::npos, f.error().c_str());
  }

  void fault_json_reads_every_key() {
    const auto f = simFaultsFromJson(nlohmann::json::parse(
        R"({"unreachable_step": "3", "missed_grasp_step": 2, "stall_step": "4", "stall_timeout": 0.5})"));
    QVERIFY2(f.ok(), f.error().c_str());
    QCOMPARE(f->unreachableStep, std::string("3"));
    QCOMPARE(f->missedGraspStep, std::string("2"));
    QCOMPARE(f->stallStep, std::string("4"));
    QCOMPARE(f->stallTimeout, 0.5);
  }

  void a_revoked_approval_stops_before_the_next_step() {
    auto run = startRun(kPickAndPlace);
    QVERIFY(run);
    advanceRun(*run, [](const Run& r) { return sawStepStart(r, 1); });
    QVERIFY(sawStepStart(*run, 1));
    run->authority.revoke("the plan was edited");
    advanceToEnd(*run);
    QCOMPARE(last(*run)->kind, Kind::Stopped);
    QCOMPARE(last(*run)->step, 2);
    QVERIFY2(last(*run)->message.find("the plan was edited") != std::string::npos,
             last(*run)->message.c_str());
    QVERIFY(!sawStepStart(*run, 2));
    QCOMPARE(count(*run, Kind::StepDone), 2);  // the step under way when it was revoked ends
    QVERIFY(!run->arm->running());
  }

  void stop_halts_the_motion_where_it_is() {
    auto run = startRun(kPickAndPlace);
    QVERIFY(run);
    int ticks = 0;
    advanceRun(*run, [&ticks](const Run&) { return ++ticks > 20; });
    QVERIFY(run->arm->running());
    const Eigen::VectorXd before = run->arm->state().joints;
    QVERIFY((before - panda()->home()).norm() > 1e-3);  // it is moving
    run->arm->stop();
    const auto events = run->arm->advance(kDt);
    QCOMPARE(events.size(), std::size_t(1));
    QCOMPARE(events[0].kind, Kind::Stopped);
    QVERIFY2(events[0].message.find("stopped by the operator") != std::string::npos,
             events[0].message.c_str());
    QVERIFY(!run->arm->running());
    QVERIFY(run->arm->advance(1.0).empty());
    QCOMPARE(run->arm->state().joints, before);
  }

  void start_refuses_a_plan_that_differs_from_the_approved_one() {
    ExecutionAuthority authority;
    const plan::Plan approved = makePlan(kPickAndPlace);
    const Approval a = makeApproval(approved, "scene", "", "tester").value();
    authority.grant(a);
    std::vector<std::string> edited = kPickAndPlace;
    edited[6] = "move_to([0.3, 0.6, 0.02])";
    SimulatedArm arm(panda(), tabletop());
    const Status st = arm.start(makePlan(edited), a.id, authority);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().find("changed after approval") != std::string::npos, st.error().c_str());
    QVERIFY(!arm.running());
    const auto events = arm.advance(kDt);
    QCOMPARE(events.size(), std::size_t(1));
    QCOMPARE(events[0].kind, Kind::Refused);
    QCOMPARE(arm.state().joints, panda()->home());
    // Under a wrong id the approved plan is refused too; under the right one it starts.
    QVERIFY(!arm.start(approved, "0123456789abcdef0123456789abcdef", authority).ok());
    QVERIFY(arm.start(approved, a.id, authority).ok());
    const auto later = arm.advance(0);
    QVERIFY(later.size() >= 2);
    QCOMPARE(later[0].kind, Kind::Refused);
    QCOMPARE(later[1].kind, Kind::Started);
    QVERIFY(arm.running());
  }
};

GW_TEST_GUILESS_MAIN(SimArmTest)

}  // namespace sim_arm_test

#include "sim_arm_test.moc"
