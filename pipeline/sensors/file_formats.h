// The file formats of the sensors stage as FrameFormats: a scene file (.json), an organized PCD,
// a colour + depth image pair, the same pair with a LiDAR scan fused in, and a KITTI frame folder.
#pragma once

#include "sensors/frame_format.h"

namespace gw::sensors {

class SceneFileFormat : public FrameFormat {
 public:
  std::string name() const override { return "scene"; }
  std::string description() const override { return "a scene (.json)"; }
  bool supports(const std::vector<std::string>& paths) const override;
  Result<OpenedFrames> open(const std::vector<std::string>& paths,
                            const FormatOptions& options) const override;
};

class PcdFormat : public FrameFormat {
 public:
  std::string name() const override { return "pcd"; }
  std::string description() const override { return "an organized PCD (.pcd)"; }
  bool supports(const std::vector<std::string>& paths) const override;
  Result<OpenedFrames> open(const std::vector<std::string>& paths,
                            const FormatOptions& options) const override;
};

// Two images, colour and depth (the 16-bit or float one), in either order.
class RgbdPairFormat : public FrameFormat {
 public:
  std::string name() const override { return "rgbd"; }
  std::string description() const override { return "an RGB-D pair (two images)"; }
  bool supports(const std::vector<std::string>& paths) const override;
  std::string refusal(const std::vector<std::string>& paths) const override;
  Result<OpenedFrames> open(const std::vector<std::string>& paths,
                            const FormatOptions& options) const override;
};

// An RGB-D pair with a LiDAR scan fused into it (fused_input.h): four paths in any order, the two
// images (colour and depth, told apart as RgbdPairFormat does), the scan (.bin, .pcd, .ply) and
// its extrinsic: a JSON LiDAR-to-camera matrix (.json) or a KITTI calibration (calib.txt, or the
// raw calibration's files or folder), whose transform is taken; the pair's intrinsics project.
class RgbdLidarFormat : public FrameFormat {
 public:
  std::string name() const override { return "rgbd-lidar"; }
  std::string description() const override { return "an RGB-D pair with a LiDAR scan and its extrinsic"; }
  bool supports(const std::vector<std::string>& paths) const override;
  std::string refusal(const std::vector<std::string>& paths) const override;
  Result<OpenedFrames> open(const std::vector<std::string>& paths,
                            const FormatOptions& options) const override;
};

// image_2.png, velodyne.bin and calib.txt side by side (the folder, or one of its files); or a
// camera image, a LiDAR scan (.bin, .pcd, .ply) and a KITTI calib.txt given as three paths.
class KittiFrameFormat : public FrameFormat {
 public:
  std::string name() const override { return "kitti"; }
  std::string description() const override { return "a KITTI frame folder"; }
  bool supports(const std::vector<std::string>& paths) const override;
  Result<OpenedFrames> open(const std::vector<std::string>& paths,
                            const FormatOptions& options) const override;
};

}  // namespace gw::sensors
