// An RGB-D pair and a LiDAR scan in one frame: the pair registered as loadRgbd does, the scan moved
// into the camera frame and fused in (projection/fusion.h: scan points fill the pixels the depth
// camera left empty, the holes around them are densified, each point keeps its sensor).
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "projection/fusion.h"
#include "sensors/frame_source.h"
#include "sensors/lidar_input.h"

#include <Eigen/Geometry>

#include <string>

namespace gw::sensors {

struct RgbdLidarPaths {
  std::string rgb, depth, lidar;
  double depthScale = 0;
  Intrinsics K;                   // the RGB-D camera's; the scan is projected with it
  Eigen::Affine3d lidarToCamera;  // from a LiDAR-to-camera JSON file or a KITTI calibration
  std::string calibrationSource;  // the file the transform came from, for messages
};

// Fails when a file fails to load, or when no scan point lands in the image (a wrong extrinsic or
// a scan from elsewhere: the message names both files). `stats` (optional) receives the counts.
Result<Frame> loadRgbdLidar(const RgbdLidarPaths& paths, const projection::FusionParams& params = {},
                            projection::FusionStats* stats = nullptr);

// A LiDAR-to-camera extrinsic from a JSON file: a 4x4 (nested or flat 16) or 3x4 matrix, or an
// object {"lidar_to_camera": matrix}. Errors name the file.
Result<Eigen::Affine3d> loadLidarToCameraFile(const std::string& path);

// One fused frame as a FrameSource (scene files naming an RGB-D pair and a scan).
class RgbdLidarSource : public FrameSource {
 public:
  RgbdLidarSource(RgbdLidarPaths paths, Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity());
  std::string describe() const override;
  int frameCount() const override { return 1; }
  double frameRateHz() const override { return 0; }
  Result<Frame> frame(int index) override;

 private:
  RgbdLidarPaths paths_;
  Eigen::Isometry3d cameraToBase_;
};

}  // namespace gw::sensors
