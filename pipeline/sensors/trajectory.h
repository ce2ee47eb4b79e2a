// Camera trajectories: the Redwood / Open3D .log format (per frame a line "i j k" of frame ids,
// then the 4x4 camera-to-world pose in four rows) and the TUM RGB-D format (a line
// "timestamp tx ty tz qx qy qz qw" per pose, '#' comments).
#pragma once

#include "core/result.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace gw::sensors {

// Poses in file order. Every matrix must be rigid (orthonormal rotation, last row 0 0 0 1).
Result<std::vector<Eigen::Isometry3d>> loadTrajectoryLog(const std::string& path);

struct TimedPose {
  double timestampS = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
// TUM poses in file order; each quaternion is normalised (one far from unit length is an error).
Result<std::vector<TimedPose>> loadTumTrajectory(const std::string& path);

// One pose per frame, whichever format the file is in (TUM when its first line holds 8 numbers).
// TUM poses are matched to frames by time when every frame's file name is a timestamp with a
// fraction (the TUM layout, rgb/1305031102.175304.png): the nearest pose within 20 ms; otherwise, and for .log
// files, they are taken in file order.
Result<std::vector<Eigen::Isometry3d>> loadTrajectory(const std::string& path,
                                                      const std::vector<std::string>& frameFiles);

}  // namespace gw::sensors
