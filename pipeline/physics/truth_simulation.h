// A physics simulation (Bullet) of a plan on a synthetic work cell's exact shapes: what would
// happen if the arm ran the plan in the true cell, independent of the verifier and of perception.
// Every box, cylinder and capsule of worldgen::WorkCell is a Bullet shape; the Panda hand of
// plan/gripper.h is moved kinematically along the plan's move_to and rotate steps, sampled at
// most `pathStepM` apart; a grasp holds the object whose true shapes lie in the closing volume
// at the grasp pose, after which the object moves with the hand; any contact of the hand or the
// held object with anything else on the way is a collision, except the contacts a step needs
// (the fingers with the object they close on, on the motion into the grasp; the held object
// with what it rested on, on the motion out of the grasp; the held object with what it touches
// at the release, on the motion into the release; the hand with the object it just let go, on
// the motion away). At a release the object becomes a dynamic rigid body and settles for
// `settleS` seconds while everything else stays where it is. The plan succeeds when every step
// ran, nothing collided, and the goal holds where things came to rest.
// This is a SIMULATION: its verdict is labelled so wherever it appears.
#pragma once

#include "plan/plan.h"
#include "worldgen/cell.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gw::physics {

inline constexpr const char* kSimulationLabel = "SIMULATION: Bullet physics on the generator's exact shapes";

struct TruthSettings {
  double pathStepM = 0.01;        // samples along a motion at most this far apart
  double rotationStepDeg = 5;     // and at most this many degrees of tool rotation apart
  double settleS = 2.0;           // a released object settles this long
  double timeStepS = 1.0 / 480;   // Bullet's fixed step
  double penetrationM = 0.001;    // an overlap deeper than this is a contact (a graze is not)
  double touchM = 0.002;          // within this, a resting object touches its support
  double restSpeedMps = 0.01, restSpinRadps = 0.15;  // at rest after the settle below these
  double goalToleranceM = 0.03;   // "at the destination" and "in the hand's region"
  double densityKgM3 = 600;       // the objects' mass from their volume
  // Optional: "" when the arm reaches `target` with the tool at `toolRotation`, else why not.
  std::function<std::string(const Eigen::Vector3d& target, const Eigen::Matrix3d& toolRotation)> reachable;
};

struct TruthCollision {
  std::string stepId;
  std::string bodyA, bodyB;  // "gripper" or the held object's name; the other body's name
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double depthM = 0;
};

struct TruthGoal {
  std::string description;  // "headphone hangs on the stand's hook"
  bool met = false;
  std::string detail;       // what was found
};

struct TruthVerdict {
  bool success = false;
  std::string reason;  // why not, empty on success
  std::optional<TruthCollision> collision;
  std::vector<TruthGoal> goals;
  std::vector<std::string> events;  // "step 4: grasp closed on headphone", ...
  int stepsRun = 0;
  int samples = 0;  // hand poses checked

  nlohmann::json toJson() const;  // carries "simulation": kSimulationLabel
};

TruthVerdict simulatePlan(const worldgen::WorkCell& cell, const plan::Plan& plan, const TruthSettings& settings = {});

}  // namespace gw::physics
