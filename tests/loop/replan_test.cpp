// Re-planning after K executed steps (loop/replan.h) on the tabletop scene of the verifier cases,
// with the offline planner and the built-in prompt templates: the state the prefix leaves, a moved
// headphone whose re-plan grasps it where it now is (and whose diff names the changed steps), a
// far bystander that changes nothing, a moved stand after the grasp (the remaining steps carry
// and release without a grasp of their own, and the verifier passes them from the held state),
// the whole plan keeping the prefix, the verifier skipping an executed prefix, the start state in
// the prompt, and the errors.
#include "loop/replan.h"
#include "loop/template_prompts.h"
#include "models/offline_planner.h"
#include "plan/plan.h"
#include "support/test_main.h"

#include <QtTest>

namespace replan_test {

using namespace gw;
using namespace gw::loop;
using nlohmann::json;

namespace {

const std::string kTask = "Hang the headphones on the stand";

// The case's scene without its obstacle cloud: the objects keep their points (taken from the
// cloud as it was loaded), which move with them here; the cloud's would stay behind as phantoms.
plan::Scene loadCase() {
  auto s = plan::loadScene(std::string(GW_SOURCE_DIR) + "/tests/plan/cases/clean_hang_headphone/scene.json");
  if (!s) return plan::Scene{};
  s->cloud.reset();
  s->cloudPath.clear();
  s->collisionCache = plan::makeCollisionCache();
  return std::move(s).value();
}

void moveObject(plan::Scene& scene, const std::string& name, const Eigen::Vector3d& by) {
  const int k = scene.find(name);
  QVERIFY(k >= 0);
  auto& o = scene.objects[static_cast<std::size_t>(k)];
  o.marker += by;
  if (o.extent) o.extent = o.extent->shifted(by);
  for (auto& p : o.points) p += by;
  for (auto& c : o.candidates) c.base += by;
  scene.collisionCache = plan::makeCollisionCache();
}

// The loop as `groundwork plan` runs it offline: the offline planner, the built-in templates
// made from the setup's verifier settings.
ReplanRunner offlineLoop() {
  return [](const ReplanSetup& setup) -> Result<LoopOutcome> {
    static models::OfflinePlanner planner;
    auto prompt = templateVlmPrompt("", setup.settings.verifier);
    if (!prompt) return Error{prompt.error()};
    LoopCollaborators with;
    with.vlm = &planner;
    with.vlmPrompt = *prompt;
    const LoopInput input = setup.input();
    return runSupervisionLoop(input, setup.settings, with);
  };
}

json firstPlan(const plan::Scene& scene) {
  auto planned = models::planOffline(
      {{"kind", "vlm"},
       {"task", kTask},
       {"objects", [&] {
          json list = json::array();
          for (const auto& o : scene.objects) {
            json j = {{"name", o.name}, {"label", o.label}, {"fragile", o.fragile},
                      {"position", {o.marker.x(), o.marker.y(), o.marker.z()}}};
            if (o.extent) {
              j["extent_min"] = {o.extent->min.x(), o.extent->min.y(), o.extent->min.z()};
              j["extent_max"] = {o.extent->max.x(), o.extent->max.y(), o.extent->max.z()};
            }
            list.push_back(j);
          }
          return list;
        }()}});
  return planned ? *planned : json();
}

std::vector<std::string> actions(const json& plan) {
  std::vector<std::string> out;
  for (const auto& s : plan["task_steps"]) out.push_back(s["action"].get<std::string>());
  return out;
}

// Why a loop was not accepted: its reason and the last round's findings, for the failure message.
std::string why(const LoopOutcome& o) {
  std::string text = o.reason;
  if (!o.iterations.empty())
    for (const auto& f : o.iterations.back().verification.findings) text += "\n  step " + f.stepId + ": " + f.message;
  return text;
}

int firstGrasp(const plan::Plan& p, std::size_t from = 0) {
  for (std::size_t i = from; i < p.steps.size(); ++i)
    if (p.steps[i].parse.ok() && p.steps[i].parse.action->kind == plan::ActionKind::Grasp) return static_cast<int>(i);
  return -1;
}

}  // namespace

class ReplanTest : public QObject {
  Q_OBJECT

  plan::Scene scene_;
  json plan_;

 private slots:
  void initTestCase() {
    scene_ = loadCase();
    QVERIFY(!scene_.objects.empty());
    plan_ = firstPlan(scene_);
    auto parsed = plan::planFromJson(plan_);
    QVERIFY(parsed);
    QVERIFY(firstGrasp(*parsed) > 0);
    const plan::Verification v = plan::verifyPlan(*parsed, scene_, kTask);
    QVERIFY2(v.clean() && v.taskSuccess, v.findings.empty() ? "" : v.findings.front().message.c_str());
  }

  void the_prefix_state_is_where_the_steps_leave_the_arm() {
    auto parsed = plan::planFromJson(plan_);
    const int grasp = firstGrasp(*parsed);
    auto before = prefixState(plan_, scene_, static_cast<std::size_t>(grasp));
    QVERIFY2(before, before ? "" : before.error().c_str());
    QVERIFY(before->held.empty());
    QVERIFY(!before->gripperClosed);
    QVERIFY(before->effector);
    const auto& target = *parsed->steps[static_cast<std::size_t>(grasp - 1)].parse.action->position;
    QVERIFY((*before->effector - target).norm() < 1e-9);
    auto after = prefixState(plan_, scene_, static_cast<std::size_t>(grasp + 1));
    QVERIFY(after);
    QCOMPARE(after->held, std::string("headphone"));
    QVERIFY(after->gripperClosed);
    QCOMPARE(after->toJson()["held"].get<std::string>(), std::string("headphone"));
  }

  void k_out_of_range_and_a_bad_prefix_are_errors() {
    const std::size_t n = plan_["task_steps"].size();
    auto r = prefixState(plan_, scene_, n);
    QVERIFY(!r);
    QVERIFY2(r.error().find("none is left to re-plan") != std::string::npos, r.error().c_str());
    r = prefixState(plan_, scene_, n + 3);
    QVERIFY(!r);
    QVERIFY2(r.error().find("K must be 0 to " + std::to_string(n - 1)) != std::string::npos, r.error().c_str());
    QVERIFY(!prefixState(json{{"task_steps", json::array()}}, scene_, 0));
    json bad = plan_;
    bad["task_steps"][0]["action"] = "move_to([5.0, 0.2, 0.2])";  // outside the safe zone
    r = prefixState(bad, scene_, 2);
    QVERIFY(!r);
    QVERIFY2(r.error().find("step 1 of the executed prefix") != std::string::npos, r.error().c_str());
    ReplanRequest req;
    req.approvedPlan = plan_;
    QVERIFY(!replan(req, offlineLoop()));  // no scenes
  }

  void a_moved_headphone_is_grasped_where_it_now_is() {
    plan::Scene moved = scene_;
    const Eigen::Vector3d by(0.04, 0.03, 0);
    moveObject(moved, "headphone", by);
    ReplanRequest req;
    req.task = kTask;
    req.approvedPlan = plan_;
    req.approvedScene = &scene_;
    req.scene = &moved;
    req.executed = 1;  // above the headphone where it was
    auto r = replan(req, offlineLoop());
    QVERIFY2(r, r ? "" : r.error().c_str());
    QVERIFY2(r->outcome.accepted(), why(r->outcome).c_str());
    QVERIFY(r->hasPlan());
    // The prefix is unchanged, the rest numbered on from it.
    QCOMPARE(r->plan["task_steps"][0], plan_["task_steps"][0]);
    QCOMPARE(r->plan["task_steps"][1]["step_id"].get<int>(), 2);
    auto whole = plan::planFromJson(r->plan);
    QVERIFY(whole);
    const int grasp = firstGrasp(*whole, 1);
    QVERIFY(grasp > 1);
    const Eigen::Vector3d at = *whole->steps[static_cast<std::size_t>(grasp - 1)].parse.action->position;
    const plan::SceneObject& h = moved.objects[static_cast<std::size_t>(moved.find("headphone"))];
    // The grasp point of a carried-by-the-band object lies over its extent's middle.
    const Eigen::Vector3d middle = (h.extent->min + h.extent->max) / 2;
    QVERIFY2((at.head<2>() - middle.head<2>()).norm() < 0.005, qPrintable(QString::number((at - middle).norm())));
    // The moves to the headphone changed (the first: over to where it now is, then down).
    QVERIFY(!r->diff.changed.empty());
    QCOMPARE(r->diff.changed.front(), std::string("2"));
    QVERIFY(r->diff.removed.empty());
    QCOMPARE(r->diff.unchanged.front(), std::string("1"));
    QCOMPARE(r->diff.unchanged.size() + r->diff.changed.size() + r->diff.added.size(), r->plan["task_steps"].size());
    const json d = r->diff.toJson();
    for (const char* key : {"unchanged", "changed", "added", "removed"}) QVERIFY(d.contains(key));
    // The whole plan, with the verifier passing over the executed step, is clean on the new scene.
    plan::VerifierSettings s;
    s.home = r->state.effector;
    s.prefix = plan::PrefixStart{1, 1, "", std::nullopt, Eigen::Matrix3d::Identity()};
    const plan::Verification v = plan::verifyPlan(*whole, moved, kTask, s);
    QVERIFY2(v.clean() && v.taskSuccess, v.findings.empty() ? "" : v.findings.front().message.c_str());
  }

  void a_far_bystander_leaves_the_plan_unchanged() {
    plan::Scene moved = scene_;
    moveObject(moved, "mug", Eigen::Vector3d(-0.05, 0.04, 0));
    ReplanRequest req{kTask, plan_, &scene_, &moved, 2, {}, "", "", {}};
    auto r = replan(req, offlineLoop());
    QVERIFY2(r && r->outcome.accepted(), r ? why(r->outcome).c_str() : r.error().c_str());
    QVERIFY2(r->diff.identical(), r->diff.toJson().dump().c_str());
    QCOMPARE(actions(r->plan), actions(plan_));
    QCOMPARE(r->diff.unchanged.size(), plan_["task_steps"].size());
  }

  void a_moved_stand_after_the_grasp_is_reached_without_a_new_grasp() {
    auto parsed = plan::planFromJson(plan_);
    const std::size_t k = static_cast<std::size_t>(firstGrasp(*parsed)) + 1;  // the headphone is held
    plan::Scene moved = scene_;
    moveObject(moved, "stand", Eigen::Vector3d(-0.06, -0.05, 0));
    ReplanRequest req{kTask, plan_, &scene_, &moved, k, {}, "", "", {}};
    auto setup = prepareReplan(req);
    QVERIFY(setup);
    QVERIFY(setup->settings.verifier.prefix);
    QCOMPARE(setup->settings.verifier.prefix->held, std::string("headphone"));
    // The prompt states the start state.
    auto prompt = templateVlmPrompt("", setup->settings.verifier);
    QVERIFY(prompt);
    const LoopInput in = setup->input();
    VlmTurn turn;
    turn.input = &in;
    auto request = (*prompt)(turn);
    QVERIFY(request);
    QVERIFY(request->context.contains("start_state"));
    QCOMPARE(request->context["start_state"]["held"].get<std::string>(), std::string("headphone"));
    const QString text = QString::fromStdString(request->user);
    QVERIFY2(text.contains("holds the headphone"), qPrintable(text));

    auto r = replan(req, offlineLoop());
    QVERIFY2(r && r->outcome.accepted(), r ? why(r->outcome).c_str() : r.error().c_str());
    auto remaining = plan::planFromJson(r->remaining);
    QVERIFY(remaining);
    QCOMPARE(firstGrasp(*remaining), -1);  // held already: no grasp in the remaining steps
    // Released over the stand where it now is.
    const plan::SceneObject& st = moved.objects[static_cast<std::size_t>(moved.find("stand"))];
    bool overStand = false;
    for (const auto& s : remaining->steps)
      if (s.parse.ok() && s.parse.action->position && st.extent)
        overStand |= (s.parse.action->position->head<2>() - ((st.extent->min + st.extent->max) / 2).head<2>()).norm() < 0.01;
    QVERIFY(overStand);
    QVERIFY(!r->diff.changed.empty());
    for (std::size_t i = 0; i < k; ++i) QCOMPARE(r->plan["task_steps"][i], plan_["task_steps"][i]);

    // The same remaining steps from an empty gripper: the release holds nothing, the goal fails.
    plan::VerifierSettings empty = setup->settings.verifier;
    empty.prefix->held.clear();
    const plan::Verification v = plan::verifyPlan(*remaining, setup->scene, kTask, empty);
    QVERIFY(!v.clean());
  }

  void splice_and_diff_by_step_id() {
    const json old = {{"task_steps", {{{"step_id", 1}, {"action", "move_to([0.4, 0.2, 0.2])"}},
                                      {{"step_id", 2}, {"action", "move_to([0.4, 0.2, 0.1])"}},
                                      {{"step_id", 3}, {"action", "grasp('mug')"}},
                                      {{"step_id", 4}, {"action", "release()"}}}}};
    const json rest = {{"task_steps", {{{"step_id", 1}, {"action", "move_to([0.402, 0.2, 0.1])"}},
                                       {{"step_id", 2}, {"action", "grasp('mug', force=3)"}}}},
                       {"flag", 1}};
    auto whole = splicePlan(old, 1, rest);
    QVERIFY(whole);
    QCOMPARE((*whole)["task_steps"].size(), std::size_t(3));
    QCOMPARE((*whole)["task_steps"][2]["step_id"].get<int>(), 3);
    QCOMPARE((*whole)["flag"].get<int>(), 1);
    const PlanDiff d = diffPlans(old, *whole, 1);
    QCOMPARE(d.unchanged, (std::vector<std::string>{"1", "2"}));  // 2 mm off is the same move
    QCOMPARE(d.changed, std::vector<std::string>{"3"});
    QCOMPARE(d.removed, std::vector<std::string>{"4"});
    QVERIFY(d.added.empty());
    QCOMPARE(d.details[0]["new"].get<std::string>(), std::string("grasp('mug', force=3)"));
    const PlanDiff strict = diffPlans(old, *whole, 1, 0.001);
    QCOMPARE(strict.changed, (std::vector<std::string>{"2", "3"}));
    // Aligned on the same moves: a step added before them leaves them unchanged, renumbered.
    const PlanDiff longer = diffPlans(rest, old, 0);
    QCOMPARE(longer.added.size(), std::size_t(2));
    QCOMPARE(longer.added[0]["step_id"].get<std::string>(), std::string("1"));
    QCOMPARE(longer.unchanged, std::vector<std::string>{"2"});
    QCOMPARE(longer.renumbered[0]["old_step_id"].get<std::string>(), std::string("1"));
    QCOMPARE(longer.changed, std::vector<std::string>{"3"});
    QCOMPARE(longer.details[0]["old_step_id"].get<std::string>(), std::string("2"));
    QVERIFY(!splicePlan(old, 1, json("no plan")));
    QVERIFY(!splicePlan(old, 9, rest));
  }

  void the_verifier_passes_over_an_executed_prefix() {
    auto parsed = plan::planFromJson(plan_);
    QVERIFY(parsed);
    plan::Plan broken = *parsed;
    broken.steps[0].parse = plan::parseAction("move_to([5.0, 0.2, 0.2])");
    broken.steps[0].actionText = "move_to([5.0, 0.2, 0.2])";
    QVERIFY(!plan::verifyPlan(broken, scene_, kTask).clean());
    auto state = prefixState(plan_, scene_, 1);
    QVERIFY(state);
    plan::VerifierSettings s;
    s.home = state->effector;
    s.prefix = plan::PrefixStart{1, 1, "", std::nullopt, Eigen::Matrix3d::Identity()};
    const plan::Verification v = plan::verifyPlan(broken, scene_, kTask, s);
    QVERIFY2(v.clean(), v.findings.empty() ? "" : v.findings.front().message.c_str());
    QVERIFY(v.steps[0].executable);
    // The settings round-trip with their prefix (what approvals hash).
    auto back = plan::verifierSettingsFromJson(plan::toJson(s));
    QVERIFY2(back, back ? "" : back.error().c_str());
    QVERIFY(back->prefix && back->prefix->skipSteps == 1);
    QCOMPARE(plan::toJson(*back), plan::toJson(s));
    QVERIFY(!plan::toJson(plan::VerifierSettings{}).contains("prefix"));
  }
};

GW_TEST_APPLESS_MAIN(ReplanTest)

}  // namespace replan_test

#include "replan_test.moc"
