// Tabletop segmentation, the classic PCL pipeline: RANSAC plane for the table, the points above it
// inside the prism over the table's convex hull, Euclidean clusters, masks back in the image.
// Work is done on every `sampleStride`-th pixel; the full-resolution masks take each pixel's grid
// cell cluster when the pixel itself lies in the object band above the table.
#include "segmentation/segmentation.h"
#include "core/numbers.h"

#include "preprocess/preprocess.h"

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace gw {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct Sampled {
  Cloud::Ptr cloud = pcl::make_shared<Cloud>();
  std::vector<cv::Point> pixel;  // pixel of each cloud point
};

Sampled samplePoints(const Frame& frame, int stride) {
  Sampled s;
  for (int v = 0; v < frame.height(); v += stride)
    for (int u = 0; u < frame.width(); u += stride) {
      if (!frame.hasPoint(u, v)) continue;
      const cv::Vec3f& p = frame.xyz.at<cv::Vec3f>(v, u);
      s.cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
      s.pixel.emplace_back(u, v);
    }
  return s;
}

struct Cluster {
  std::vector<int> points;  // indices into the sampled cloud
  double meanU = 0;
};

std::vector<Cluster> clusterObjects(const Sampled& s, const pcl::PointIndices::Ptr& candidates,
                                    const TabletopParams& params) {
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(s.cloud, pcl::make_shared<const pcl::Indices>(candidates->indices));
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(params.clusterToleranceM);
  const int strideArea = params.sampleStride * params.sampleStride;
  ec.setMinClusterSize(std::max(10, params.minClusterPoints / strideArea));
  ec.setMaxClusterSize(static_cast<int>(s.cloud->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(s.cloud);
  ec.setIndices(candidates);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);  // sorted by size, largest first
  std::vector<Cluster> clusters;
  for (const auto& f : found) {
    if (static_cast<int>(clusters.size()) >= params.maxObjects) break;
    Cluster c;
    c.points.assign(f.indices.begin(), f.indices.end());
    for (int i : c.points) c.meanU += s.pixel[static_cast<size_t>(i)].x;
    c.meanU /= static_cast<double>(c.points.size());
    clusters.push_back(std::move(c));
  }
  std::sort(clusters.begin(), clusters.end(),
            [](const Cluster& a, const Cluster& b) { return a.meanU < b.meanU; });
  return clusters;
}

// Convex hull of the table's inliers, computed in 2D in the plane (OpenCV) and lifted back.
Cloud::Ptr tableHull(const Cloud& cloud, const pcl::Indices& inliers, const Eigen::Vector4d& plane) {
  const Eigen::Vector3d n = plane.head<3>();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const Eigen::Vector3d origin = -plane[3] * n;
  std::vector<cv::Point2f> flat;
  flat.reserve(inliers.size());
  for (int i : inliers) {
    const auto& p = cloud[static_cast<size_t>(i)];
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - origin;
    flat.emplace_back(static_cast<float>(d.dot(e1)), static_cast<float>(d.dot(e2)));
  }
  std::vector<cv::Point2f> hull2d;
  if (flat.size() >= 3) cv::convexHull(flat, hull2d);
  auto hull = pcl::make_shared<Cloud>();
  for (const auto& q : hull2d) {
    const Eigen::Vector3d p = origin + e1 * q.x + e2 * q.y;
    hull->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                  static_cast<float>(p.z())));
  }
  return hull;
}

}  // namespace

TabletopSegmenter::TabletopSegmenter(TabletopParams params, ObjectNaming naming)
    : params_(params), naming_(std::move(naming)) {}

Result<Segmentation> TabletopSegmenter::segment(const Frame& frame) {
  if (frame.fromLidar())
    return makeError("tabletop segmenter: needs an organized RGB-D frame, " + frame.source +
                     " is a LiDAR scan; give object masks with --masks");
  const int stride = std::max(1, params_.sampleStride);
  Sampled s = samplePoints(frame, stride);
  if (s.cloud->size() < 200) return makeError("tabletop segmenter: too few 3D points in " + frame.source);

  pcl::PointIndices::Ptr tableInliers = pcl::make_shared<pcl::PointIndices>();
  auto plane = fitSupportPlane(s.cloud, params_.planeDistanceM, tableInliers->indices);
  if (!plane) return makeError("tabletop segmenter: found no supporting plane (table) in " + frame.source);

  Cloud::Ptr hull = tableHull(*s.cloud, tableInliers->indices, *plane);
  if (hull->size() < 3) return makeError("tabletop segmenter: the table plane has no extent");

  pcl::PointIndices::Ptr above = pcl::make_shared<pcl::PointIndices>();
  pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
  prism.setInputCloud(s.cloud);
  prism.setInputPlanarHull(hull);
  prism.setHeightLimits(params_.minHeightM, params_.maxHeightM);
  prism.segment(*above);
  auto& kept = above->indices;
  kept.erase(std::remove_if(kept.begin(), kept.end(),
                            [&](int i) { return (*s.cloud)[static_cast<size_t>(i)].z > params_.maxDepthM; }),
             kept.end());
  if (kept.empty()) return makeError("tabletop segmenter: nothing stands on the table within " +
                                         formatGeneral(params_.maxDepthM, 3) + " m of the camera in " + frame.source);

  const std::vector<Cluster> clusters = clusterObjects(s, above, params_);
  if (clusters.empty()) return makeError("tabletop segmenter: no object cluster is large enough");

  Segmentation out;
  out.tablePlaneCamera = *plane;
  cv::Mat grid(frame.height(), frame.width(), CV_32S, cv::Scalar(0));  // labels at sampled pixels
  for (size_t k = 0; k < clusters.size(); ++k) {
    ObjectInfo info = naming_.infoFor(static_cast<int>(k) + 1);
    info.label = static_cast<int>(k) + 1;
    out.objects.push_back(info);
    for (int i : clusters[k].points) grid.at<int>(s.pixel[static_cast<size_t>(i)]) = info.label;
  }
  out.labels = cv::Mat(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  const Eigen::Vector3d n = plane->head<3>();
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      const int k = grid.at<int>(v - v % stride, u - u % stride);
      if (k == 0 || !frame.hasPoint(u, v) || frame.xyz.at<cv::Vec3f>(v, u)[2] > params_.maxDepthM) continue;
      const double height = n.dot(frame.pointCamera(u, v)) + (*plane)[3];
      if (height >= params_.minHeightM && height <= params_.maxHeightM) out.labels.at<int>(v, u) = k;
    }
  return out;
}

}  // namespace gw
