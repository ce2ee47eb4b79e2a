// FrameSource: where frames come from, one class per input format. The stages only ever see
// Frames, so a live camera or LiDAR driver is one more FrameSource, not a change to any stage.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "sensors/lidar_input.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace gw::sensors {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // One line for logs and the GUI: the format and the file(s).
  virtual std::string describe() const = 0;
  virtual int frameCount() const = 0;
  // Playback rate of a sequence; 0 for a single frame.
  virtual double frameRateHz() const = 0;
  // Frame i (0 <= i < frameCount()), read and registered now; errors name the file at fault.
  virtual Result<Frame> frame(int index) = 0;
  // When frame i was taken, in seconds from the first frame (i / rate for a sequence).
  virtual double frameTimeS(int index) const {
    return frameRateHz() > 0 ? index / frameRateHz() : 0.0;
  }
};

// One organized colour PCD.
class PcdSource : public FrameSource {
 public:
  explicit PcdSource(std::string path,
                     Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity());
  std::string describe() const override;
  int frameCount() const override { return 1; }
  double frameRateHz() const override { return 0; }
  Result<Frame> frame(int index) override;

 private:
  std::string path_;
  Eigen::Isometry3d cameraToBase_;
};

struct RgbdPaths {
  std::string rgb, depth;
};

// One colour + depth pair, or a sequence of them. cameraToBase holds one transform for all
// frames or one per frame; frame i is stamped i / rateHz seconds.
class RgbdSource : public FrameSource {
 public:
  RgbdSource(std::vector<RgbdPaths> frames, double depthScale, Intrinsics K,
             std::vector<Eigen::Isometry3d> cameraToBase = {Eigen::Isometry3d::Identity()},
             double rateHz = 0);
  std::string describe() const override;
  int frameCount() const override { return static_cast<int>(frames_.size()); }
  double frameRateHz() const override { return rateHz_; }
  Result<Frame> frame(int index) override;

 private:
  std::vector<RgbdPaths> frames_;
  double depthScale_;
  Intrinsics K_;
  std::vector<Eigen::Isometry3d> cameraToBase_;
  double rateHz_;
};

// A camera image with a LiDAR scan and their calibration.
class LidarCameraSource : public FrameSource {
 public:
  LidarCameraSource(std::string imagePath, std::string lidarPath, LidarCalibration calib,
                    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity());
  std::string describe() const override;
  int frameCount() const override { return 1; }
  double frameRateHz() const override { return 0; }
  Result<Frame> frame(int index) override;

 private:
  std::string imagePath_, lidarPath_;
  LidarCalibration calib_;
  Eigen::Isometry3d cameraToBase_;
};

}  // namespace gw::sensors
