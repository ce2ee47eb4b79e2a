// The files `groundwork calibrate` writes, one JSON object per kind of calibration. Each has
// "camera_to_base" (or, for a camera on the wrist, "camera_to_gripper") and "guess": false,
// except the table frame, which is "guess": true with its note, so that whoever reads one knows
// what it is worth.
#pragma once

#include "calibration/board_pose.h"
#include "calibration/hand_eye.h"
#include "calibration/table_frame.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gw::calibration {

// {"camera_to_base", "reprojection_error_px", "corners": [{"id", "px", "reprojected_px"}],
//  "markers", "board", "board_to_base", "board_to_camera", "image", "guess": false}
nlohmann::json boardCalibrationJson(const BoardCalibration& c, const BoardSpec& spec, const std::string& image);

// {"mode", "camera_to_gripper" | "camera_to_base", "board_to_base" | "board_to_gripper",
//  "residual": {"translation_mm_rms", "rotation_deg_rms", "translation_mm_max", "rotation_deg_max"},
//  "pairs", "method", "reprojection_error_px" (mean over the views), "board", "guess": false}
nlohmann::json handEyeJson(const HandEyeResult& r, const BoardSpec& spec, int pairs, double meanReprojectionPx);

// {"board_to_base": 4x4}: where the board lies in the robot base frame (errors name the file).
Result<Eigen::Isometry3d> loadBoardToBase(const std::string& path);

// {"camera_to_base", "guess": true, "note", "plane_camera", "camera_height_m", "source"}
nlohmann::json tableFrameJson(const TableFrame& t, const std::string& source);

}  // namespace gw::calibration
