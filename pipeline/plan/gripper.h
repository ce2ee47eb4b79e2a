// The Franka Panda hand as collision geometry: the palm and the two finger pads as boxes in the
// tool (TCP) frame, the volume between the pads where a grasped object must be, and the tool
// pose of a TCP position. One model for the verifier's collision checks (plan/collision.h) and
// the evaluation's physics simulation of the true cell (eval/), so both judge the same hand.
//
// The tool frame is the one resources/robots/panda.urdf calls panda_hand_tcp: origin at the
// centre between the fingertips, z along the approach (base -z for the default top-down grasp),
// the fingers closing along y. Sizes follow the URDF's hand box (0.04 x 0.2 x 0.06, its centre
// 0.0734 m behind the TCP) and Franka's published finger sizes (8 cm maximum opening, pads about
// 2 cm wide and 1 cm thick, fingers 4.5 cm long from the palm).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace gw::plan::gripper {

struct ToolBox {
  Eigen::Vector3d centre;  // tool frame
  Eigen::Vector3d half;    // half sizes along the tool axes
};

inline constexpr double kMaxOpening = 0.08;      // m between the pads' inner faces, fully open
inline constexpr double kPadWidth = 0.02;        // m, along tool x
inline constexpr double kPadThickness = 0.01;    // m, along tool y
inline constexpr double kFingerLength = 0.045;   // m, along tool z, from the palm's face
inline constexpr double kTcpToPalmFace = 0.0434; // m, the palm's face is this far behind the TCP
inline constexpr double kPalmDepth = 0.06, kPalmWidth = 0.2, kPalmThickness = 0.04;

// The palm, behind the fingers.
inline ToolBox palm() {
  return {Eigen::Vector3d(0, 0, -kTcpToPalmFace - kPalmDepth / 2),
          Eigen::Vector3d(kPalmThickness / 2, kPalmWidth / 2, kPalmDepth / 2)};
}

// The finger pads with the gripper opened to `opening` (inner faces at +-opening/2 along y).
inline std::array<ToolBox, 2> fingers(double opening = kMaxOpening) {
  const double z = -kTcpToPalmFace + kFingerLength / 2;
  const double y = opening / 2 + kPadThickness / 2;
  const Eigen::Vector3d half(kPadWidth / 2, kPadThickness / 2, kFingerLength / 2);
  return {ToolBox{Eigen::Vector3d(0, -y, z), half}, ToolBox{Eigen::Vector3d(0, y, z), half}};
}

// The closing volume: between the pads' inner faces of the open gripper, as wide and as long as
// the pads. An object is grasped when some of its points lie here at the grasp pose.
inline ToolBox closingVolume() {
  return {Eigen::Vector3d(0, 0, -kTcpToPalmFace + kFingerLength / 2),
          Eigen::Vector3d(kPadWidth / 2, kMaxOpening / 2, kFingerLength / 2)};
}

// The tool pose for a TCP position: the default top-down grasp (tool z along base -z, tool x
// along base x) composed in the tool frame with `toolRotation` (plan::WorldState::toolRotation).
inline Eigen::Isometry3d toolPose(const Eigen::Vector3d& tcp, const Eigen::Matrix3d& toolRotation) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal() * toolRotation;
  t.translation() = tcp;
  return t;
}

}  // namespace gw::plan::gripper
