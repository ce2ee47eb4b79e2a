// The table under a tabletop scene: sampled points, RANSAC support plane, its hull, and the
// growth of grid labels back to full resolution (shared by both tabletop segmenters).
#include "segmentation/tabletop_table.h"

#include "preprocess/preprocess.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace gw::segmentation::tabletop_detail {

SampledPoints samplePoints(const Frame& frame, int stride) {
  SampledPoints s;
  s.cloud->reserve(static_cast<size_t>(frame.width() / stride + 1) * static_cast<size_t>(frame.height() / stride + 1));
  for (int v = 0; v < frame.height(); v += stride) {
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < frame.width(); u += stride) {
      const cv::Vec3f& p = row[u];
      if (!(p[2] == p[2])) continue;
      s.cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
      s.pixel.emplace_back(u, v);
    }
  }
  return s;
}

bool Table::overTable(const Eigen::Vector3d& p) const {
  return cv::pointPolygonTest(hull, inPlane(p), false) >= 0;
}

Result<TableScene> findTable(const Frame& frame, const TabletopParams& params) {
  if (frame.fromLidar())
    return makeError("tabletop segmenter: needs an organized RGB-D frame, " + frame.source +
                     " is a LiDAR scan; give object masks with --masks");
  TableScene scene;
  scene.points = samplePoints(frame, std::max(1, params.sampleStride));
  const Cloud::Ptr& points = scene.points.cloud;
  if (points->size() < 200) return makeError("tabletop segmenter: too few 3D points in " + frame.source);
  pcl::Indices inliers;
  // RANSAC scores its hypotheses on every 4th sampled point, and the winner is refit to all: the
  // table is by far the largest plane in view, and it costs a quarter.
  constexpr int kRansacEvery = 4;
  auto plane = preprocess::fitSupportPlane(points, params.planeDistanceM, inliers, 100, kRansacEvery);
  if (!plane) return makeError("tabletop segmenter: found no supporting plane (table) in " + frame.source);
  Table& t = scene.table;
  t.plane = *plane;
  const Eigen::Vector3d n = plane->head<3>();
  t.e1 = n.unitOrthogonal();
  t.e2 = n.cross(t.e1);
  t.origin = -(*plane)[3] * n;
  std::vector<cv::Point2f> flat;
  flat.reserve(inliers.size());
  for (int i : inliers) {
    const auto& p = (*points)[static_cast<size_t>(i)];
    flat.push_back(t.inPlane(Eigen::Vector3d(p.x, p.y, p.z)));
  }
  if (flat.size() >= 3) cv::convexHull(flat, t.hull);
  if (t.hull.size() < 3) return makeError("tabletop segmenter: the table plane has no extent");
  return scene;
}

namespace {
cv::Mat growLabels(const Frame& frame, const cv::Mat& grid, int stride, const Table& table,
                   const TabletopParams& params) {
  cv::Mat labels(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  const double a = table.plane[0], b = table.plane[1], c = table.plane[2], d = table.plane[3];
  for (int v = 0; v < frame.height(); ++v) {
    const int* cells = grid.ptr<int>(v - v % stride);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    int* out = labels.ptr<int>(v);
    for (int u = 0; u < frame.width(); ++u) {
      const int k = cells[u - u % stride];
      if (k == 0 || !(p[u][2] <= params.maxDepthM)) continue;  // also false for NaN
      const double height = a * p[u][0] + b * p[u][1] + c * p[u][2] + d;
      if (height >= params.minHeightM && height <= params.maxHeightM) out[u] = k;
    }
  }
  return labels;
}
}  // namespace

Segmentation labelObjects(const Frame& frame, std::vector<std::vector<cv::Point>> clusters,
                          const Table& table, const TabletopParams& params, const ObjectNaming& naming) {
  if (static_cast<int>(clusters.size()) > params.maxObjects) clusters.resize(static_cast<size_t>(params.maxObjects));
  std::vector<std::pair<double, size_t>> order;
  for (size_t k = 0; k < clusters.size(); ++k) {
    double sum = 0;
    for (const auto& px : clusters[k]) sum += px.x;
    order.emplace_back(sum / static_cast<double>(clusters[k].size()), k);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Segmentation out;
  out.tablePlaneCamera = table.plane;
  cv::Mat grid(frame.height(), frame.width(), CV_32S, cv::Scalar(0));  // labels at sampled pixels
  for (size_t k = 0; k < order.size(); ++k) {
    ObjectInfo info = naming.infoFor(static_cast<int>(k) + 1);
    info.label = static_cast<int>(k) + 1;
    out.objects.push_back(info);
    for (const auto& px : clusters[order[k].second]) grid.at<int>(px) = info.label;
  }
  out.labels = growLabels(frame, grid, std::max(1, params.sampleStride), table, params);
  return out;
}

}  // namespace gw::segmentation::tabletop_detail
