// Re-planning only what changed (issue 25, section 2): after K steps of an approved plan have run
// and the cell has changed, the supervision loop plans the remaining steps on the new scene from
// the state the executed prefix left (where the effector is, what the gripper holds); the whole
// plan is the executed prefix, unchanged, followed by the new steps, and a diff says which of the
// remaining steps stayed, changed, were added or were removed.
//
// The flow, as `groundwork replan` and the workbench run it:
//   ReplanRequest r{task, approvedPlan, &approvedScene, &newScene, K, settings};
//   auto result = loop::replan(r, [&](const ReplanSetup& s) { return <run the loop on s.input()
//                                                               with s.settings>; });
//   result->plan (the whole plan), result->diff.toJson() (diff.json), result->outcome
// The runner builds its collaborators (backends, prompts) from ReplanSetup::settings: the prompt
// states the start state from settings.verifier.prefix and .home (prompts/*.prompt, start_state),
// and the verifier judges the remaining steps from it, so a place step without a grasp is legal
// when the prefix holds the object. GUI-free and file-free: the caller reads and writes files.
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "plan/scene.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gw::loop {

// The state the first K steps of a plan leave, as the verifier's simulation on the approved scene
// computes it.
struct PrefixState {
  std::size_t executed = 0;  // K
  std::string held;          // the held object's name; "" when the gripper holds nothing
  bool gripperClosed = false;
  std::optional<Eigen::Vector3d> effector;  // unknown only when K is 0 and no home is set
  Eigen::Vector3d heldOffset = Eigen::Vector3d::Zero();  // the held object's marker minus the effector
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();

  // {"executed", "held" (null when none), "gripper_closed", "effector" ([x, y, z] or null)}
  nlohmann::json toJson() const;
};

// Fails when K is out of range (0 <= K < the number of steps: at least one step must remain), or
// when a step of the prefix does not parse or would not run on the approved scene (its state
// cannot be known). `verifier` is the verifier's settings the plan was approved with.
Result<PrefixState> prefixState(const nlohmann::json& plan, const plan::Scene& approved, std::size_t k,
                                const plan::VerifierSettings& verifier = {});

// `settings` for judging the steps after the prefix `state` (K = state.executed): home where the
// prefix left the effector, and its held object, offset and tool rotation as the verifier's prefix.
// With `planHoldsPrefix` the plan judged is the whole plan, its first K steps the prefix (skipSteps
// = K: approve/execute --from-step, the workbench's Send after a re-plan); without, the remaining
// steps alone (the re-plan's loop). `settings` as they are when the prefix left no known effector.
plan::VerifierSettings settingsAfterPrefix(const PrefixState& state, plan::VerifierSettings settings,
                                           bool planHoldsPrefix);

struct ReplanRequest {
  std::string task;
  nlohmann::json approvedPlan;  // the plan K of whose steps have run (the VLM format)
  const plan::Scene* approvedScene = nullptr;  // the scene it was approved on
  const plan::Scene* scene = nullptr;          // the newer view of the cell
  std::size_t executed = 0;                    // K
  LoopSettings settings;                       // as the first plan had them
  std::string sceneRef, imageRef;              // for the archive
  std::vector<models::ChatImage> images;       // the new view's annotated image, when there is one
};

// What the loop for the remaining steps runs with.
struct ReplanSetup {
  PrefixState state;
  // The new scene; a held object it lacks is taken from the approved scene. The verifier carries
  // the held object into the gripper (settings.verifier.prefix->heldOffset).
  plan::Scene scene;
  LoopSettings settings;  // the request's, the verifier starting from `state`
  const ReplanRequest* request = nullptr;

  LoopInput input() const;  // points into this setup: keep it alive while the loop runs
};

Result<ReplanSetup> prepareReplan(const ReplanRequest& request);

// The remaining steps of two plans compared: the same action (the same kind, object and
// parameters, positions within `toleranceM`) is unchanged; the old and new remaining steps are
// aligned on the longest run of unchanged ones (so a step added before them leaves them unchanged,
// renumbered), and between those the old and new steps pair up in order as changed, the rest
// added or removed. The first K steps are unchanged. Ids are the new plan's, but removed ones
// (the old plan's).
struct PlanDiff {
  std::vector<std::string> unchanged, changed, removed;
  nlohmann::json added = nlohmann::json::array();  // [{"step_id", "action"}] of the new plan
  // Per changed step, {"step_id", "old_step_id", "old", "new"} (the two action texts).
  nlohmann::json details = nlohmann::json::array();
  // Unchanged steps whose id differs: [{"old_step_id", "step_id"}].
  nlohmann::json renumbered = nlohmann::json::array();

  bool identical() const { return changed.empty() && removed.empty() && added.empty(); }
  // diff.json: {"unchanged": [ids], "changed": [ids], "added": [{step_id, action}], "removed":
  // [ids], "changes": [{step_id, old_step_id, old, new}], "renumbered": [{old_step_id, step_id}]}
  nlohmann::json toJson() const;
};

constexpr double kDiffToleranceM = 0.005;

PlanDiff diffPlans(const nlohmann::json& oldPlan, const nlohmann::json& newPlan, std::size_t k,
                   double toleranceM = kDiffToleranceM);

// The whole plan: the old plan's first K steps exactly as they were, then `remaining`'s steps
// numbered on from the last executed id (step_id K+1, K+2, ... for a plan numbered 1, 2, ...);
// scene_description, issues and flag come from `remaining`. Fails when `remaining` is no plan.
Result<nlohmann::json> splicePlan(const nlohmann::json& oldPlan, std::size_t k, const nlohmann::json& remaining);

struct ReplanResult {
  PrefixState state;
  LoopOutcome outcome;
  nlohmann::json remaining;  // the loop's final plan (the remaining steps alone); null when none
  nlohmann::json plan;       // the whole plan; null when the loop gave no plan
  PlanDiff diff;             // empty when there is no plan
  bool hasPlan() const { return !plan.is_null(); }
};

Result<ReplanResult> finishReplan(const ReplanSetup& setup, LoopOutcome outcome);

// prepareReplan, the caller's loop run, finishReplan. Fails when the request cannot start (see
// prefixState) or the runner fails; a loop that ends in needs_operator still gives its best plan.
using ReplanRunner = std::function<Result<LoopOutcome>(const ReplanSetup&)>;
Result<ReplanResult> replan(const ReplanRequest& request, const ReplanRunner& runLoop);

}  // namespace gw::loop
