// A quick "table frame" for a first look at an uncalibrated cell: the base frame put on the
// support plane under the camera (the dominant plane of the frame, RANSAC), z up out of it, x
// along the camera's view over the plane, y to the left of it, the origin on the plane 0.5 m to
// the right of the point straight below the camera (so that the camera sits at x = 0, y = 0.5
// and what it looks at lies where the safe zone's x and y in [0, 1] are). It is a GUESS, not a calibration: where the robot stands is unknown, so every
// output that carries it says so ("guess": true and kTableFrameNote).
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <Eigen/Geometry>

namespace gw::calibration {

inline constexpr double kTableFrameCameraY = 0.5;  // the camera's y in the guessed frame
inline constexpr const char* kTableFrameNote =
    "a guess, not a calibration: the base frame put on the support plane under the camera (z up, "
    "x along the view, the camera at x 0, y 0.5); the robot's real base is elsewhere, so calibrate "
    "(groundwork calibrate --image ... --board ...) before sending a plan to an arm";

struct TableFrame {
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  Eigen::Vector4d planeCamera = Eigen::Vector4d::Zero();  // a, b, c, d, unit normal towards the camera
  double cameraHeightM = 0;                               // the camera above the plane
};

// From a plane in the camera frame (a x + b y + c z + d = 0; either sign).
Result<TableFrame> tableFrameFromPlane(const Eigen::Vector4d& planeCamera);

// From a frame: its dominant plane (RANSAC over its points, 1.2 cm) as the support plane. An
// error names the frame's source when no plane is found or the camera lies in it.
Result<TableFrame> tableFrameFromFrame(const Frame& frame);

}  // namespace gw::calibration
