// PCL's unorganized pipeline for `bench perceive`: the Euclidean tabletop segmenter, VoxelGrid
// and StatisticalOutlierRemoval on the frame's points (camera frame), as perception did before the
// organized segmenter and the flying-pixel filter.
#include "bench/peer.h"

#include "preprocess/preprocess.h"

#include <pcl/filters/voxel_grid.h>

namespace gw::bench {

namespace {

class PclPeer : public PeerPipeline {
 public:
  PclPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM)
      : frame_(frame), segmenter_(params), leafM_(leafM) {}

  std::vector<PeerStage> stages() override {
    return {
        {"EuclideanClusterExtraction", "segmentation",
         [this] {
           auto s = segmenter_.segment(frame_);
           if (s) segmentation_ = std::move(*s);
         }},
        {"VoxelGrid", "cloud",
         [this] {
           auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
           for (int v = 0; v < frame_.height(); ++v)
             for (int u = 0; u < frame_.width(); ++u)
               if (frame_.hasPoint(u, v)) {
                 const cv::Vec3f& p = frame_.xyz.at<cv::Vec3f>(v, u);
                 points->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
               }
           pcl::VoxelGrid<pcl::PointXYZ> grid;
           const float leaf = static_cast<float>(leafM_);
           grid.setInputCloud(points);
           grid.setLeafSize(leaf, leaf, leaf);
           voxels_ = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
           grid.filter(*voxels_);
         }},
        {"StatisticalOutlierRemoval", "cloud", [this] { cloud_ = preprocess::removeStatisticalOutliers(voxels_); }},
    };
  }
  std::vector<Eigen::Vector3d> objectCentroids() const override { return maskCentroids3d(frame_, segmentation_); }
  size_t cloudPoints() const override { return cloud_ ? cloud_->size() : 0; }

 private:
  const Frame& frame_;
  segmentation::EuclideanTabletopSegmenter segmenter_;
  double leafM_;
  segmentation::Segmentation segmentation_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels_, cloud_;
};

}  // namespace

std::unique_ptr<PeerPipeline> makePclPeer(const Frame& frame, const segmentation::TabletopParams& params, double leafM) {
  return std::make_unique<PclPeer>(frame, params, leafM);
}

}  // namespace gw::bench
