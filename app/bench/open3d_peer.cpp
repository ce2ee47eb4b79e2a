// The Open3D 0.16 peer for `bench perceive` (built only when Open3D is found): the library's own
// calls for the job, one OpenMP thread, on the same frame as Groundwork.
#include "bench/peer.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Logging.h>
#include <omp.h>

#include <map>

namespace gw::bench {
namespace {

class Open3dPeer : public PeerPipeline {
 public:
  Open3dPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM) : params_(params), leafM_(leafM) {
    omp_set_num_threads(1);
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
    const int stride = std::max(1, params.sampleStride);
    for (int v = 0; v < frame.height(); ++v)
      for (int u = 0; u < frame.width(); ++u)
        if (frame.hasPoint(u, v)) {
          all_.points_.push_back(frame.pointCamera(u, v));
          if (u % stride == 0 && v % stride == 0) sampled_.points_.push_back(frame.pointCamera(u, v));
        }
  }

  std::vector<PeerStage> stages() override {
    return {
        {"SegmentPlane", "segmentation",
         [this] {
           auto [plane, inliers] = sampled_.SegmentPlane(params_.planeDistanceM, 3, 300);
           plane /= plane.head<3>().norm();
           if (plane[3] < 0) plane = -plane;  // normal towards the camera
           plane_ = plane;
         }},
        {"ClusterDBSCAN", "segmentation",
         [this] {
           open3d::geometry::PointCloud above;
           for (const auto& p : sampled_.points_) {
             const double h = plane_.head<3>().dot(p) + plane_[3];
             if (h >= params_.minHeightM && h <= params_.maxHeightM && p.z() <= params_.maxDepthM)
               above.points_.push_back(p);
           }
           const std::vector<int> labels = above.ClusterDBSCAN(params_.clusterToleranceM, 10);
           std::map<int, std::pair<Eigen::Vector3d, size_t>> sums;
           for (size_t i = 0; i < labels.size(); ++i) {
             if (labels[i] < 0) continue;
             auto& s = sums.try_emplace(labels[i], Eigen::Vector3d::Zero(), 0).first->second;
             s.first += above.points_[i];
             ++s.second;
           }
           const int stride = std::max(1, params_.sampleStride);
           const size_t minPoints = static_cast<size_t>(std::max(10, params_.minClusterPoints / (stride * stride)));
           centroids_.clear();
           for (const auto& [label, s] : sums)
             if (s.second >= minPoints) centroids_.push_back(s.first / static_cast<double>(s.second));
         }},
        {"VoxelDownSample", "cloud", [this] { voxels_ = all_.VoxelDownSample(leafM_); }},
        {"RemoveStatisticalOutliers", "cloud",
         [this] { cloud_ = std::get<0>(voxels_->RemoveStatisticalOutliers(8, 1.0)); }},
    };
  }
  std::vector<Eigen::Vector3d> objectCentroids() const override { return centroids_; }
  size_t cloudPoints() const override { return cloud_ ? cloud_->points_.size() : 0; }

 private:
  segmentation::TabletopParams params_;
  double leafM_;
  open3d::geometry::PointCloud all_, sampled_;
  Eigen::Vector4d plane_ = Eigen::Vector4d::Zero();
  std::shared_ptr<open3d::geometry::PointCloud> voxels_, cloud_;
  std::vector<Eigen::Vector3d> centroids_;
};

}  // namespace

std::unique_ptr<PeerPipeline> makeOpen3dPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM) {
  return std::make_unique<Open3dPeer>(frame, params, leafM);
}

}  // namespace gw::bench
