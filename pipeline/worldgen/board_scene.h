// A ChArUco board rendered at an exactly known pose, for calibration tests: the board's printed
// image (calibration/charuco_board.h) traced ray by ray (8 x 8 rays a pixel, so its edges are
// anti-aliased as a lens would) into a pinhole camera's image, in front of whatever the image
// shows (its depth says where a nearer object hides the board). In a work cell the board lies
// flat on the table where the camera sees it best, and the files say where it is.
#pragma once

#include "calibration/charuco_board.h"
#include "core/result.h"
#include "worldgen/cell.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>

namespace gw::worldgen {

// Draws the board into `bgr` (CV_8UC3) seen by `camera` (its intrinsics; its pose is not used)
// with the board at `boardToCamera`. `depth` (CV_32F, metres along the optical axis, 0 where
// nothing is) hides the board where something is nearer; an empty `depth` hides nothing. The
// printed face is what a camera on the board's -z side sees; the back is drawn grey.
void drawBoard(cv::Mat& bgr, const cv::Mat& depth, const Camera& camera, const calibration::BoardSpec& spec,
               const Eigen::Isometry3d& boardToCamera, int raysPerSide = 8);

// The board alone in front of a plain, softly shaded background (for tests of poses the cell
// cannot give: tilted, near, far).
cv::Mat renderBoardImage(const Camera& camera, const calibration::BoardSpec& spec, const Eigen::Isometry3d& boardToCamera);

struct BoardInCell {
  cv::Mat bgr;  // the cell's colour image with the board on the table
  Eigen::Isometry3d boardToBase = Eigen::Isometry3d::Identity();
  int visibleCorners = 0;  // chessboard corners the camera sees (not hidden, inside the image)
};

// The board lying face up on the table of `cell` (z = 0) where the most of its corners are seen,
// turned by a few degrees from the seed.
BoardInCell placeBoardInCell(const WorkCell& cell, const calibration::BoardSpec& spec);

// DIR/board.png (the cell's colour image with the board), DIR/intrinsics.json (Open3D's
// PinholeCameraIntrinsic layout, what --intrinsics FILE reads), DIR/board_to_base.json
// ({"board_to_base": 4x4, "board"}) and DIR/board_truth.json ({"camera_to_base",
// "board_to_camera", "board_to_base", "board", "visible_corners"}: the exact answer).
Status writeBoardCell(const WorkCell& cell, const calibration::BoardSpec& spec, const std::string& dir);

// A camera on the arm's wrist (kWristCameraToGripper) looking at the board on the cell's table
// from `views` poses (0.45-0.65 m away, tilted 10-40 degrees about different axes, from the
// seed): DIR/view<i>.png (the cell rendered from there, with the board), DIR/poses.json
// ({"mode": "eye-in-hand", "poses": [{"image", "gripper_to_base"}]}, what calibrate --hand-eye
// reads) and DIR/truth.json ({"camera_to_gripper", "board_to_base", "board"}).
extern const Eigen::Isometry3d kWristCameraToGripper;
Status writeHandEyeViews(const WorkCell& cell, const calibration::BoardSpec& spec, int views, const std::string& dir);

}  // namespace gw::worldgen
