// The verifier's checks, split by what they need: the step alone (parameters), the world state
// (logic, via the simulation) or the scene geometry (constraints). Internal to the plan stage.
#pragma once

#include "plan/collision.h"
#include "plan/verifier.h"

#include <string>
#include <vector>

namespace gw::plan {

// What the checks of one step report into.
struct StepContext {
  const PlanStep& step;
  std::vector<Finding>& findings;
  bool executable = true;  // false once a precondition fails
  // Whether the simulation applies the step's intended effect. A step refused for a parameter
  // (a force or position out of range) still moves the simulated world as the plan meant, so
  // that its consequences are not reported again downstream; a logic or constraint failure
  // (nothing to grasp, a collision) leaves the world as it was.
  bool applies = true;
  bool halts = false;  // a collision: later steps never run
  // The scene's collision geometry (null when it has no points) and the contacts this step may
  // make; the nearest obstacle its motion passes, once swept.
  const CollisionWorld* collision = nullptr;
  AllowedContacts allowed;
  std::optional<Proximity> clearance;

  StepContext(const PlanStep& s, std::vector<Finding>& f) : step(s), findings(f) {}
  // Adds a finding for this step; `blocks` marks a failed precondition (see `applies`).
  Finding& report(FindingType type, const std::string& kind, int severity,
                  const std::string& message, const std::string& suggestion, bool blocks);
  std::string where() const { return "step " + step.id; }
};

void reportParseError(StepContext& ctx, const WorldState& world);
void checkParameters(StepContext& ctx, const Action& action, const VerifierSettings& settings);
// Resolves the target (position or object), checks the safe zone, then the constraints.
std::optional<Eigen::Vector3d> checkMoveTarget(StepContext& ctx, const Action& action,
                                               const Scene& scene, const WorldState& world,
                                               const VerifierSettings& settings);
// A literal target outside the settings' safe zone (a parameter error).
void checkSafeZone(StepContext& ctx, const Eigen::Vector3d& target, const VerifierSettings& settings);
// The grip force of a grasp against the gripper maximum and, when `object` (an index into the
// scene, -1 none) is fragile, the fragile-object limit.
void checkForce(StepContext& ctx, const Action& action, const Scene& scene, int object,
                const VerifierSettings& settings);
void checkConstraints(StepContext& ctx, const Eigen::Vector3d& target, const Scene& scene,
                      const WorldState& world, const VerifierSettings& settings);
// Sweeps the hand and what it holds from the world's pose to `target` with the tool turning
// from the world's orientation to `tool`, against the collision geometry (FCL), sampled at most
// settings.sweepStep apart; a contact the step is not allowed is a collision that halts.
void sweepMotion(StepContext& ctx, const Eigen::Vector3d& target, const Eigen::Matrix3d& tool,
                 const Scene& scene, const WorldState& world, const VerifierSettings& settings);
void simulateGrasp(StepContext& ctx, const Action& action, const Scene& scene, WorldState& world,
                   const VerifierSettings& settings);
void simulateRelease(StepContext& ctx, const Action& action, const Scene& scene,
                     WorldState& world);

}  // namespace gw::plan
