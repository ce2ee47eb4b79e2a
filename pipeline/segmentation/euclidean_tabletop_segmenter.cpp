// The classic unorganized PCL tabletop pipeline, kept as the reference that `bench perceive`
// compares the organized segmenter against: RANSAC plane for the table, the points above it inside
// the prism over the table's convex hull (PCL), Euclidean clusters from a k-d tree, masks back in
// the image. Work is done on every `sampleStride`-th pixel.
#include "segmentation/segmentation.h"
#include "segmentation/tabletop_table.h"

#include "core/numbers.h"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>

#include <algorithm>

namespace gw::segmentation {
namespace {

using tabletop_detail::Cloud;
using tabletop_detail::SampledPoints;
using tabletop_detail::Table;

std::vector<std::vector<int>> clusterObjects(const SampledPoints& s, const pcl::PointIndices::Ptr& candidates,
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
  std::vector<std::vector<int>> clusters;
  for (const auto& f : found) clusters.emplace_back(f.indices.begin(), f.indices.end());
  return clusters;
}

Cloud::Ptr liftedHull(const Table& table) {
  auto hull = pcl::make_shared<Cloud>();
  for (const auto& q : table.hull) {
    const Eigen::Vector3d p = table.origin + table.e1 * q.x + table.e2 * q.y;
    hull->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                  static_cast<float>(p.z())));
  }
  return hull;
}

}  // namespace

EuclideanTabletopSegmenter::EuclideanTabletopSegmenter(TabletopParams params, ObjectNaming naming)
    : params_(params), naming_(std::move(naming)) {}

Result<Segmentation> EuclideanTabletopSegmenter::segment(const Frame& frame) {
  auto scene = tabletop_detail::findTable(frame, params_);
  if (!scene) return Error{scene.error()};
  const SampledPoints& s = scene->points;
  const Table& table = scene->table;

  pcl::PointIndices::Ptr above = pcl::make_shared<pcl::PointIndices>();
  pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
  prism.setInputCloud(s.cloud);
  prism.setInputPlanarHull(liftedHull(table));
  prism.setHeightLimits(params_.minHeightM, params_.maxHeightM);
  prism.segment(*above);
  auto& kept = above->indices;
  kept.erase(std::remove_if(kept.begin(), kept.end(),
                            [&](int i) { return (*s.cloud)[static_cast<size_t>(i)].z > params_.maxDepthM; }),
             kept.end());
  if (kept.empty())
    return makeError("tabletop segmenter: nothing stands on the table within " +
                     formatGeneral(params_.maxDepthM, 3) + " m of the camera in " + frame.source);

  std::vector<std::vector<int>> clusters = clusterObjects(s, above, params_);
  if (clusters.empty()) return makeError("tabletop segmenter: no object cluster is large enough");
  std::vector<std::vector<cv::Point>> pixels;
  for (const auto& c : clusters) {
    pixels.emplace_back();
    for (int i : c) pixels.back().push_back(s.pixel[static_cast<size_t>(i)]);
  }
  return tabletop_detail::labelObjects(frame, pixels, table, params_, naming_);
}

}  // namespace gw::segmentation
