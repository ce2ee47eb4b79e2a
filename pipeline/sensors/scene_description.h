// Scene files: one JSON document naming a scene's inputs (a PCD, an RGB-D pair or sequence, a
// camera image with a LiDAR scan, or an RGB-D pair with a LiDAR scan fused into it), the camera-to-robot-base transform, masks, object names and
// the task. Paths inside are relative to the scene file; unknown keys are errors.
#pragma once

#include "core/result.h"
#include "sensors/frame_source.h"
#include "sensors/lidar_input.h"

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace gw::sensors {

enum class SceneInputKind { Pcd, Rgbd, LidarCamera, RgbdLidar };

struct SceneObject {
  int label = 0;  // value of the object's pixels in the mask image
  std::string name;
  bool fragile = false;
};

struct SceneDescription {
  std::string path;  // the scene file itself
  std::string name;  // "name", or the file's stem
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  bool cameraToBaseGuess = false;  // camera_to_base_file holds a table-frame guess, not a calibration
  SceneInputKind kind = SceneInputKind::Pcd;
  bool isSequence = false;  // "sequence" rather than "input"

  std::string pcdPath;                               // Pcd
  std::vector<RgbdPaths> rgbdFrames;                 // Rgbd: one pair, or the whole sequence
  double depthScale = 0;                             // Rgbd
  Intrinsics intrinsics;                             // Rgbd
  std::vector<Eigen::Isometry3d> trajectory;         // camera-to-world poses as read; may be empty
  std::vector<Eigen::Isometry3d> frameCameraToBase;  // one per frame (one for single frames)
  double rateHz = 0;                  // sequences: 30 unless "rate_hz" says otherwise
  std::string imagePath, lidarPath;   // LidarCamera; lidarPath also RgbdLidar
  LidarCalibration lidarCalibration;  // LidarCamera; RgbdLidar: its lidarToCamera and source

  std::string masksPath;  // empty when none
  std::vector<SceneObject> objects;
  std::string task;

  // The object with this mask label, nullptr when the scene names none.
  const SceneObject* object(int label) const;
};

// Parses and checks the whole file: every named file must exist, intrinsics, calibration and
// trajectory are read now, so a bad scene fails here with the key and the file at fault.
Result<SceneDescription> loadSceneDescription(const std::string& path);

// The FrameSource that plays the scene's frames (with their camera-to-base transforms).
std::unique_ptr<FrameSource> makeFrameSource(const SceneDescription& scene);

}  // namespace gw::sensors
