// The camera-to-base transform from one image of a ChArUco board lying at a known pose in the
// robot base frame: markers detected (cv::aruco::detectMarkers), the chessboard corners between
// them interpolated and refined to sub-pixel (interpolateCornersCharuco), the board's pose in
// the camera frame from those corners (estimatePoseCharucoBoard, then Levenberg-Marquardt on the
// reprojection error), and camera_to_base = board_to_base * inverse(board_to_camera).
#pragma once

#include "calibration/charuco_board.h"
#include "core/frame.h"
#include "core/result.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::calibration {

// Fewer corners than this are refused: the pose from four or five points on a plane is too weak
// to trust for a robot.
inline constexpr int kMinCorners = 6;

struct BoardCorner {
  int id = 0;            // the chessboard corner's index on the board
  cv::Point2f pixel;     // where it was found in the image (sub-pixel)
  cv::Point2f reprojected;  // where the estimated pose puts it
};

struct BoardObservation {
  std::vector<BoardCorner> corners;
  int markers = 0;  // ArUco markers of the board that were decoded
  Eigen::Isometry3d boardToCamera = Eigen::Isometry3d::Identity();
  double reprojectionErrorPx = 0;  // RMS over the corners
};

// The board in `image` (colour or grey) seen through `K` (its distortion, when it has one, is
// taken into account). `imageName` names the image in errors: too few corners says how many were
// found and how many markers, and what to check.
Result<BoardObservation> observeBoard(const cv::Mat& image, const Intrinsics& K, const BoardSpec& spec,
                                      const std::string& imageName);

struct BoardCalibration {
  BoardObservation observation;
  Eigen::Isometry3d boardToBase = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
};

BoardCalibration calibrateFromObservation(const BoardObservation& observation, const Eigen::Isometry3d& boardToBase);

// The image with the detected corners (green crosses, their ids) and where the pose puts them
// (red circles): what the operator checks before applying a calibration.
cv::Mat drawObservation(const cv::Mat& image, const BoardObservation& observation);

}  // namespace gw::calibration
