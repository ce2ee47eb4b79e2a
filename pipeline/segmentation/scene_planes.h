// The large planes of an organized frame (tables, floors, shelves, walls, cabinet fronts), found
// one after another on the image grid, and the cells that stand above the supports among them:
// what the built-in segmenter (TabletopSegmenter) clusters into objects.
#pragma once

#include "segmentation/segmentation.h"
#include "segmentation/tabletop_table.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw::segmentation::tabletop_detail {

// Depth noise grows with the square of the distance (a Kinect's axial sigma: 1.2 mm + 1.9 mm per
// m² beyond 0.4 m): thresholds tuned for a tabletop at 1.3 m or nearer are scaled by this beyond.
inline double noiseScale(double z) {
  const double r = z / 1.3;
  return r > 1 ? r * r : 1.0;
}
// The lateral spacing of the grid grows linearly: neighbour distances are scaled by this.
inline double spacingScale(double z) { return z > 1.3 ? z / 1.3 : 1.0; }

// Whether camera_to_base is a calibration (the identity is the default of an uncalibrated frame).
bool knowsCameraToBase(const Frame& frame);

struct ScenePlaneSet {
  std::vector<Table> planes;        // largest first (the order they were found in)
  std::vector<ScenePlane> info;     // per plane: support, cells, area
  Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0);  // camera frame
  int width = 0, height = 0, stride = 1;            // the grid
  cv::Mat owner;  // CV_8U grid: k for a cell on plane k-1's surface, 0 elsewhere
  SampledPoints points;
};

// The planes of `frame`: RANSAC on the points not yet on a plane, the plane's cells (within the
// depth-scaled distance) split into 8-connected regions of the grid, those covering at least
// `minPlaneAreaM2` kept as its surface. Stops after `maxPlanes`, or when a plane has no large
// region. The first plane is the one today's table is (RANSAC on all the points). Errors: a
// LiDAR frame, too few points, no plane at all.
Result<ScenePlaneSet> findScenePlanes(const Frame& frame, const TabletopParams& params);

// The cells standing above a support: per grid cell the support's index (-1 none) and the
// height above it (metres).
struct StandingCells {
  cv::Mat support;  // CV_32S grid
  cv::Mat height;   // CV_32F grid
  std::vector<double> maxHeight;  // per plane: how high objects on it may reach
  int count = 0;
  std::optional<WorkspaceBox> workspace;  // the box used, when there was one
};
StandingCells standingCells(const Frame& frame, const ScenePlaneSet& planes, const TabletopParams& params);

}  // namespace gw::segmentation::tabletop_detail
