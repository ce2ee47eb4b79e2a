// 2D prompt synthesis (docs/architecture.md step 5): per object mask the centroid c_k, the 4 valid 3D points
// nearest to it in the image, and the most confident of them p*_k, drawn as a red marker labelled
// with the object's name and its robot-base position. Also renders the confidence heatmap.
#pragma once

#include "confidence/confidence.h"
#include "core/frame.h"
#include "segmentation/segmentation.h"

#include <array>
#include <string>
#include <vector>

namespace gw::markers {

struct MarkerCandidate {
  cv::Point px;
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double confidence = 0;
  std::array<double, 4> entropy{};
  double distancePx = 0;  // from the mask centroid
};

struct ObjectMarker {
  segmentation::ObjectInfo object;
  int maskPixels = 0;
  cv::Point2d centroid;
  std::vector<MarkerCandidate> candidates;  // nearest first
  int best = -1;                            // index of p*_k in candidates; -1: no valid 3D point
  bool operatorCorrected = false;

  bool hasMarker() const { return best >= 0; }
  const MarkerCandidate& marker() const { return candidates[static_cast<size_t>(best)]; }
};

constexpr int kMarkerCandidates = 4;

std::vector<ObjectMarker> synthesizeMarkers(const Frame& frame, const segmentation::Segmentation& segmentation,
                                            const confidence::ConfidenceMap& confidence,
                                            int candidates = kMarkerCandidates);

// The operator moved an object's marker to `pixel`: take the `candidates` valid points nearest to
// it (inside the object's mask when the pixel is in it, anywhere otherwise), keep the most
// confident, and mark the object as operator-corrected.
ObjectMarker repickMarker(const Frame& frame, const segmentation::Segmentation& segmentation,
                          const confidence::ConfidenceMap& confidence, const ObjectMarker& marker,
                          cv::Point pixel, int candidates = kMarkerCandidates);

// "mug [0.12, -0.05, 0.43]": name and robot-base metres with 2 decimals.
std::string markerLabel(const ObjectMarker& marker);

// The colour image with a red marker and a label per object; labels are placed so that no two
// overlap and none leaves the image (a thin leader line ties each to its marker). `labelBoxes`,
// when given, receives where each label went (one per marker with a point).
cv::Mat renderAnnotatedImage(const Frame& frame, const std::vector<ObjectMarker>& markers,
                             std::vector<cv::Rect>* labelBoxes = nullptr);

// The confidence map as a colour heatmap over a dimmed grey image, with a colour bar on the right
// (0 at the bottom, 1 at the top). Pixels with no 3D point stay grey.
cv::Mat renderConfidenceHeatmap(const Frame& frame, const confidence::ConfidenceMap& confidence);

}  // namespace gw::markers
