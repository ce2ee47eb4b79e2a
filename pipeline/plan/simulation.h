// The symbolic simulation under the verifier: gripper open or closed, the held object, the
// end-effector position and every object's position, advanced one action at a time.
#pragma once

#include "plan/action.h"
#include "plan/goal.h"
#include "plan/scene.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace gw::plan {

struct ObjectState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where its marker is now
  std::optional<Box> extent;                           // moved with it
  std::optional<Eigen::Vector3d> graspPoint;  // the effector position when it was last released
  bool moved = false;
};

struct WorldState {
  bool gripperClosed = false;
  int held = -1;  // index into Scene::objects, -1 when nothing is held
  Eigen::Vector3d heldOffset = Eigen::Vector3d::Zero();  // held object's marker minus effector
  std::optional<Eigen::Vector3d> effector;  // unknown until the first move when no home is set
  // The tool's orientation relative to the default top-down grasp (tool z along base -z),
  // composed in the tool frame by every rotate step.
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();
  std::vector<ObjectState> objects;         // one per Scene::objects, same order
  bool halted = false;  // a collision stopped the robot; later steps never run
  std::string haltedBy;

  static WorldState initial(const Scene& scene, const std::optional<Eigen::Vector3d>& home);
  void moveEffector(const Eigen::Vector3d& p);  // carries the held object along
  void grasp(int object);                       // -1: closes on nothing
  void release();
};

struct GoalReport {
  bool known = false;    // the task's goal could be read
  bool reached = false;
  std::string description;       // "headphone hung within 3 cm above stand"
  std::vector<std::string> unmet;  // one line per clause that does not hold
  std::vector<std::string> hints;  // a concrete fix per unmet clause
};

// The rotation a rotate step applies in the tool frame (roll about x, pitch about y, yaw about z,
// applied in that order, or axis-angle).
Eigen::Matrix3d rotationMatrix(const Rotation& r);

GoalReport evaluateGoal(const Goal& goal, const Scene& scene, const WorldState& world,
                        double tolerance);

}  // namespace gw::plan
