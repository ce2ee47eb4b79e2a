// Confidence for LiDAR frames: neighbourhoods are the k nearest scan points (a nanoflann k-d
// tree over the points as they are, no copy) rather than a pixel window, because a projected scan
// is far too sparse for windows in the image.
#include "confidence/terms.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

namespace gw::confidence::detail {
namespace {

constexpr double kTrackGateM = 0.5;  // a nearest neighbour farther than this is another point
// Points per k-d tree leaf: for 16 neighbours among 10^5 points larger leaves than nanoflann's
// usual 10 build faster and search as fast (fewer nodes, each leaf a short linear scan).
// Measured on worldgen's 128,000-point scan: 24 scores it about 10% faster than 10.
constexpr int kLeafSize = 24;

struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                                 PointsAdaptor, 3, std::uint32_t>;

// A scan and its tree; the tree refers to the adaptor and the points, so both live here.
struct IndexedScan {
  std::vector<Eigen::Vector3f> points;
  PointsAdaptor adaptor{&points};
  std::unique_ptr<Tree> tree;

  explicit IndexedScan(std::vector<Eigen::Vector3f> p) : points(std::move(p)) {
    if (!points.empty()) tree = std::make_unique<Tree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  }
  IndexedScan(const IndexedScan&) = delete;
  IndexedScan& operator=(const IndexedScan&) = delete;
};

std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& transform) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(points.size());
  const Eigen::Isometry3f t = transform.cast<float>();
  for (const auto& p : points) out.push_back(t * p);
  return out;
}

double temporalTerm(const Eigen::Vector3d& start, const std::vector<std::unique_ptr<IndexedScan>>& previous,
                    const ConfidenceParams& params) {
  if (previous.empty()) return 0.0;
  Eigen::Vector3d current = start;
  double travelled = 0;
  int steps = 0;
  for (size_t j = previous.size(); j-- > 0;) {
    const float query[3] = {static_cast<float>(current.x()), static_cast<float>(current.y()),
                            static_cast<float>(current.z())};
    std::uint32_t index = 0;
    float dist2 = 0;
    if (previous[j]->tree->knnSearch(query, 1, &index, &dist2) < 1) break;
    if (std::sqrt(dist2) > kTrackGateM) break;
    const Eigen::Vector3d before = previous[j]->points[index].cast<double>();
    travelled += (current - before).norm();
    ++steps;
    current = before;
  }
  if (steps == 0) return kMaxEntropy;
  const double s = travelled / steps / params.motionScale;
  return entropyTerm(s / (s + 1.0));
}

}  // namespace

void computeConfidenceLidar(const Frame& frame, const segmentation::Segmentation& segmentation,
                            const std::vector<const Frame*>& history, const ConfidenceParams& params,
                            ConfidenceMap& map) {
  resetMap(frame, map);
  spatialEntropyInto(frame, segmentation, map.entropy[0]);
  const std::vector<Eigen::Vector3f>& points = frame.lidarCamera;
  if (points.empty()) {
    combineInto(map, params.weights);
    return;
  }
  const PointsAdaptor adaptor{&points};
  const Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));

  // The previous scans in the base frame, oldest first; a frame without a scan ends every track
  // there, so only the scans after the last empty one are kept.
  std::vector<std::unique_ptr<IndexedScan>> previous;
  for (const Frame* past : history) {
    if (past->lidarCamera.empty()) previous.clear();
    else previous.push_back(std::make_unique<IndexedScan>(transformed(past->lidarCamera, past->cameraToBase)));
  }

  const int k = std::max(1, std::min<int>(params.knn, static_cast<int>(points.size())));
  std::vector<std::uint32_t> indices(static_cast<size_t>(k));
  std::vector<float> dist2(static_cast<size_t>(k));
  for (int v = 0; v < frame.height(); ++v) {
    const int* drawn = frame.lidarIndex.ptr<int>(v);
    for (int u = 0; u < frame.width(); ++u) {
      if (drawn[u] < 0) continue;
      const Eigen::Vector3f& pf = points[static_cast<size_t>(drawn[u])];
      const Eigen::Vector3d point = pf.cast<double>();
      const int found = static_cast<int>(tree.knnSearch(pf.data(), static_cast<size_t>(k), indices.data(), dist2.data()));
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int i = 0; i < found; ++i) mean += points[indices[static_cast<size_t>(i)]].cast<double>();
      mean /= std::max(found, 1);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int i = 0; i < found; ++i) {
        const Eigen::Vector3d d = points[indices[static_cast<size_t>(i)]].cast<double>() - mean;
        cov += d * d.transpose();
      }
      cov /= std::max(found, 1);
      windowTerms(found, point - mean, cov, params, map.entropy[1].at<double>(v, u),
                  map.entropy[2].at<double>(v, u));
      map.entropy[3].at<double>(v, u) =
          temporalTerm(frame.cameraToBase * point, previous, params);
    }
  }
  combineInto(map, params.weights);
}

}  // namespace gw::confidence::detail
