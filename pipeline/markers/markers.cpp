#include "markers/markers.h"
#include "core/numbers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gw::markers {
namespace {

// Up to `count` pixels nearest to `centre` among those that have a confidence value, restricted
// to label `label` when label > 0. Keeps a small sorted list instead of sorting every pixel.
std::vector<MarkerCandidate> nearestCandidates(const Frame& frame, const cv::Mat& labels, int label,
                                               const confidence::ConfidenceMap& confidence,
                                               cv::Point2d centre, int count, cv::Rect area) {
  std::vector<MarkerCandidate> best;
  if (count <= 0) return best;
  auto closer = [](const MarkerCandidate& a, const MarkerCandidate& b) {
    if (a.distancePx != b.distancePx) return a.distancePx < b.distancePx;
    return std::make_pair(a.px.y, a.px.x) < std::make_pair(b.px.y, b.px.x);
  };
  area &= cv::Rect(0, 0, frame.width(), frame.height());
  for (int v = area.y; v < area.y + area.height; ++v) {
    const int* row = labels.ptr<int>(v);
    const double* c = confidence.confidence.ptr<double>(v);
    for (int u = area.x; u < area.x + area.width; ++u) {
      if ((label > 0 && row[u] != label) || std::isnan(c[u])) continue;
      MarkerCandidate m;
      m.px = cv::Point(u, v);
      m.distancePx = std::hypot(u - centre.x, v - centre.y);
      if (static_cast<int>(best.size()) == count && !closer(m, best.back())) continue;
      m.confidence = c[u];
      best.insert(std::upper_bound(best.begin(), best.end(), m, closer), m);
      if (static_cast<int>(best.size()) > count) best.pop_back();
    }
  }
  for (auto& m : best) {
    m.camera = frame.pointCamera(m.px.x, m.px.y);
    m.base = frame.cameraToBase * m.camera;
    for (size_t n = 0; n < 4; ++n) m.entropy[n] = confidence.entropy[n].at<double>(m.px);
  }
  return best;
}

int mostConfident(const std::vector<MarkerCandidate>& candidates) {
  int best = -1;
  for (size_t i = 0; i < candidates.size(); ++i)
    if (best < 0 || candidates[i].confidence > candidates[static_cast<size_t>(best)].confidence)
      best = static_cast<int>(i);  // ties keep the nearer candidate
  return best;
}

}  // namespace

std::vector<ObjectMarker> synthesizeMarkers(const Frame& frame, const segmentation::Segmentation& segmentation,
                                            const confidence::ConfidenceMap& confidence, int candidates) {
  const segmentation::MaskStatistics masks = segmentation::maskStatistics(segmentation);
  std::vector<ObjectMarker> markers;
  for (size_t i = 0; i < segmentation.objects.size(); ++i) {
    ObjectMarker m;
    m.object = segmentation.objects[i];
    m.maskPixels = masks.pixels[i];
    m.centroid = masks.centroids[i];
    if (m.maskPixels > 0)
      m.candidates = nearestCandidates(frame, segmentation.labels, m.object.label, confidence,
                                       m.centroid, candidates, masks.boxes[i]);
    m.best = mostConfident(m.candidates);
    markers.push_back(std::move(m));
  }
  return markers;
}

ObjectMarker repickMarker(const Frame& frame, const segmentation::Segmentation& segmentation,
                          const confidence::ConfidenceMap& confidence, const ObjectMarker& marker,
                          cv::Point pixel, int candidates) {
  ObjectMarker out = marker;
  const bool inside = pixel.x >= 0 && pixel.y >= 0 && pixel.x < frame.width() &&
                      pixel.y < frame.height() &&
                      segmentation.labels.at<int>(pixel) == marker.object.label;
  out.candidates = nearestCandidates(frame, segmentation.labels, inside ? marker.object.label : 0,
                                     confidence, cv::Point2d(pixel.x, pixel.y), candidates,
                                     cv::Rect(0, 0, frame.width(), frame.height()));
  out.best = mostConfident(out.candidates);
  out.operatorCorrected = true;
  return out;
}

std::string markerLabel(const ObjectMarker& marker) {
  if (!marker.hasMarker()) return marker.object.name + " [no 3D point]";
  const Eigen::Vector3d& p = marker.marker().base;
  // Always '.', whatever the desktop's locale: the VLM reads these numbers off the image.
  return marker.object.name + " [" + formatFixed(p.x(), 2) + ", " + formatFixed(p.y(), 2) + ", " +
         formatFixed(p.z(), 2) + "]";
}

}  // namespace gw::markers
