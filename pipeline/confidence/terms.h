// Internal to the confidence stage: the parts shared by the fast and the reference computation
// (the spatial and temporal terms, the per-pixel combination).
#pragma once

#include "confidence/confidence.h"

namespace gw::confidence::detail {

constexpr double kMaxEntropy = 0.36787944117144233;  // e^-1 = max of -P log P

// H1 for every pixel that has a 3D point (NaN elsewhere).
cv::Mat spatialEntropy(const Frame& frame, const segmentation::Segmentation& segmentation);
// The same into `h1`, which already holds NaN wherever no value is written.
void spatialEntropyInto(const Frame& frame, const segmentation::Segmentation& segmentation, cv::Mat& h1);
// H4 for organized frames: each point tracked back through `history` by reprojection.
cv::Mat temporalEntropyOrganized(const Frame& frame, const std::vector<const Frame*>& history,
                                 const ConfidenceParams& params);
// H2 and H3 from a neighbourhood's point count, centred point and moments.
void windowTerms(double count, const Eigen::Vector3d& offset, const Eigen::Matrix3d& covariance,
                 const ConfidenceParams& params, double& h2, double& h3);
ConfidenceMap emptyMap(const Frame& frame);
// `map` made frame-size and all NaN, its buffers reused when they fit and no one else holds them.
void resetMap(const Frame& frame, ConfidenceMap& map);
// Fills map.confidence from map.entropy wherever a point exists.
void combineInto(ConfidenceMap& map, const ConfidenceWeights& weights);

// The whole map for a LiDAR frame: neighbourhoods are the k nearest scan points (kd-tree), the
// temporal term tracks each point to its nearest neighbour in the previous scans.
void computeConfidenceLidar(const Frame& frame, const segmentation::Segmentation& segmentation,
                            const std::vector<const Frame*>& history, const ConfidenceParams& params,
                            ConfidenceMap& map);

}  // namespace gw::confidence::detail
