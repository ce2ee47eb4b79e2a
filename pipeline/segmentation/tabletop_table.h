// The table under a tabletop scene, shared by the two tabletop segmenters: the frame's points on a
// pixel grid, the supporting plane found by RANSAC, and the table's convex hull in the plane.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "segmentation/segmentation.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vector>

namespace gw::segmentation::tabletop_detail {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Every `stride`-th pixel's valid point, with the pixel it came from.
struct SampledPoints {
  Cloud::Ptr cloud = pcl::make_shared<Cloud>();
  std::vector<cv::Point> pixel;
};
SampledPoints samplePoints(const Frame& frame, int stride);

// The supporting plane (unit normal towards the camera) with a frame in it (origin, e1, e2) and
// the convex hull of its inliers in that frame's coordinates.
struct Table {
  Eigen::Vector4d plane;
  Eigen::Vector3d origin, e1, e2;
  std::vector<cv::Point2f> hull;

  double height(const Eigen::Vector3d& p) const { return plane.head<3>().dot(p) + plane[3]; }
  cv::Point2f inPlane(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    return {static_cast<float>(d.dot(e1)), static_cast<float>(d.dot(e2))};
  }
  // Whether p's foot on the plane lies inside the hull (the prism over the table).
  bool overTable(const Eigen::Vector3d& p) const;
};

// The points that can be vertices of the convex hull of `points` or lie on its boundary: all
// but those strictly inside the octagon of the extreme points in eight directions (Akl and
// Toussaint's heuristic). cv::convexHull of them equals cv::convexHull of all the points.
std::vector<cv::Point2f> hullCandidates(const std::vector<cv::Point2f>& points);

// The frame's every `sampleStride`-th point and the table under them: RANSAC plane through the
// points and the hull of its inliers. Errors (a LiDAR frame, too few points, no plane) name the
// frame's source.
struct TableScene {
  SampledPoints points;
  Table table;
};
Result<TableScene> findTable(const Frame& frame, const TabletopParams& params);

// The segmentation from clusters of sampled pixels, largest first: the `maxObjects` largest, numbered
// left to right by mean column; a pixel takes its grid cell's label when its own point lies in the
// object band above the table and within `maxDepthM`.
Segmentation labelObjects(const Frame& frame, std::vector<std::vector<cv::Point>> clusters,
                          const Table& table, const TabletopParams& params, const ObjectNaming& naming);

}  // namespace gw::segmentation::tabletop_detail
