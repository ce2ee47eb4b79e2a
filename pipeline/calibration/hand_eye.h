// Hand-eye calibration: N arm poses (gripper_to_base, from the robot) paired with N views of a
// ChArUco board (board_to_camera, board_pose.h), solved with OpenCV's cv::calibrateHandEye.
// - Eye in hand (the camera on the wrist, the board fixed in the cell): camera_to_gripper.
// - Eye to hand (the camera fixed, the board held by the gripper): camera_to_base, by the
//   inverted-pose form of the same equations (base_to_gripper in place of gripper_to_base).
// The residual is how far the transform that should be constant (board_to_base for eye in hand,
// board_to_gripper for eye to hand) moves over the N pairs: its RMS translation and rotation
// about the mean.
#pragma once

#include "core/result.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gw::calibration {

enum class HandEyeMode { EyeInHand, EyeToHand };

// "eye-in-hand" | "eye-to-hand".
Result<HandEyeMode> parseHandEyeMode(const std::string& text);
std::string handEyeModeText(HandEyeMode mode);

struct HandEyePair {
  Eigen::Isometry3d gripperToBase = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d boardToCamera = Eigen::Isometry3d::Identity();
};

struct HandEyeResult {
  HandEyeMode mode = HandEyeMode::EyeInHand;
  Eigen::Isometry3d cameraTransform = Eigen::Isometry3d::Identity();  // camera_to_gripper or camera_to_base
  Eigen::Isometry3d boardTransform = Eigen::Isometry3d::Identity();   // board_to_base or board_to_gripper (mean)
  double residualTranslationMm = 0;  // RMS over the pairs
  double residualRotationDeg = 0;    // RMS over the pairs
  double maxTranslationMm = 0, maxRotationDeg = 0;
  std::string method;  // OpenCV's method, "Tsai" ...
};

// At least 3 pairs, with rotations about at least two different axes between them (else the
// problem has no unique answer, and the error says so).
Result<HandEyeResult> solveHandEye(const std::vector<HandEyePair>& pairs, HandEyeMode mode);

// POSES.json: {"mode": "eye-in-hand"|"eye-to-hand", "poses": [{"image": "view0.png",
// "gripper_to_base": 4x4}, ...]} (image names relative to the images folder).
struct HandEyeView {
  std::string image;
  Eigen::Isometry3d gripperToBase = Eigen::Isometry3d::Identity();
};
struct HandEyePoses {
  HandEyeMode mode = HandEyeMode::EyeInHand;
  std::vector<HandEyeView> views;
};
Result<HandEyePoses> handEyePosesFromJson(const nlohmann::json& j, const std::string& what);
Result<HandEyePoses> loadHandEyePoses(const std::string& path);

// Rotation angle of R, in degrees.
double rotationAngleDeg(const Eigen::Matrix3d& R);

}  // namespace gw::calibration
