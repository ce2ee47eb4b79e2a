// Camera trajectories in the Redwood / Open3D .log format: per frame a line "i j k" (frame ids)
// then the 4x4 camera-to-world pose in four rows.
#pragma once

#include "core/result.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace gw {

// Poses in file order. Every matrix must be rigid (orthonormal rotation, last row 0 0 0 1).
Result<std::vector<Eigen::Isometry3d>> loadTrajectoryLog(const std::string& path);

}  // namespace gw
