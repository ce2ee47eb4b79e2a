// The table under a tabletop scene: sampled points, RANSAC support plane, its hull, and the
// growth of grid labels back to full resolution (shared by both tabletop segmenters).
#include "segmentation/tabletop_table.h"

#include "preprocess/preprocess.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <limits>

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

std::vector<cv::Point2f> hullCandidates(const std::vector<cv::Point2f>& points) {
  if (points.size() < 64) return points;
  // The extreme points in the directions 0, 45, ..., 315 degrees, in that (counter-clockwise) order.
  std::array<size_t, 8> extreme{};
  std::array<double, 8> best;
  best.fill(-std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < points.size(); ++i) {
    const double x = points[i].x, y = points[i].y;
    const double along[8] = {x, x + y, y, y - x, -x, -x - y, -y, x - y};
    for (size_t k = 0; k < 8; ++k)
      if (along[k] > best[k]) best[k] = along[k], extreme[k] = i;
  }
  std::vector<cv::Point2d> corner;
  for (size_t k = 0; k < 8; ++k) {
    const cv::Point2d c(points[extreme[k]].x, points[extreme[k]].y);
    if (corner.empty() || c != corner.back()) corner.push_back(c);
  }
  while (corner.size() > 1 && corner.front() == corner.back()) corner.pop_back();
  if (corner.size() < 3) return points;
  // Edge k from corner k to k + 1: p is strictly inside when ex (py - ay) - ey (px - ax) > 0 for
  // every edge. A margin far above the rounding of these products (the coordinates are metres)
  // keeps every point on or near an edge.
  constexpr double kMargin = 1e-9;
  struct Edge {
    double ex, ey, c;
  };
  std::vector<Edge> edges;
  for (size_t k = 0; k < corner.size(); ++k) {
    const cv::Point2d& a = corner[k];
    const cv::Point2d& b = corner[(k + 1) % corner.size()];
    const double ex = b.x - a.x, ey = b.y - a.y;
    edges.push_back({ex, ey, ex * a.y - ey * a.x + kMargin});
  }
  std::vector<cv::Point2f> out;
  for (const cv::Point2f& p : points) {
    const double x = p.x, y = p.y;
    bool inside = true;
    for (const Edge& e : edges) inside = inside && e.ex * y - e.ey * x > e.c;
    if (!inside) out.push_back(p);
  }
  return out;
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
  // The hull of the points that can lie on it: the same hull, without sorting the table's
  // interior (cv::convexHull sorts all the points it is given).
  if (flat.size() >= 3) cv::convexHull(hullCandidates(flat), t.hull);
  if (t.hull.size() < 3) return makeError("tabletop segmenter: the table plane has no extent");
  return scene;
}

namespace {
// `grid` holds a label per sampled pixel (cell (x, y) for pixel (x stride, y stride)); each
// labelled cell's pixels take its label where their points lie in the object band. Cells without
// a label (most of the frame) are skipped whole.
cv::Mat growLabels(const Frame& frame, const cv::Mat& grid, int stride, const Table& table,
                   const TabletopParams& params) {
  cv::Mat labels(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  const double a = table.plane[0], b = table.plane[1], c = table.plane[2], d = table.plane[3];
  for (int v = 0; v < frame.height(); ++v) {
    const int* cells = grid.ptr<int>(v / stride);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    int* out = labels.ptr<int>(v);
    for (int x = 0; x < grid.cols; ++x) {
      const int k = cells[x];
      if (k == 0) continue;
      for (int u = x * stride; u < std::min(frame.width(), x * stride + stride); ++u) {
        if (!(p[u][2] <= params.maxDepthM)) continue;  // also false for NaN
        const double height = a * p[u][0] + b * p[u][1] + c * p[u][2] + d;
        if (height >= params.minHeightM && height <= params.maxHeightM) out[u] = k;
      }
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
  // Labels at the sampled pixels, one cell per sampled pixel (a pixel off the sampling grid,
  // which no segmenter gives, would have no cell and is left out).
  const int stride = std::max(1, params.sampleStride);
  cv::Mat grid((frame.height() + stride - 1) / stride, (frame.width() + stride - 1) / stride, CV_32S, cv::Scalar(0));
  for (size_t k = 0; k < order.size(); ++k) {
    ObjectInfo info = naming.infoFor(static_cast<int>(k) + 1);
    info.label = static_cast<int>(k) + 1;
    out.objects.push_back(info);
    for (const auto& px : clusters[order[k].second])
      if (px.x % stride == 0 && px.y % stride == 0 && px.x >= 0 && px.y >= 0 && px.x < frame.width() &&
          px.y < frame.height())
        grid.at<int>(px.y / stride, px.x / stride) = info.label;
  }
  out.labels = growLabels(frame, grid, stride, table, params);
  return out;
}

}  // namespace gw::segmentation::tabletop_detail
