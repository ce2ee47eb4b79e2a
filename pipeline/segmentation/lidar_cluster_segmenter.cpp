// LiDAR objects without masks: the ground removed (a RANSAC plane near up, its height refined per
// cell of the plane), the rest clustered by PCL's Euclidean cluster extraction on a k-d tree, and
// each cluster's projection into the image made its mask.
#include "segmentation/scene_planes.h"
#include "segmentation/segmentation.h"

#include <opencv2/imgproc.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace gw::segmentation {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr double kGroundCellM = 4.0;       // the ground's height is refined per cell of this side
constexpr double kMaxObjectHeightM = 3.5;  // taller clusters are buildings, trees: scene
constexpr double kMaxObjectSideM = 8.0;    // and so are longer ones (walls, fences)
constexpr double kDenseRangeM = 15.0;

// The ground: RANSAC plane whose normal is within 20 degrees of `up` (unit normal towards up).
Result<Eigen::Vector4d> groundPlane(const Cloud::Ptr& cloud, const Eigen::Vector3d& up) {
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(up.cast<float>());
  sac.setEpsAngle(20.0 * M_PI / 180.0);
  sac.setDistanceThreshold(0.2);
  sac.setMaxIterations(200);
  sac.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients c;
  sac.segment(inliers, c);
  if (inliers.indices.size() < 50 || c.values.size() != 4) return makeError("no ground plane");
  Eigen::Vector4d plane(c.values[0], c.values[1], c.values[2], c.values[3]);
  plane /= plane.head<3>().norm();
  if (plane.head<3>().dot(up) < 0) plane = -plane;
  return plane;
}

}  // namespace

LidarClusterSegmenter::LidarClusterSegmenter(TabletopParams params, ObjectNaming naming)
    : params_(params), naming_(std::move(naming)) {}

Result<Segmentation> LidarClusterSegmenter::segment(const Frame& frame) {
  if (!frame.fromLidar())
    return makeError("lidar segmenter: " + frame.source + " is not a LiDAR scan registered to an image");
  // The scan points in front of the camera (all of them: the clusters are judged in 3D, the
  // masks where they project).
  auto cloud = pcl::make_shared<Cloud>();
  std::vector<int> scanIndex;
  for (size_t i = 0; i < frame.lidarCamera.size(); ++i) {
    const Eigen::Vector3f& p = frame.lidarCamera[i];
    if (!p.allFinite() || p.z() <= 0.1f) continue;
    if (params_.maxRangeM > 0 && p.norm() > params_.maxRangeM) continue;
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    scanIndex.push_back(static_cast<int>(i));
  }
  if (cloud->size() < 100) return makeError("lidar segmenter: too few scan points in front of the camera in " + frame.source);
  const Eigen::Vector3d up = tabletop_detail::knowsCameraToBase(frame)
                                 ? Eigen::Vector3d(frame.cameraToBase.linear().transpose() * Eigen::Vector3d::UnitZ())
                                 : Eigen::Vector3d(0, -1, 0);
  auto plane = groundPlane(cloud, up);
  if (!plane) return makeError("lidar segmenter: found no ground plane in " + frame.source);
  const Eigen::Vector3d n = plane->head<3>();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);

  // The ground's height per cell: the 10th percentile of the heights near the plane there.
  const auto cellOf = [&](const Eigen::Vector3d& p) {
    return std::make_pair(static_cast<int>(std::floor(p.dot(e1) / kGroundCellM)),
                          static_cast<int>(std::floor(p.dot(e2) / kGroundCellM)));
  };
  std::vector<double> height(cloud->size());
  std::map<std::pair<int, int>, std::vector<double>> nearGround;
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3d p = (*cloud)[i].getVector3fMap().cast<double>();
    height[i] = n.dot(p) + (*plane)[3];
    if (std::abs(height[i]) < 1.0) nearGround[cellOf(p)].push_back(height[i]);
  }
  std::map<std::pair<int, int>, double> groundHeight;
  for (auto& [cell, hs] : nearGround) {
    if (hs.size() < 10) continue;
    // The ground is the low end of what lies near the plane there (the road under a car).
    const size_t low = hs.size() / 10;
    std::nth_element(hs.begin(), hs.begin() + static_cast<long>(low), hs.end());
    groundHeight[cell] = hs[low];
  }
  pcl::PointIndices::Ptr above = pcl::make_shared<pcl::PointIndices>();
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3d p = (*cloud)[i].getVector3fMap().cast<double>();
    const auto g = groundHeight.find(cellOf(p));
    const double h = height[i] - (g == groundHeight.end() ? 0.0 : g->second);
    if (h > params_.lidarGroundM && h < kMaxObjectHeightM) above->indices.push_back(static_cast<int>(i));
  }
  if (above->indices.empty()) return makeError("lidar segmenter: nothing stands above the ground in " + frame.source);

  // A scan thins out with range: beyond kDenseRangeM the points are drawn towards the sensor by
  // sqrt(kDenseRangeM / range) before clustering, so that the tolerance grows with range there (a car at
  // 33 m stays one piece) while two objects side by side stay apart.
  auto clustered = pcl::make_shared<Cloud>(*cloud);
  for (auto& p : clustered->points) {
    const float r = p.getVector3fMap().norm();
    if (r > kDenseRangeM) p.getVector3fMap() *= static_cast<float>(std::sqrt(kDenseRangeM / r));
  }
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(clustered, pcl::make_shared<const pcl::Indices>(above->indices));
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(params_.lidarClusterToleranceM);
  ec.setMinClusterSize(std::max(3, params_.lidarMinClusterPoints));
  ec.setMaxClusterSize(static_cast<int>(cloud->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(clustered);
  ec.setIndices(above);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);  // largest first
  // A cluster longer than an object (a car parked against a hedge, a row of them) is clustered
  // again at half the tolerance, and again, down to a fifth; its pieces of an object's size are kept.
  const Eigen::Vector3d n0 = plane->head<3>();
  const Eigen::Vector3d u1 = n0.unitOrthogonal(), u2 = n0.cross(u1);
  const auto tooLong = [&](const pcl::PointIndices& f) {
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (int i : f.indices) {
      const Eigen::Vector3d p = (*cloud)[static_cast<size_t>(i)].getVector3fMap().cast<double>();
      const Eigen::Vector2d q(p.dot(u1), p.dot(u2));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    return (hi - lo).maxCoeff() > kMaxObjectSideM;
  };
  std::vector<pcl::PointIndices> split;
  std::vector<std::pair<pcl::PointIndices, double>> todo;
  for (const auto& f : found) todo.emplace_back(f, params_.lidarClusterToleranceM / 2);
  while (!todo.empty()) {
    auto [f, tolerance] = std::move(todo.back());
    todo.pop_back();
    if (!tooLong(f) || tolerance < params_.lidarClusterToleranceM / 5) {
      split.push_back(std::move(f));
      continue;
    }
    auto members = pcl::make_shared<pcl::PointIndices>(f);
    auto subtree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    subtree->setInputCloud(clustered, pcl::make_shared<const pcl::Indices>(members->indices));
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> finer;
    finer.setClusterTolerance(tolerance);
    finer.setMinClusterSize(std::max(3, params_.lidarMinClusterPoints));
    finer.setMaxClusterSize(static_cast<int>(cloud->size()));
    finer.setSearchMethod(subtree);
    finer.setInputCloud(clustered);
    finer.setIndices(members);
    std::vector<pcl::PointIndices> pieces;
    finer.extract(pieces);
    for (auto& piece : pieces) todo.emplace_back(std::move(piece), tolerance / 2);
  }
  std::stable_sort(split.begin(), split.end(), [](const auto& a, const auto& b) { return a.indices.size() > b.indices.size(); });
  found = std::move(split);

  // Clusters of an object's size, their pixels (every point that projects into the image).
  struct Cluster {
    std::vector<cv::Point> pixels;
    std::vector<int> scan;  // indices into frame.lidarCamera
    double distance = 0;
  };
  std::vector<Cluster> clusters;
  const Intrinsics& K = frame.K;
  for (const auto& f : found) {
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    double low = 1e9, high = -1e9, distance = 0;
    Cluster c;
    for (int i : f.indices) {
      const Eigen::Vector3d p = (*cloud)[static_cast<size_t>(i)].getVector3fMap().cast<double>();
      const Eigen::Vector2d q(p.dot(e1), p.dot(e2));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
      low = std::min(low, height[static_cast<size_t>(i)]);
      high = std::max(high, height[static_cast<size_t>(i)]);
      distance += p.norm();
      const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
      if (u >= 0 && v >= 0 && u < frame.width() && v < frame.height())
        c.pixels.emplace_back(static_cast<int>(u), static_cast<int>(v));
      c.scan.push_back(scanIndex[static_cast<size_t>(i)]);
    }
    if ((hi - lo).maxCoeff() > kMaxObjectSideM || high - low > kMaxObjectHeightM) continue;
    if (static_cast<int>(c.pixels.size()) < std::max(3, params_.lidarMinClusterPoints)) continue;
    c.distance = distance / static_cast<double>(f.indices.size());
    clusters.push_back(std::move(c));
  }
  // A street holds more objects than a table: the 2 * `maxObjects` nearest (what is reached first).
  std::stable_sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) { return a.distance < b.distance; });
  const size_t cap = static_cast<size_t>(std::max(1, 2 * params_.maxObjects));
  if (clusters.size() > cap) clusters.resize(cap);
  if (clusters.empty()) return makeError("lidar segmenter: no cluster of an object's size in " + frame.source);

  // Numbered left to right by mean column; painted far to near, so the nearer object keeps the
  // pixels where their hulls overlap; a pixel whose drawn point is another cluster's (or ground)
  // is that cluster's (or none).
  std::vector<std::pair<double, size_t>> order;
  for (size_t k = 0; k < clusters.size(); ++k) {
    double sum = 0;
    for (const auto& px : clusters[k].pixels) sum += px.x;
    order.emplace_back(sum / static_cast<double>(clusters[k].pixels.size()), k);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int> labelOf(clusters.size());
  Segmentation out;
  for (size_t k = 0; k < order.size(); ++k) {
    ObjectInfo info = naming_.infoFor(static_cast<int>(k) + 1);
    info.label = static_cast<int>(k) + 1;
    out.objects.push_back(info);
    labelOf[order[k].second] = info.label;
  }
  std::vector<size_t> farFirst(clusters.size());
  for (size_t k = 0; k < farFirst.size(); ++k) farFirst[k] = k;
  std::stable_sort(farFirst.begin(), farFirst.end(),
                   [&](size_t a, size_t b) { return clusters[a].distance > clusters[b].distance; });
  out.labels = cv::Mat(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  for (size_t k : farFirst) {
    std::vector<cv::Point> hull;
    cv::convexHull(clusters[k].pixels, hull);
    cv::fillConvexPoly(out.labels, hull, cv::Scalar(labelOf[k]));
  }
  std::vector<int> pointLabel(frame.lidarCamera.size(), 0);
  for (size_t k = 0; k < clusters.size(); ++k)
    for (int i : clusters[k].scan) pointLabel[static_cast<size_t>(i)] = labelOf[k];
  for (int v = 0; v < frame.height(); ++v) {
    const int* drawn = frame.lidarIndex.ptr<int>(v);
    int* labels = out.labels.ptr<int>(v);
    for (int u = 0; u < frame.width(); ++u)
      if (drawn[u] >= 0 && labels[u] != 0) labels[u] = pointLabel[static_cast<size_t>(drawn[u])];
  }
  // An object whose every pixel went to nearer ones keeps none: drop its number.
  const std::vector<int> pixels = maskPixelCounts(out);
  std::vector<int> renumber(out.objects.size() + 1, 0);
  std::vector<ObjectInfo> kept;
  for (size_t k = 0; k < out.objects.size(); ++k) {
    if (pixels[k] == 0) continue;
    ObjectInfo info = naming_.infoFor(static_cast<int>(kept.size()) + 1);
    info.label = static_cast<int>(kept.size()) + 1;
    renumber[k + 1] = info.label;
    kept.push_back(info);
  }
  if (kept.size() != out.objects.size()) {
    for (int v = 0; v < out.labels.rows; ++v) {
      int* labels = out.labels.ptr<int>(v);
      for (int u = 0; u < out.labels.cols; ++u) labels[u] = renumber[static_cast<size_t>(labels[u])];
    }
    out.objects = std::move(kept);
  }
  ScenePlane ground;
  ground.planeCamera = *plane;
  ground.support = true;
  ground.objects = static_cast<int>(out.objects.size());
  out.planes.push_back(ground);
  out.tablePlaneCamera = *plane;
  return out;
}

}  // namespace gw::segmentation
