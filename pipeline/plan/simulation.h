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

// Where a released (or untouched) object rests, judged on the points (plan/physical.h).
struct Rest {
  bool known = false;      // the object has points, so this was judged
  bool supported = false;  // it would stay where it is: resting within reach of a surface, its
                           // centre over what it touches
  int body = -3;           // what it rests on: an object index, -1 the table, -2 scene points
  double drop = 0;         // m it would fall before touching anything
  bool centred = false;    // its centre lies over its contacts
  bool hung = false;       // it hangs from the top of `body` (a hook), its centre below the contact
  bool throughHook = true; // hung: it comes down on both sides of the hook (the hook passes through it)
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();  // the middle of its contacts
};

struct ObjectState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where its marker is now
  std::optional<Box> extent;                           // moved with it
  std::optional<Eigen::Vector3d> graspPoint;  // the effector position when it was last released
  bool moved = false;
  // Moves the object's scene points to where it is now (identity until it is carried).
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  std::optional<Rest> rest;  // judged at its last release; empty until then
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
  double opening = 0.08;  // m between the finger pads: open, or closed on what is held
  int heldSupport = -3;   // what the held object rested on when it was grasped (Rest::body)

  static WorldState initial(const Scene& scene, const std::optional<Eigen::Vector3d>& home);
  void moveEffector(const Eigen::Vector3d& p);  // carries the held object along
  void rotateTool(const Eigen::Matrix3d& next);  // turns the tool (and what it holds) in place
  // The object motions for the collision checks, one per object.
  std::vector<Eigen::Isometry3d> motions() const;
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
