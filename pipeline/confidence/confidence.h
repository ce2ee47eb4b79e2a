// Per-point reliability C_i = exp(-sum_n lambda_n H_n(x_i)) with four entropy terms, each
// H = -P log P, P clamped to [0, 1] (docs/architecture.md step 4). Definitions used here:
//
//   H1 spatial   P1 = 1 / (1 + d2D), d2D = pixel distance from the centroid of the pixel's mask.
//                Pixels outside every mask have no spatial evidence: H1 = e^-1 (the maximum).
//   H2 geometric P2 = D_M / D_max, D_M the Mahalanobis distance of the point from the mean of its
//                neighbourhood under the neighbourhood's covariance (population covariance plus
//                `covarianceRegularisation` * I so flat patches stay invertible); D_max =
//                `mahalanobisMax` (4: beyond the 99.9% radius of a 3-D Gaussian).
//   H3 depth     P3 = sigma_z^2 / sigma_max, sigma_z^2 the variance of camera-frame z over the
//                neighbourhood, sigma_max = `depthVarianceMax` (4e-4 m^2, a 2 cm spread).
//   H4 temporal  S = (mean displacement, in the base frame, of the point tracked back through the
//                previous frames) / `motionScale`; P4 = S / (S + 1). 0 for a single frame; e^-1
//                when the point has no counterpart in the previous frame.
//
// Neighbourhoods: organized frames use the valid points of the (2r+1)^2 pixel window centred on
// the pixel (r = `windowRadius`, default 3), the point itself included; LiDAR frames use the k
// nearest scan points from a kd-tree (k = `knn`, default 16, the point itself included). With
// fewer than `minNeighbours` valid points, H2 = H3 = e^-1.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "segmentation/segmentation.h"

#include <array>
#include <string>
#include <vector>

namespace gw::confidence {

struct ConfidenceWeights {
  std::array<double, 4> lambda{1.0, 1.0, 1.0, 1.0};
  std::string preset = "default";
};

// "default" | "precision" | "dynamic" | "cluttered" | "l1,l2,l3,l4" (non-negative numbers).
Result<ConfidenceWeights> parseWeights(const std::string& text);

struct ConfidenceParams {
  ConfidenceWeights weights;
  int windowRadius = 3;
  int knn = 16;
  int minNeighbours = 5;
  double mahalanobisMax = 4.0;
  double depthVarianceMax = 4e-4;
  double covarianceRegularisation = 1e-6;
  double motionScale = 0.01;
};

struct ConfidenceMap {
  cv::Mat confidence;               // CV_64F, frame size, NaN where the pixel has no 3D point
  std::array<cv::Mat, 4> entropy;   // CV_64F H1..H4, NaN where no point
};

// H = -P log P with P clamped to [0, 1]; 0 at P = 0 and P = 1, e^-1 at P = e^-1.
double entropyTerm(double p);
double combineConfidence(const std::array<double, 4>& entropy, const ConfidenceWeights& weights);

// `history` holds the previous frames of the sequence, oldest first (empty for a single frame).
// The fast path: windowed sums by box filters (organized) or a kd-tree (LiDAR).
ConfidenceMap computeConfidence(const Frame& frame, const segmentation::Segmentation& segmentation,
                                const std::vector<const Frame*>& history,
                                const ConfidenceParams& params);

// The same, into `map`, reusing its buffers when the frame size is unchanged (for streams and
// benchmarks: fresh multi-megabyte maps per frame cost page faults).
void computeConfidenceInto(const Frame& frame, const segmentation::Segmentation& segmentation,
                           const std::vector<const Frame*>& history, const ConfidenceParams& params,
                           ConfidenceMap& map);

// The same definitions computed the plain way, a window loop per pixel: the benchmark's and the
// tests' reference. Organized frames only.
ConfidenceMap computeConfidenceReference(const Frame& frame, const segmentation::Segmentation& segmentation,
                                         const std::vector<const Frame*>& history,
                                         const ConfidenceParams& params);

// The temporal term's S before normalisation: for each point, the mean displacement (metres, base
// frame) of its track back through `history` by reprojection; 0 without history, -1 where the
// point has no counterpart in the previous frame, NaN where the pixel has no point.
cv::Mat meanDisplacement(const Frame& frame, const std::vector<const Frame*>& history);

double maxAbsDifference(const cv::Mat& a, const cv::Mat& b);  // NaN == NaN; NaN vs number = inf

}  // namespace gw::confidence
