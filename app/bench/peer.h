// The peer pipelines that `groundwork bench perceive` runs beside Groundwork's on the same frame:
// named stages in order (each timed by the bench), the objects each found (3D centroids, camera
// frame) and the size of its exported cloud. PCL's unorganized pipeline is always built; the
// Open3D peer only when Open3D was found at configure time (GW_HAVE_OPEN3D).
#pragma once

#include "core/frame.h"
#include "segmentation/segmentation.h"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gw::bench {

struct PeerStage {
  std::string name;   // e.g. "VoxelDownSample"
  std::string group;  // the Groundwork stage it stands for: "segmentation" or "cloud"
  std::function<void()> run;
};

class PeerPipeline {
 public:
  virtual ~PeerPipeline() = default;
  virtual std::vector<PeerStage> stages() = 0;
  // After the stages ran: what they found.
  virtual std::vector<Eigen::Vector3d> objectCentroids() const = 0;
  virtual size_t cloudPoints() const = 0;
};

// The same job in PCL's unorganized style, today's approach before the organized segmenter:
// EuclideanTabletopSegmenter (k-d tree clusters), PCL VoxelGrid, StatisticalOutlierRemoval.
std::unique_ptr<PeerPipeline> makePclPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM);

// What an Open3D 0.16 user writes for the job: VoxelDownSample and RemoveStatisticalOutliers
// for the cloud; SegmentPlane, the points above the plane, ClusterDBSCAN for the objects, on the
// same sampled points as the tabletop segmenter. One OpenMP thread.
std::unique_ptr<PeerPipeline> makeOpen3dPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM);

// The 3D centroid (camera frame) of each object's mask.
std::vector<Eigen::Vector3d> maskCentroids3d(const Frame& frame, const segmentation::Segmentation& segmentation);

}  // namespace gw::bench
