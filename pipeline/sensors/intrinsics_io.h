// Camera intrinsics from the forms users have them in: "fx,fy,cx,cy" text, Open3D's
// PinholeCameraIntrinsic JSON (width, height, column-major intrinsic_matrix) and ROS's camera_info
// YAML (what camera_calibration writes, with its distortion model).
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <string>

namespace gw::sensors {

// "fx,fy,cx,cy" (spaces allowed). Width and height stay 0: the loader takes them from the image.
Result<Intrinsics> parseIntrinsics(const std::string& text);

// {"width": W, "height": H, "intrinsic_matrix": [fx, 0, 0, 0, fy, 0, cx, cy, 1]}.
Result<Intrinsics> loadIntrinsicsJson(const std::string& path);

// ROS camera_info YAML (camera_calibration's ost.yaml): image_width, image_height, camera_matrix,
// distortion_model (plumb_bob, rational_polynomial), distortion_coefficients; rectification_matrix
// and projection_matrix, when present, must be well formed (3x3, 3x4) but are not applied: images
// are undistorted in the camera's own frame. Errors name the file and the key.
Result<Intrinsics> loadCameraInfoYaml(const std::string& path);

// By extension: .yaml / .yml as camera_info YAML, anything else as Open3D JSON.
Result<Intrinsics> loadIntrinsicsFile(const std::string& path);

// Checks a K against the image size it is used with; fills width/height when they are 0.
Status fitIntrinsicsToImage(Intrinsics& K, int width, int height, const std::string& imagePath);

}  // namespace gw::sensors
