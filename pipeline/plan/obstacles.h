// The scene's point cloud as obstacles: exact point-to-segment clearance of a straight path,
// found through a PCL kd-tree. PCL stays inside obstacles.cpp; files are read by the sensors stage.
#pragma once

#include "core/result.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace gw::plan {

struct SegmentClearance {
  double minDistance = std::numeric_limits<double>::infinity();  // among the points counted
  std::size_t pointsWithin = 0;     // closer than the clearance
  std::size_t pointsColliding = 0;  // closer than the collision distance
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  // the nearest counted obstacle point
  double along = 0;  // where on the segment it is nearest, 0 = start, 1 = end
};

class ObstacleCloud {
 public:
  // Reads a PCD file (any PCL encoding) with x, y, z fields in the robot base frame; points with
  // NaN coordinates are dropped.
  static Result<std::shared_ptr<ObstacleCloud>> load(const std::string& pcdPath);
  static std::shared_ptr<ObstacleCloud> fromPoints(const std::vector<Eigen::Vector3f>& points);
  ~ObstacleCloud();
  ObstacleCloud(const ObstacleCloud&) = delete;
  ObstacleCloud& operator=(const ObstacleCloud&) = delete;

  std::size_t size() const;
  std::vector<Eigen::Vector3d> points() const;  // every point, in the order stored
  // Every point within `clearance` of the segment a-b that `excluded` does not reject is counted.
  SegmentClearance clearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double clearance,
                             double collision,
                             const std::function<bool(const Eigen::Vector3d&)>& excluded) const;

  static constexpr std::size_t kMaxPoints = 20'000'000;

 private:
  ObstacleCloud();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a PCD file of labelled points (x, y, z and an unsigned `label` field, as PCL's
// PointXYZL writes them), in the robot base frame: what perceive writes as objects_base.pcd.
// Points with NaN coordinates are dropped.
struct LabelledPoint {
  std::uint32_t label = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};
Result<std::vector<LabelledPoint>> loadLabelledPoints(const std::string& pcdPath);

// Distance from p to the segment a-b, and the segment parameter of the nearest point.
double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, double* along = nullptr);

}  // namespace gw::plan
