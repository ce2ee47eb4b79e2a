// A camera-to-base transform in a file of its own: what `groundwork calibrate` writes
// ({"camera_to_base": 4x4, ...}, perhaps marked "guess": true with a "note"), or a bare 4x4
// matrix. `perceive --camera-to-base FILE` and a scene file's "camera_to_base_file" read it.
#pragma once

#include "core/result.h"

#include <Eigen/Geometry>

#include <string>

namespace gw::sensors {

struct CameraToBaseFile {
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  bool guess = false;  // a table-frame guess, not a calibration
  std::string note;    // the file's "note", when it has one
};

// Errors name the file and the key.
Result<CameraToBaseFile> loadCameraToBaseFile(const std::string& path);

}  // namespace gw::sensors
