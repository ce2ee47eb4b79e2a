// Confidence for LiDAR frames: neighbourhoods are the k nearest scan points (PCL kd-tree) rather
// than a pixel window, because a projected scan is far too sparse for windows in the image.
#include "confidence/terms.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

namespace gw::confidence_detail {
namespace {

constexpr double kTrackGateM = 0.5;  // a nearest neighbour farther than this is another point

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(const std::vector<Eigen::Vector3f>& points,
                                            const Eigen::Isometry3d& transform) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  const Eigen::Isometry3f t = transform.cast<float>();
  for (const auto& p : points) {
    const Eigen::Vector3f q = t * p;
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return cloud;
}

double temporalTerm(const Eigen::Vector3d& start,
                    const std::vector<pcl::KdTreeFLANN<pcl::PointXYZ>>& previousTrees,
                    const std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr>& previousClouds,
                    const ConfidenceParams& params) {
  if (previousTrees.empty()) return 0.0;
  Eigen::Vector3d current = start;
  double travelled = 0;
  int steps = 0;
  std::vector<int> index(1);
  std::vector<float> dist2(1);
  for (size_t j = previousTrees.size(); j-- > 0;) {
    const pcl::PointXYZ query(static_cast<float>(current.x()), static_cast<float>(current.y()),
                              static_cast<float>(current.z()));
    if (previousTrees[j].nearestKSearch(query, 1, index, dist2) < 1) break;
    if (std::sqrt(dist2[0]) > kTrackGateM) break;
    const auto& q = (*previousClouds[j])[static_cast<size_t>(index[0])];
    const Eigen::Vector3d before(q.x, q.y, q.z);
    travelled += (current - before).norm();
    ++steps;
    current = before;
  }
  if (steps == 0) return kMaxEntropy;
  const double s = travelled / steps / params.motionScale;
  return entropyTerm(s / (s + 1.0));
}

}  // namespace

ConfidenceMap computeConfidenceLidar(const Frame& frame, const Segmentation& segmentation,
                                     const std::vector<const Frame*>& history,
                                     const ConfidenceParams& params) {
  ConfidenceMap map = emptyMap(frame);
  map.entropy[0] = spatialEntropy(frame, segmentation);
  const auto cloud = toCloud(frame.lidarCamera, Eigen::Isometry3d::Identity());
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);

  std::vector<pcl::KdTreeFLANN<pcl::PointXYZ>> previousTrees(history.size());
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> previousClouds;
  for (size_t j = 0; j < history.size(); ++j) {
    previousClouds.push_back(toCloud(history[j]->lidarCamera, history[j]->cameraToBase));
    if (!previousClouds.back()->empty()) previousTrees[j].setInputCloud(previousClouds.back());
  }
  for (size_t j = previousClouds.size(); j-- > 0;)
    if (previousClouds[j]->empty()) {  // a frame without a scan ends every track there
      previousTrees.erase(previousTrees.begin(), previousTrees.begin() + static_cast<long>(j) + 1);
      previousClouds.erase(previousClouds.begin(), previousClouds.begin() + static_cast<long>(j) + 1);
      break;
    }

  const int k = std::max(1, std::min<int>(params.knn, static_cast<int>(cloud->size())));
  std::vector<int> indices(static_cast<size_t>(k));
  std::vector<float> dist2(static_cast<size_t>(k));
  for (int v = 0; v < frame.height(); ++v) {
    const int* drawn = frame.lidarIndex.ptr<int>(v);
    for (int u = 0; u < frame.width(); ++u) {
      if (drawn[u] < 0) continue;
      const Eigen::Vector3f& pf = frame.lidarCamera[static_cast<size_t>(drawn[u])];
      const Eigen::Vector3d point = pf.cast<double>();
      const int found = tree.nearestKSearch((*cloud)[static_cast<size_t>(drawn[u])], k, indices, dist2);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int i = 0; i < found; ++i) mean += frame.lidarCamera[static_cast<size_t>(indices[static_cast<size_t>(i)])].cast<double>();
      mean /= std::max(found, 1);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int i = 0; i < found; ++i) {
        const Eigen::Vector3d d = frame.lidarCamera[static_cast<size_t>(indices[static_cast<size_t>(i)])].cast<double>() - mean;
        cov += d * d.transpose();
      }
      cov /= std::max(found, 1);
      windowTerms(found, point - mean, cov, params, map.entropy[1].at<double>(v, u),
                  map.entropy[2].at<double>(v, u));
      map.entropy[3].at<double>(v, u) =
          temporalTerm(frame.cameraToBase * point, previousTrees, previousClouds, params);
    }
  }
  combineInto(map, params.weights);
  return map;
}

}  // namespace gw::confidence_detail
