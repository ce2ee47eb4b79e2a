#include "loop/replan.h"

#include "core/json_geometry.h"
#include "plan/plan.h"
#include "plan/verifier.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace gw::loop {

namespace {

using nlohmann::json;

// The list of steps as the plan's JSON holds it (task_steps, or the variant steps).
const char* stepsKey(const json& plan) {
  return plan.is_object() && !plan.contains("task_steps") && plan.contains("steps") ? "steps" : "task_steps";
}

json stepsOf(const json& plan) {
  if (!plan.is_object()) return json::array();
  const json steps = plan.value(stepsKey(plan), json::array());
  return steps.is_array() ? steps : json::array();
}

bool integerId(const std::string& id, long long& value) {
  if (id.empty() || id.size() > 12) return false;
  for (char c : id)
    if (c < '0' || c > '9') return false;
  value = std::stoll(id);
  return true;
}

bool near(const std::optional<double>& a, const std::optional<double>& b, double tolerance) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::fabs(*a - *b) <= tolerance;
}

bool sameRotation(const std::optional<plan::Rotation>& a, const std::optional<plan::Rotation>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  const Eigen::Matrix3d ra = plan::rotationMatrix(*a), rb = plan::rotationMatrix(*b);
  return (ra - rb).cwiseAbs().maxCoeff() < 1e-3;  // about 0.06 degrees
}

// Two steps do the same thing: the same action, positions within the tolerance.
bool sameStep(const plan::PlanStep& a, const plan::PlanStep& b, double toleranceM) {
  if (a.actionText == b.actionText) return true;
  if (!a.parse.ok() || !b.parse.ok()) return false;
  const plan::Action& x = *a.parse.action;
  const plan::Action& y = *b.parse.action;
  if (x.kind != y.kind || plan::normalizedObjectName(x.object) != plan::normalizedObjectName(y.object)) return false;
  if (x.position.has_value() != y.position.has_value()) return false;
  if (x.position && (*x.position - *y.position).norm() > toleranceM) return false;
  return near(x.forceN, y.forceN, 1e-6) && near(x.speed, y.speed, 1e-6) && x.approach == y.approach &&
         near(x.approachDistance, y.approachDistance, toleranceM) && sameRotation(x.rotation, y.rotation);
}

}  // namespace

json PrefixState::toJson() const {
  return {{"executed", executed},
          {"held", held.empty() ? json() : json(held)},
          {"gripper_closed", gripperClosed},
          {"effector", effector ? gw::toJson(*effector, 4) : json()}};
}

Result<PrefixState> prefixState(const json& planJson, const plan::Scene& approved, std::size_t k,
                                const plan::VerifierSettings& verifier) {
  auto parsed = plan::planFromJson(planJson, "the approved plan");
  if (!parsed) return Error{parsed.error()};
  const std::size_t n = parsed->steps.size();
  if (n == 0) return makeError("the approved plan has no steps");
  if (k >= n)
    return makeError("after step " + std::to_string(k) + ": the plan has " + std::to_string(n) + " steps, so " +
                     (k == n ? std::string("none is left to re-plan") : std::string("there is no step ") + std::to_string(k)) +
                     " (K must be 0 to " + std::to_string(n - 1) + ")");
  plan::VerifierSettings s = verifier;
  s.prefix.reset();
  PrefixState state;
  state.executed = k;
  state.effector = s.home;
  if (k == 0) return state;
  // The whole plan, as it was approved (a step's allowed contacts depend on the step after it):
  // each executed step must have run, and each grasp says what it closed on.
  const plan::Verification v = plan::verifyPlan(*parsed, approved, "", s);
  for (std::size_t i = 0; i < k; ++i) {
    const plan::StepReport& step = v.steps[i];
    if (step.executable) continue;
    std::string why;
    for (const auto& f : v.findings)
      if (f.stepId == step.id && f.severity >= 3) {
        why = ": " + f.message;
        break;
      }
    return makeError("step " + step.id + " of the executed prefix would not run on the approved scene" + why +
                     ", so the state it left is unknown");
  }
  // The simulation of the verifier replayed over the first K steps alone (its world state after
  // step K, which the report does not keep): moves carry what is held, grasps close on what the
  // verifier found, rotations turn the tool and the held object.
  plan::WorldState w = plan::WorldState::initial(approved, s.home);
  for (std::size_t i = 0; i < k; ++i) {
    const plan::Action& a = *parsed->steps[i].parse.action;
    switch (a.kind) {
      case plan::ActionKind::MoveTo: {
        std::optional<Eigen::Vector3d> target = a.position;
        if (!target) {
          const int o = approved.find(a.object);
          if (o >= 0) target = w.objects[static_cast<std::size_t>(o)].position;
        }
        if (target) w.moveEffector(*target);
        break;
      }
      case plan::ActionKind::Grasp:
        w.grasp(v.steps[i].held.empty() ? -1 : approved.find(v.steps[i].held));
        break;
      case plan::ActionKind::Release: w.release(); break;
      case plan::ActionKind::Rotate:
        if (a.rotation) w.rotateTool(w.toolRotation * plan::rotationMatrix(*a.rotation));
        break;
    }
  }
  state.gripperClosed = w.gripperClosed;
  state.effector = w.effector;
  state.toolRotation = w.toolRotation;
  if (w.held >= 0) {
    state.held = approved.objects[static_cast<std::size_t>(w.held)].name;
    state.heldOffset = w.heldOffset;
  }
  return state;
}

LoopInput ReplanSetup::input() const {
  LoopInput in;
  in.scene = &scene;
  if (request) {
    in.task = request->task;
    in.sceneRef = request->sceneRef;
    in.images = request->images;
    in.imageRef = request->imageRef;
  }
  return in;
}

Result<ReplanSetup> prepareReplan(const ReplanRequest& r) {
  if (!r.approvedScene || !r.scene) return makeError("a re-plan needs the approved scene and the new one");
  auto state = prefixState(r.approvedPlan, *r.approvedScene, r.executed, r.settings.verifier);
  if (!state) return Error{state.error()};
  ReplanSetup setup;
  setup.state = *state;
  setup.scene = *r.scene;
  setup.settings = r.settings;
  setup.request = &r;
  if (!state->effector) return setup;  // nothing ran and no home: a plan from the start
  // The held object stays where the new view shows it (or, missing there, where the approved scene
  // had it): the verifier carries it into the gripper (PrefixStart::heldOffset) with its points,
  // so that the cloud around where it lay stays its own and no phantom obstacle appears.
  if (!state->held.empty() && setup.scene.find(state->held) < 0) {
    const int was = r.approvedScene->find(state->held);
    if (was < 0) return makeError("the held " + state->held + " is not in the approved scene");
    setup.scene.objects.push_back(r.approvedScene->objects[static_cast<std::size_t>(was)]);
    setup.scene.collisionCache = plan::makeCollisionCache();
  }
  setup.settings.verifier = settingsAfterPrefix(*state, setup.settings.verifier, false);
  return setup;
}

plan::VerifierSettings settingsAfterPrefix(const PrefixState& state, plan::VerifierSettings settings,
                                           bool planHoldsPrefix) {
  if (!state.effector) return settings;
  settings.home = *state.effector;
  plan::PrefixStart start;
  start.executed = state.executed;
  start.skipSteps = planHoldsPrefix ? state.executed : 0;
  start.held = state.held;
  if (!state.held.empty()) start.heldOffset = state.heldOffset;
  start.toolRotation = state.toolRotation;
  settings.prefix = start;
  return settings;
}

json PlanDiff::toJson() const {
  return {{"unchanged", unchanged}, {"changed", changed},   {"added", added},
          {"removed", removed},     {"changes", details},   {"renumbered", renumbered}};
}

PlanDiff diffPlans(const json& oldJson, const json& newJson, std::size_t k, double toleranceM) {
  PlanDiff d;
  auto oldPlan = plan::planFromJson(oldJson, "the old plan");
  auto newPlan = plan::planFromJson(newJson, "the new plan");
  const std::vector<plan::PlanStep> none;
  const auto& olds = oldPlan ? oldPlan->steps : none;
  const auto& news = newPlan ? newPlan->steps : none;
  for (std::size_t i = 0; i < std::min(k, news.size()); ++i) d.unchanged.push_back(news[i].id);
  // The remaining steps aligned: the longest common subsequence of the same actions stays
  // (renumbered when a step before it was added or removed); between two such anchors, the
  // old and new steps pair up in order as changed, and what is left over is added or removed.
  const std::size_t a0 = std::min(k, olds.size()), b0 = std::min(k, news.size());
  const std::size_t na = olds.size() - a0, nb = news.size() - b0;
  std::vector<std::vector<std::size_t>> lcs(na + 1, std::vector<std::size_t>(nb + 1, 0));
  for (std::size_t i = na; i-- > 0;)
    for (std::size_t j = nb; j-- > 0;)
      lcs[i][j] = sameStep(olds[a0 + i], news[b0 + j], toleranceM) ? lcs[i + 1][j + 1] + 1
                                                                   : std::max(lcs[i + 1][j], lcs[i][j + 1]);
  std::vector<std::size_t> pendingOld, pendingNew;
  auto flush = [&] {
    const std::size_t paired = std::min(pendingOld.size(), pendingNew.size());
    for (std::size_t p = 0; p < paired; ++p) {
      const plan::PlanStep& o = olds[pendingOld[p]];
      const plan::PlanStep& n = news[pendingNew[p]];
      d.changed.push_back(n.id);
      d.details.push_back({{"step_id", n.id}, {"old_step_id", o.id}, {"old", o.actionText}, {"new", n.actionText}});
    }
    for (std::size_t p = paired; p < pendingNew.size(); ++p)
      d.added.push_back({{"step_id", news[pendingNew[p]].id}, {"action", news[pendingNew[p]].actionText}});
    for (std::size_t p = paired; p < pendingOld.size(); ++p) d.removed.push_back(olds[pendingOld[p]].id);
    pendingOld.clear();
    pendingNew.clear();
  };
  std::size_t i = 0, j = 0;
  while (i < na || j < nb) {
    if (i < na && j < nb && sameStep(olds[a0 + i], news[b0 + j], toleranceM) && lcs[i][j] == lcs[i + 1][j + 1] + 1) {
      flush();
      d.unchanged.push_back(news[b0 + j].id);
      if (olds[a0 + i].id != news[b0 + j].id)
        d.renumbered.push_back({{"old_step_id", olds[a0 + i].id}, {"step_id", news[b0 + j].id}});
      ++i, ++j;
    } else if (j < nb && (i == na || lcs[i][j + 1] >= lcs[i + 1][j])) {
      pendingNew.push_back(b0 + j++);
    } else {
      pendingOld.push_back(a0 + i++);
    }
  }
  flush();
  return d;
}

Result<json> splicePlan(const json& oldPlan, std::size_t k, const json& remaining) {
  auto old = plan::planFromJson(oldPlan, "the approved plan");
  if (!old) return Error{old.error()};
  if (k > old->steps.size())
    return makeError("the approved plan has " + std::to_string(old->steps.size()) + " steps, fewer than " +
                     std::to_string(k));
  auto next = plan::planFromJson(remaining, "the re-planned steps");
  if (!next) return Error{next.error()};
  // Numbered on from the last executed id when the prefix is numbered 1, 2, ...; else by position.
  long long first = static_cast<long long>(k) + 1;
  long long last = 0;
  bool numbered = true;
  for (std::size_t i = 0; i < k; ++i) numbered = numbered && integerId(old->steps[i].id, last);
  if (numbered && k > 0) first = last + 1;
  const json oldSteps = stepsOf(oldPlan);
  json steps = json::array();
  for (std::size_t i = 0; i < k && i < oldSteps.size(); ++i) steps.push_back(oldSteps[i]);
  // Ids written as the prefix writes them: text ("4") or numbers (4).
  const bool asText = k > 0 && k <= oldSteps.size() && oldSteps[k - 1].is_object() &&
                      oldSteps[k - 1].value("step_id", json()).is_string();
  for (std::size_t i = 0; i < next->steps.size(); ++i) {
    const long long id = first + static_cast<long long>(i);
    json step = {{"step_id", asText ? json(std::to_string(id)) : json(id)}, {"action", next->steps[i].actionText}};
    if (!next->steps[i].description.empty()) step["description"] = next->steps[i].description;
    steps.push_back(std::move(step));
  }
  json whole = remaining.is_object() ? remaining : json::object();
  whole.erase("steps");
  whole["task_steps"] = std::move(steps);
  return whole;
}

Result<ReplanResult> finishReplan(const ReplanSetup& setup, LoopOutcome outcome) {
  if (!setup.request) return makeError("the re-plan's setup has no request");
  ReplanResult r;
  r.state = setup.state;
  r.remaining = outcome.finalPlan;
  r.outcome = std::move(outcome);
  if (r.remaining.is_null()) return r;
  auto whole = splicePlan(setup.request->approvedPlan, setup.state.executed, r.remaining);
  if (!whole) return Error{whole.error()};
  r.plan = std::move(whole).value();
  r.diff = diffPlans(setup.request->approvedPlan, r.plan, setup.state.executed);
  return r;
}

Result<ReplanResult> replan(const ReplanRequest& request, const ReplanRunner& runLoop) {
  if (!runLoop) return makeError("a re-plan needs a loop to run");
  auto setup = prepareReplan(request);
  if (!setup) return Error{setup.error()};
  auto outcome = runLoop(*setup);
  if (!outcome) return Error{outcome.error()};
  return finishReplan(*setup, std::move(outcome).value());
}

}  // namespace gw::loop
