// Pixel -> 3D point lookups on a registered frame, in the camera frame and the robot-base frame,
// with bounds and validity checks so callers can ask about any pixel a model or a user names.
#pragma once

#include "core/frame.h"

#include <Eigen/Core>

#include <optional>

namespace gw::projection {

struct PixelPoint {
  int u = 0, v = 0;
  Eigen::Vector3d camera;  // camera frame, metres
  Eigen::Vector3d base;    // robot-base frame, metres
};

// The 3D point seen at pixel (u, v); nullopt outside the image or where there is no point.
std::optional<Eigen::Vector3d> pointInCamera(const Frame& frame, int u, int v);
std::optional<Eigen::Vector3d> pointInBase(const Frame& frame, int u, int v);

// The valid pixel nearest to (u, v) (Euclidean pixel distance) within `radiusPx`, ties broken by
// scan order (row, then column); nullopt when the window holds no point. For sparse LiDAR frames
// and for model-given pixels that fall on a hole in the depth.
std::optional<PixelPoint> nearestPoint(const Frame& frame, double u, double v, int radiusPx);

// Number of pixels that carry a 3D point.
int validPointCount(const Frame& frame);

}  // namespace gw::projection
