// The "executed_prefix" block of a re-plan's plan.json (what `groundwork replan` writes into
// DIR2/plan.json, and `approve --from-step` / `execute --from-step` read back): how many steps ran,
// the state they left (effector, held object and its offset in the hand, the tool's rotation) and
// the SHA-256 of those steps' ids and action texts. The file is outside input: the reader checks
// every field's type and range and names the file and the field in each error; the writer and the
// reader round-trip.
#pragma once

#include "core/result.h"
#include "loop/replan.h"
#include "plan/plan.h"
#include "plan/verifier.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>

namespace gw::loop {

// No effector or held offset of a real cell lies this far (metres) from the base.
constexpr double kMaxPrefixCoordinateM = 100;

struct ExecutedPrefix {
  std::size_t executed = 0;                  // K: the plan's first K steps ran
  std::string held;                          // "" when the gripper holds nothing
  bool gripperClosed = false;
  std::optional<Eigen::Vector3d> effector;   // null only when K is 0 and no home was set
  Eigen::Vector3d heldOffset = Eigen::Vector3d::Zero();  // when `held` is not ""
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();
  std::string stepsSha256;                   // prefixStepsSha256 of the first K steps

  PrefixState state() const;  // the same state without the hash
};

// The plan of a plan file (`approve`, `execute`, `replan` read them): the file itself when it has
// "task_steps" or is no object, else its "parsed" or "final_plan" object (session.json of
// `groundwork plan`); errors name `what` and the key.
Result<plan::Plan> planOfPlanFile(const nlohmann::json& file, const std::string& what);

// SHA-256 (lowercase hex) of the compact JSON [[id, action text], ...] of the plan's first `k`
// steps as written (fewer when the plan has fewer).
std::string prefixStepsSha256(const plan::Plan& plan, std::size_t k);

// {"executed", "held", "gripper_closed", "effector", "held_offset", "tool_rotation",
//  "steps_sha256"}: `state` and the hash of `approvedPlan`'s first state.executed steps ("" when
// the approved plan does not parse).
nlohmann::json executedPrefixToJson(const PrefixState& state, const nlohmann::json& approvedPlan);

// The block of a parsed plan file `file` (named `what` in errors): nullopt when the file has none
// (no "executed_prefix", or null). Refused: a block that is not an object; "executed" that is not a
// whole number 0..kMaxPlanSteps; "steps_sha256" that is not 64 hex digits; an "effector" that is
// not [x, y, z] of finite numbers within kMaxPrefixCoordinateM (null only with "executed" 0); "held" neither null nor a name
// (1..200 bytes) with its "held_offset" [x, y, z] (as the effector); "gripper_closed" not a boolean; a
// "tool_rotation" (null: none) that is not 9 finite numbers forming a rotation.
Result<std::optional<ExecutedPrefix>> executedPrefixFromJson(const nlohmann::json& file, const std::string& what);

// `settings` with the state the prefix left for a run from step n (1-based) of `plan`: home (the
// effector), prefix (held object, offset, tool, skipSteps = n-1). Refused when n is not
// prefix.executed + 1 or the plan's first steps are not the ones the prefix recorded (edited
// after the re-plan); `what` names the file. A prefix of nothing with no effector leaves
// `settings` as they are.
Result<plan::VerifierSettings> settingsFromExecutedPrefix(const ExecutedPrefix& prefix, const plan::Plan& plan,
                                                          long long n, plan::VerifierSettings settings,
                                                          const std::string& what);

}  // namespace gw::loop
