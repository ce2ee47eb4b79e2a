#include "plan/verifier.h"

#include "core/json_geometry.h"
#include "plan/checks.h"
#include "plan/format.h"
#include "plan/gripper.h"
#include "plan/physical.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

namespace gw::plan {

namespace {

// The arm must reach the pose: a constraint, and a precondition (the robot would refuse it).
void checkReach(StepContext& ctx, const Eigen::Vector3d& target, const Eigen::Matrix3d& tool,
                const VerifierSettings& s) {
  if (!s.reachable) return;
  const std::string why = s.reachable(target, tool);
  if (why.empty()) return;
  Finding& f = ctx.report(FindingType::Constraint, "unreachable", 4,
                          "the arm cannot reach the pose of " + ctx.where() + ": " + why,
                          "choose a target closer to the arm's base or another tool orientation",
                          true);
  f.correction = {{"dimension", "position"}, {"target", gw::toJson(target, 4)}};
}

void runAction(StepContext& ctx, const Action& a, const Scene& scene, WorldState& world,
               const VerifierSettings& s) {
  checkParameters(ctx, a, s);
  switch (a.kind) {
    case ActionKind::MoveTo: {
      const auto target = checkMoveTarget(ctx, a, scene, world, s);
      if (target) checkReach(ctx, *target, world.toolRotation, s);
      if (target && ctx.applies) world.moveEffector(*target);
      break;
    }
    case ActionKind::Grasp: simulateGrasp(ctx, a, scene, world, s); break;
    case ActionKind::Release: simulateRelease(ctx, a, scene, world); break;
    case ActionKind::Rotate: {
      if (!a.rotation) break;
      const Eigen::Matrix3d next = world.toolRotation * rotationMatrix(*a.rotation);
      if (world.effector) checkReach(ctx, *world.effector, next, s);
      if (world.effector && !ctx.halts && ctx.executable) sweepMotion(ctx, *world.effector, next, scene, world, s);
      if (ctx.applies) world.rotateTool(next);
      break;
    }
  }
}

// The checks a step gets when an earlier one stops the robot: what the step says alone (its
// parameters, a literal target outside the safe zone, a grip force over the limit for the object
// it names, a call the plan language lacks) does not depend on the world the arm never reaches,
// so it is reported now and the model can fix everything in one answer instead of one halt at
// a time.
void checkAfterHalt(StepContext& ctx, const Scene& scene, const WorldState& world,
                    const VerifierSettings& s) {
  if (!ctx.step.parse.ok()) {
    reportParseError(ctx, world);
    return;
  }
  const Action& a = *ctx.step.parse.action;
  checkParameters(ctx, a, s);
  if (a.kind == ActionKind::MoveTo && a.position) checkSafeZone(ctx, *a.position, s);
  if (a.kind == ActionKind::Grasp) checkForce(ctx, a, scene, a.object.empty() ? -1 : scene.find(a.object), s);
}

void reportAfterHalt(StepContext& ctx, const Plan& plan, std::size_t index,
                     const std::string& haltedBy) {
  const std::size_t rest = plan.steps.size() - index;
  Finding& f = ctx.report(
      FindingType::Logic, "after_irrecoverable", 1,
      (rest == 1 ? std::string("this step comes")
                 : "this step and the " + std::to_string(rest - 1) + " after it come") +
          " after " + haltedBy + ", where the robot stops; they would never run",
      "fix " + haltedBy + " first", true);
  f.correction["dimension"] = "steps";
}

void reportGoal(Verification& v) {
  if (!v.goal.known || v.goal.reached) return;
  Finding f;
  f.type = FindingType::Logic;
  f.kind = "goal_not_reached";
  f.severity = 3;
  std::string unmet, hints;
  for (const auto& u : v.goal.unmet) unmet += (unmet.empty() ? "" : "; ") + u;
  for (const auto& h : v.goal.hints) hints += (hints.empty() ? "" : "; ") + h;
  f.message = "the task's goal (" + v.goal.description + ") is not reached: " + unmet;
  f.suggestion = hints.empty() ? "fix the steps above first" : hints;
  f.correction = {{"dimension", "goal"}, {"unmet", v.goal.unmet}};
  v.findings.push_back(std::move(f));
}

const Action* parsedAction(const Plan& plan, std::size_t i) {
  if (i >= plan.steps.size() || !plan.steps[i].parse.ok()) return nullptr;
  return &*plan.steps[i].parse.action;
}

// The contacts step i may make (MoveIt's allowed collision matrix, one step at a time): the
// move into a grasp lets the fingers touch what they close on; the move after a grasp lets the
// held object touch what it rested on; the move into a release lets it touch what it will rest
// on; the move after a release lets the fingers touch what they let go of.
AllowedContacts allowedFor(const Plan& plan, std::size_t i, const Scene& scene,
                           const WorldState& world, const CollisionWorld& cw, int released) {
  AllowedContacts allowed;
  const Action* a = parsedAction(plan, i);
  if (!a || a->kind != ActionKind::MoveTo) return allowed;
  const Action* before = i > 0 ? parsedAction(plan, i - 1) : nullptr;
  const Action* after = parsedAction(plan, i + 1);
  if (before && before->kind == ActionKind::Grasp && world.held >= 0)
    allowed.held.push_back(world.heldSupport);
  if (before && before->kind == ActionKind::Release) allowed.fingers = released;
  if (!after || !world.effector) return allowed;
  // Where the move ends (a target the verifier cannot resolve allows nothing).
  std::optional<Eigen::Vector3d> target = a->position;
  if (!target && !a->object.empty()) {
    const int k = scene.find(a->object);
    if (k >= 0) target = world.objects[static_cast<std::size_t>(k)].position;
  }
  if (!target) return allowed;
  if (after->kind == ActionKind::Grasp && world.held < 0) {
    int named = after->object.empty() ? -1 : scene.find(after->object);
    if (named < 0) {
      const GraspContact g = graspContact(scene, world, cw, gripper::toolPose(*target, world.toolRotation), -1);
      named = g.object;
    }
    if (named >= 0) allowed.fingers = named;
  }
  if (after->kind == ActionKind::Release && world.held >= 0) {
    WorldState there = world;
    there.moveEffector(*target);
    const Rest rest = restOf(world.held, scene, there, cw);
    if (rest.body != kBodyNone) allowed.held.push_back(rest.body);
  }
  return allowed;
}

// A plan that continues an executed prefix starts where the prefix left the arm: the tool turned,
// the gripper closed on what it holds (which rests on nothing the verifier knows of), the held
// object carried along from where the scene shows it.
void startAfterPrefix(const PrefixStart& prefix, const Scene& scene, WorldState& world, Verification& v) {
  world.toolRotation = prefix.toolRotation;
  if (prefix.held.empty()) return;
  const int k = scene.find(prefix.held);
  if (k < 0 || !world.effector) {
    Finding f;
    f.kind = "held_unknown";
    f.severity = 3;
    f.message = "the executed steps leave the gripper holding the " + prefix.held + ", which the scene " +
                (k < 0 ? std::string("does not have") : std::string("has, but the effector position is unknown"));
    f.suggestion = "perceive the cell again with the held object in view";
    f.correction = {{"dimension", "steps"}};
    v.findings.push_back(std::move(f));
    return;
  }
  if (prefix.heldOffset) {
    ObjectState& o = world.objects[static_cast<std::size_t>(k)];
    const Eigen::Vector3d shift = *world.effector + *prefix.heldOffset - o.position;
    o.position += shift;
    if (o.extent) o.extent = o.extent->shifted(shift);
    o.motion.pretranslate(shift);
    o.moved = shift.norm() > 0;
  }
  world.grasp(k);
  const auto& extent = world.objects[static_cast<std::size_t>(k)].extent;
  world.opening = extent ? std::clamp(std::min(extent->max.x() - extent->min.x(), extent->max.y() - extent->min.y()),
                                      0.0, gripper::kMaxOpening)
                         : 0.0;
  world.heldSupport = kBodyNone;
}

}  // namespace

Verification verifyPlan(const Plan& plan, const Scene& scene, const std::string& task,
                        const VerifierSettings& s) {
  Verification v;
  WorldState world = WorldState::initial(scene, s.home);
  // The collision geometry, when the scene has points: everything the hand can reach (the safe
  // zone and the hand's length around it).
  std::shared_ptr<const CollisionWorld> collision;
  bool anyPoints = scene.cloud != nullptr;
  for (const auto& o : scene.objects) anyPoints |= !o.points.empty();
  if (anyPoints)
    collision = collisionWorldFor(scene, s.safeZone.grown(0.3), s.voxel, s.tableBand);
  if (collision && !world.effector) world.opening = gripper::kMaxOpening;
  if (s.prefix) startAfterPrefix(*s.prefix, scene, world, v);
  std::size_t executable = 0;
  bool reportedHalt = false;
  int released = kBodyNone;  // the object the last release let go of
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& step = plan.steps[i];
    StepContext ctx(step, v.findings);
    ctx.collision = collision.get();
    if (collision) ctx.allowed = allowedFor(plan, i, scene, world, *collision, released);
    const int heldBefore = world.held;
    if (s.prefix && i < s.prefix->skipSteps) {
      // Executed before the state the verifier starts from: reported as run, not judged again.
    } else if (world.halted) {
      ctx.executable = false;
      if (!reportedHalt) reportAfterHalt(ctx, plan, i, world.haltedBy);
      reportedHalt = true;
      checkAfterHalt(ctx, scene, world, s);
      ctx.executable = false;
    } else if (!step.parse.ok()) {
      reportParseError(ctx, world);
    } else {
      runAction(ctx, *step.parse.action, scene, world, s);
      if (ctx.halts) {
        world.halted = true;
        world.haltedBy = "step " + step.id;
      }
    }
    if (heldBefore >= 0 && world.held < 0) released = heldBefore;
    StepReport report;
    report.id = step.id;
    report.parsed = step.parse.ok();
    report.executable = ctx.executable;
    report.effector = world.effector;
    report.toolRotation = world.toolRotation;
    report.opening = world.opening;
    if (ctx.clearance && ctx.clearance->found()) {
      report.clearance = ctx.clearance;
      report.clearancePart = ctx.clearance->part == HandPart::Held && heldBefore >= 0
                                 ? scene.objects[static_cast<std::size_t>(heldBefore)].name
                                 : std::string("gripper's ") + handPartName(ctx.clearance->part);
      report.clearanceBody = bodyName(scene, ctx.clearance->body);
    }
    if (world.held >= 0) report.held = scene.objects[static_cast<std::size_t>(world.held)].name;
    executable += ctx.executable ? 1 : 0;
    v.steps.push_back(std::move(report));
  }
  if (plan.steps.empty()) {
    Finding f;
    f.kind = "empty_plan";
    f.severity = 3;
    f.message = "the plan has no steps";
    f.suggestion = "list the actions in task_steps";
    f.correction = {{"dimension", "steps"}};
    v.findings.push_back(std::move(f));
  }
  v.executability = plan.steps.empty()
                        ? 0.0
                        : static_cast<double>(executable) / static_cast<double>(plan.steps.size());
  if (!task.empty()) {
    v.goal = evaluateGoal(parseGoal(task, scene), scene, world, s.goalTolerance);
    reportGoal(v);
  } else {
    v.goal.description = "no task given";
  }
  v.taskSuccess = v.goal.known && v.goal.reached && executable == plan.steps.size();
  v.finalState = std::move(world);
  return v;
}

nlohmann::json toJson(const Verification& v) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : v.steps)
    steps.push_back({{"step_id", s.id},
                     {"parsed", s.parsed},
                     {"executable", s.executable},
                     {"effector", s.effector ? gw::toJson(*s.effector, 4) : nlohmann::json()},
                     {"held", s.held.empty() ? nlohmann::json() : nlohmann::json(s.held)},
                     {"clearance", s.clearance ? nlohmann::json{{"distance_m", std::round(s.clearance->distance * 1e4) / 1e4},
                                                                {"part", s.clearancePart},
                                                                {"body", s.clearanceBody}}
                                               : nlohmann::json()}});
  return {{"executability", std::round(v.executability * 10000) / 10000},
          {"findings", toJson(v.findings)},
          {"task_success", v.taskSuccess},
          {"goal",
           {{"known", v.goal.known},
            {"reached", v.goal.reached},
            {"description", v.goal.description},
            {"unmet", v.goal.unmet}}},
          {"steps", steps}};
}

namespace {

using Reader = std::function<Status(const nlohmann::json&, VerifierSettings&)>;

Reader number(double VerifierSettings::*field, double lo, double hi) {
  return [=](const nlohmann::json& j, VerifierSettings& s) -> Status {
    if (!j.is_number() || !(j.get<double>() >= lo && j.get<double>() <= hi))
      return makeError("must be a number in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]");
    s.*field = j.get<double>();
    return {};
  };
}

const std::map<std::string, Reader>& readers() {
  static const std::map<std::string, Reader> table = {
      {"max_force", number(&VerifierSettings::maxForceN, 0, 1000)},
      {"fragile_force", number(&VerifierSettings::fragileForceN, 0, 1000)},
      {"max_speed", number(&VerifierSettings::maxSpeed, 0, 100)},
      {"max_angle", number(&VerifierSettings::maxAngleDeg, 0, 360)},
      {"max_approach", number(&VerifierSettings::maxApproach, 0, 10)},
      {"obstacle_clearance", number(&VerifierSettings::obstacleClearance, 0, 10)},
      {"collision_distance", number(&VerifierSettings::collisionDistance, 0, 10)},
      {"grasp_reach", number(&VerifierSettings::graspReach, 0, 10)},
      {"goal_tolerance", number(&VerifierSettings::goalTolerance, 0, 10)},
      {"table_band", number(&VerifierSettings::tableBand, 0, 10)},
      {"extent_margin", number(&VerifierSettings::extentMargin, 0, 10)},
      {"voxel", number(&VerifierSettings::voxel, 0.001, 0.1)},
      {"sweep_step", number(&VerifierSettings::sweepStep, 0.001, 0.1)},
      {"min_obstacle_points",
       [](const nlohmann::json& j, VerifierSettings& s) -> Status {
         if (!j.is_number_integer() || j.get<int>() < 1 || j.get<int>() > 100000)
           return makeError("must be a whole number of at least 1");
         s.minObstaclePoints = j.get<int>();
         return {};
       }},
      {"home",
       [](const nlohmann::json& j, VerifierSettings& s) -> Status {
         if (j.is_null()) return s.home.reset(), Status{};
         auto p = vector3FromJson(j, "home");
         if (!p) return Error{p.error()};
         s.home = *p;
         return {};
       }},
      {"prefix",
       [](const nlohmann::json& j, VerifierSettings& s) -> Status {
         if (j.is_null()) return s.prefix.reset(), Status{};
         if (!j.is_object()) return makeError("must be {\"executed\", \"skip_steps\", \"held\", \"tool_rotation\"}");
         PrefixStart p;
         const nlohmann::json executed = j.value("executed", nlohmann::json(0));
         const nlohmann::json skip = j.value("skip_steps", nlohmann::json(0));
         if (!executed.is_number_integer() || !skip.is_number_integer() || executed.get<long long>() < 0 ||
             skip.get<long long>() < 0 || executed.get<long long>() > static_cast<long long>(kMaxPlanSteps) ||
             skip.get<long long>() > executed.get<long long>())
           return makeError("executed and skip_steps must be whole numbers, skip_steps at most executed");
         p.executed = executed.get<std::size_t>();
         p.skipSteps = skip.get<std::size_t>();
         const nlohmann::json held = j.value("held", nlohmann::json());
         if (!held.is_null() && !held.is_string()) return makeError("held must be an object's name or null");
         if (held.is_string()) p.held = held.get<std::string>();
         const nlohmann::json offset = j.value("held_offset", nlohmann::json());
         if (!offset.is_null()) {
           auto v = vector3FromJson(offset, "prefix.held_offset");
           if (!v) return Error{v.error()};
           p.heldOffset = *v;
         }
         const nlohmann::json r = j.value("tool_rotation", nlohmann::json());
         if (!r.is_null()) {
           if (!r.is_array() || r.size() != 9) return makeError("tool_rotation must be 9 numbers, row by row");
           for (int k = 0; k < 9; ++k) {
             if (!r[static_cast<std::size_t>(k)].is_number()) return makeError("tool_rotation must be 9 numbers, row by row");
             p.toolRotation(k / 3, k % 3) = r[static_cast<std::size_t>(k)].get<double>();
           }
         }
         s.prefix = p;
         return {};
       }},
      {"safe_zone",
       [](const nlohmann::json& j, VerifierSettings& s) -> Status {
         if (!j.is_object()) return makeError("must be {\"min\": [x, y, z], \"max\": [x, y, z]}");
         auto lo = vector3FromJson(j.value("min", nlohmann::json()), "safe_zone.min");
         auto hi = vector3FromJson(j.value("max", nlohmann::json()), "safe_zone.max");
         if (!lo) return Error{lo.error()};
         if (!hi) return Error{hi.error()};
         if (((*hi).array() <= (*lo).array()).any()) return makeError("min must be below max");
         s.safeZone = Box{*lo, *hi};
         return {};
       }},
  };
  return table;
}

}  // namespace

Result<VerifierSettings> verifierSettingsFromJson(const nlohmann::json& j) {
  VerifierSettings s;
  if (j.is_null()) return s;
  if (!j.is_object()) return makeError("verifier settings: expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    const auto it = readers().find(key);
    if (it == readers().end()) return makeError("verifier settings: unknown key '" + key + "'");
    if (auto st = it->second(value, s); !st)
      return makeError("verifier settings: " + key + " " + st.error());
  }
  return s;
}

nlohmann::json toJson(const VerifierSettings& s) {
  nlohmann::json j = {{"safe_zone", {{"min", gw::toJson(s.safeZone.min, 4)}, {"max", gw::toJson(s.safeZone.max, 4)}}},
          {"max_force", s.maxForceN},
          {"fragile_force", s.fragileForceN},
          {"max_speed", s.maxSpeed},
          {"max_angle", s.maxAngleDeg},
          {"max_approach", s.maxApproach},
          {"obstacle_clearance", s.obstacleClearance},
          {"collision_distance", s.collisionDistance},
          {"min_obstacle_points", s.minObstaclePoints},
          {"grasp_reach", s.graspReach},
          {"goal_tolerance", s.goalTolerance},
          {"table_band", s.tableBand},
          {"extent_margin", s.extentMargin},
          {"voxel", s.voxel},
          {"sweep_step", s.sweepStep},
          {"home", s.home ? gw::toJson(*s.home, 4) : nlohmann::json()}};
  if (s.prefix) {  // only then: the settings of a plan from its first step hash as they always did
    nlohmann::json r = nlohmann::json::array();
    for (int k = 0; k < 9; ++k) r.push_back(std::round(s.prefix->toolRotation(k / 3, k % 3) * 1e6) / 1e6);
    j["prefix"] = {{"executed", s.prefix->executed},
                   {"skip_steps", s.prefix->skipSteps},
                   {"held", s.prefix->held.empty() ? nlohmann::json() : nlohmann::json(s.prefix->held)},
                   {"held_offset", s.prefix->heldOffset ? gw::toJson(*s.prefix->heldOffset, 4) : nlohmann::json()},
                   {"tool_rotation", r}};
  }
  return j;
}

}  // namespace gw::plan
