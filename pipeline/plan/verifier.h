// The deterministic plan verifier: parses every step, runs the symbolic simulation against the
// scene, and reports parameter, logic and constraint findings, executability and task success.
// A language model may advise; what this reports can never be sent to the robot.
#pragma once

#include "core/result.h"
#include "plan/collision.h"
#include "plan/finding.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/simulation.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gw::plan {

// Where a plan that continues an executed prefix starts (a re-plan, loop/replan.h): the gripper
// closed on `held` (a scene object's name; "" = open and empty) and the tool turned by
// `toolRotation`; VerifierSettings::home is where the prefix left the effector.
struct PrefixStart {
  std::size_t executed = 0;  // how many steps the prefix ran (what a prompt states)
  // How many of the plan's first steps are that prefix: 0 when the plan holds only the remaining
  // steps (a re-plan's loop), `executed` when it is the whole plan (approve/execute --from-step).
  // They ran: the verifier passes over them (executable, unjudged) and the state is this one.
  std::size_t skipSteps = 0;
  std::string held;
  // The held object's marker minus the effector, when known: the object starts there (the scene
  // may show it where it was before it was picked up); unknown, it stays where the scene has it.
  std::optional<Eigen::Vector3d> heldOffset;
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();
};

struct VerifierSettings {
  Box safeZone{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};  // base frame, metres
  double maxForceN = 10;
  double fragileForceN = 5;
  double maxSpeed = 1.0;       // m/s
  double maxAngleDeg = 180;    // per rotation component
  double maxApproach = 0.3;    // m
  double obstacleClearance = 0.1;  // m, from the path to any obstacle point
  double collisionDistance = 0.02;  // m: closer than this the path collides
  int minObstaclePoints = 2;        // fewer points closer than the clearance are sensor noise
  double graspReach = 0.05;         // m, from the effector to the object's extent
  double goalTolerance = 0.03;      // m, for goal predicates
  double tableBand = 0.015;  // m: cloud points this close to the table plane belong to the table
  double extentMargin = 0.01;  // m, added to object extents when excluding their points
  double voxel = 0.01;      // m: each scene point is a cube this size for the collision checks
  double sweepStep = 0.01;  // m: motions are checked at poses no farther apart than this
  std::optional<Eigen::Vector3d> home;  // effector position before the first step, when known
  std::optional<PrefixStart> prefix;    // the plan continues an executed prefix (then home is set)
  // The arm's reachability, when an arm model is known (robot/ gives one): "" when the arm reaches
  // `target` with the tool at `toolRotation` (relative to the top-down grasp), else why not. Each
  // move_to target and each rotation in place is checked; a failure is a constraint violation.
  std::function<std::string(const Eigen::Vector3d& target, const Eigen::Matrix3d& toolRotation)>
      reachable;
};

// Reads overrides from JSON: {"safe_zone": {"min": [..], "max": [..]}, "max_force": 10, ...};
// unknown keys are an error so that a typo never silently keeps a default.
Result<VerifierSettings> verifierSettingsFromJson(const nlohmann::json& j);
nlohmann::json toJson(const VerifierSettings& s);

struct StepReport {
  std::string id;
  bool parsed = false;
  bool executable = false;  // parsed and its preconditions held, so the robot would run it
  std::optional<Eigen::Vector3d> effector;  // after the step
  std::string held;                         // the held object's name after the step
  // The nearest obstacle the step's motion passes (hand or held object to a body it may not
  // touch), when the scene has collision geometry and one lies within the clearance.
  std::optional<Proximity> clearance;
  std::string clearancePart, clearanceBody;  // named for the reader: "gripper's palm", "stand"
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();  // after the step (WorldState's)
  double opening = 0.08;  // m between the finger pads after the step
};

struct Verification {
  double executability = 0;  // share of steps that parse and pass their preconditions
  std::vector<Finding> findings;
  bool taskSuccess = false;  // the goal holds after the simulation and every step would run
  GoalReport goal;
  std::vector<StepReport> steps;
  WorldState finalState;

  bool clean() const { return findings.empty(); }
};

// Preconditions (a step failing one would not run): it parses; targets inside the safe zone and
// not in the table; force within the gripper maximum, speed, angles and approach within range;
// grasp with an open gripper near an object; release with a closed gripper; a path that does not
// collide. A step refused only for a parameter still moves the simulated world as intended, so
// that one wrong value is reported once, not again in every later step. A collision stops the
// robot: later steps never run. The fragile-force limit and the obstacle clearance are findings
// but not preconditions.
Verification verifyPlan(const Plan& plan, const Scene& scene, const std::string& task,
                        const VerifierSettings& settings = {});

// {"executability", "findings", "task_success", "goal": {...}, "steps": [...]}
nlohmann::json toJson(const Verification& v);

}  // namespace gw::plan
