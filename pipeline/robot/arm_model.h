// The arm's kinematic model on Orocos KDL: forward kinematics to the tool centre point, the link
// frames for drawing, joint limits, and position IK with restarts that says in words why it fails.
#pragma once

#include "core/result.h"
#include "plan/verifier.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace KDL {
class Chain;
}

namespace gw::robot {

// Frames (right-handed, metres, radians; every pose is given in the base frame):
//   base    the arm's mounting frame: origin where link 0 stands on the table, z up. For the
//           Panda this is panda_link0; x points away from the cable connector (the arm's front).
//   link i  the frame of joint i after it turned, by Craig's modified DH convention:
//           T(i-1, i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i); joint i turns
//           about its own z axis.
//   flange  panda_link8: link 7 moved 0.107 m along its z axis (the mounting face of the hand).
//   hand    panda_hand: the flange turned -45 deg about z (the Franka hand is mounted that way).
//   tcp     panda_hand_tcp: the hand moved 0.1034 m along z, the centre between the fingertips.
//           Its z axis points out of the gripper, its y axis runs between the fingers.
// forward() and inverse() are about the tcp; linkFrames() lists base, link 1..7, flange, hand, tcp.

// Where a TCP target may be before IK is tried: the table the arm stands on and its base column.
struct Workspace {
  std::optional<double> floorZ = 0.0;  // targets below this are under the mounting surface
  double columnRadius = 0;             // a keep-out cylinder about the base z axis ...
  double columnTop = 0;                // ... from the floor up to this height; 0 radius: none
};

class ArmModel {
 public:
  // The Franka Emika Panda with its hand, from Franka's published DH parameters and limits.
  static ArmModel panda();
  // The chain from `baseLink` to `tipLink` (the TCP) of a URDF file, with the URDF's joint limits
  // (continuous joints get infinite limits). Home is the zero pose clamped into the limits.
  static Result<ArmModel> fromUrdf(const std::string& path, const std::string& baseLink,
                                   const std::string& tipLink);

  const std::string& name() const { return name_; }
  int joints() const { return static_cast<int>(lower_.size()); }
  const std::vector<std::string>& jointNames() const { return jointNames_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const Eigen::VectorXd& maxVelocities() const { return maxVelocity_; }  // rad/s (m/s prismatic)
  const Eigen::VectorXd& home() const { return home_; }
  Status setHome(const Eigen::VectorXd& q);  // refuses a pose of the wrong size or off limits
  const Workspace& workspace() const { return workspace_; }
  void setWorkspace(const Workspace& w) { workspace_ = w; }

  // The TCP pose at joint values `q`; `q` must have joints() values (asserted).
  Eigen::Isometry3d forward(const Eigen::VectorXd& q) const;
  // The base frame, then the tip frame of every segment up to the TCP, at `q`; empty when `q`
  // has the wrong size.
  std::vector<Eigen::Isometry3d> linkFrames(const Eigen::VectorXd& q) const;
  const std::vector<std::string>& linkNames() const { return linkNames_; }  // one per frame
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

  // Joint values within the limits that put the TCP at `target` (checked by forward kinematics to
  // 1e-4 m and 1e-3 rad). Starts from `seed` (home when it has the wrong size), then home, then
  // deterministic pseudo-random poses, so the same question always gets the same answer.
  Result<Eigen::VectorXd> inverse(const Eigen::Isometry3d& target,
                                  const Eigen::VectorXd& seed) const;

  // The point IK distances are measured from (the second joint's origin) and the farthest the
  // TCP gets from it within the limits, found by sampling and hill climbing at construction.
  const Eigen::Vector3d& shoulder() const { return shoulder_; }
  double reach() const { return reach_; }

 private:
  ArmModel() = default;
  void finish();  // computes the link names, shoulder and reach once the chain and limits are set
  std::string workspaceRefusal(const Eigen::Vector3d& p) const;
  std::optional<Eigen::VectorXd> solveFrom(const Eigen::VectorXd& start,
                                           const Eigen::Isometry3d& target) const;
  bool fitLimits(Eigen::VectorXd& q) const;  // wraps revolute joints by 2 pi into the limits

  std::string name_;
  std::shared_ptr<const KDL::Chain> chain_;
  std::vector<std::string> jointNames_, linkNames_;
  std::vector<bool> revolute_;
  Eigen::VectorXd lower_, upper_, maxVelocity_, home_;
  Workspace workspace_;
  Eigen::Vector3d shoulder_ = Eigen::Vector3d::Zero();
  double reach_ = 0;
};

// Verification tolerances of inverse(): what "the arm reaches the pose" means.
constexpr double kIkPositionTolerance = 1e-4;     // m
constexpr double kIkOrientationTolerance = 1e-3;  // rad

// The tool pose for a TCP position: the default top-down grasp (tool z along base -z, tool x
// along base x) composed in the tool frame with `toolRotation` (plan::WorldState::toolRotation).
Eigen::Isometry3d toolPose(const Eigen::Vector3d& p, const Eigen::Matrix3d& toolRotation);

// The verifier's reachability hook for `model`: "" when IK finds a pose for the TCP at `target`
// with the tool at `toolRotation`, else the IK's reason. Each solution seeds the next question
// (plans move in small steps); the returned function is safe to call from several threads.
using ReachabilityCheck = decltype(plan::VerifierSettings::reachable);
ReachabilityCheck reachabilityCheck(std::shared_ptr<const ArmModel> model);

}  // namespace gw::robot
