#include "segmentation/segmentation.h"

#include <algorithm>
#include <climits>
#include <limits>

namespace gw::segmentation {

ObjectInfo ObjectNaming::infoFor(int label) const {
  for (const auto& o : known)
    if (o.label == label) return o;
  return ObjectInfo{label, "object_" + std::to_string(label), false};
}

MaskStatistics maskStatistics(const Segmentation& segmentation) {
  const size_t n = segmentation.objects.size();
  std::vector<double> su(n, 0), sv(n, 0);
  std::vector<int> minU(n, INT_MAX), minV(n, INT_MAX), maxU(n, -1), maxV(n, -1);
  MaskStatistics out;
  out.pixels.assign(n, 0);
  for (int v = 0; v < segmentation.labels.rows; ++v) {
    const int* row = segmentation.labels.ptr<int>(v);
    for (int u = 0; u < segmentation.labels.cols; ++u) {
      const int k = row[u];
      if (k <= 0 || static_cast<size_t>(k) > n) continue;
      const size_t i = static_cast<size_t>(k - 1);
      su[i] += u, sv[i] += v, ++out.pixels[i];
      minU[i] = std::min(minU[i], u), maxU[i] = std::max(maxU[i], u);
      minV[i] = std::min(minV[i], v), maxV[i] = std::max(maxV[i], v);
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < n; ++i) {
    const int c = out.pixels[i];
    out.centroids.push_back(c > 0 ? cv::Point2d(su[i] / c, sv[i] / c) : cv::Point2d(nan, nan));
    out.boxes.push_back(c > 0 ? cv::Rect(cv::Point(minU[i], minV[i]), cv::Point(maxU[i] + 1, maxV[i] + 1)) : cv::Rect());
  }
  return out;
}

std::vector<cv::Point2d> maskCentroids(const Segmentation& segmentation) {
  const size_t n = segmentation.objects.size();
  std::vector<double> su(n, 0), sv(n, 0), count(n, 0);
  for (int v = 0; v < segmentation.labels.rows; ++v) {
    const int* row = segmentation.labels.ptr<int>(v);
    for (int u = 0; u < segmentation.labels.cols; ++u) {
      const int k = row[u];
      if (k <= 0 || static_cast<size_t>(k) > n) continue;
      su[static_cast<size_t>(k - 1)] += u;
      sv[static_cast<size_t>(k - 1)] += v;
      count[static_cast<size_t>(k - 1)] += 1;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<cv::Point2d> centroids(n, cv::Point2d(nan, nan));
  for (size_t i = 0; i < n; ++i)
    if (count[i] > 0) centroids[i] = cv::Point2d(su[i] / count[i], sv[i] / count[i]);
  return centroids;
}

std::vector<int> maskPixelCounts(const Segmentation& segmentation) {
  std::vector<int> counts(segmentation.objects.size(), 0);
  for (int v = 0; v < segmentation.labels.rows; ++v) {
    const int* row = segmentation.labels.ptr<int>(v);
    for (int u = 0; u < segmentation.labels.cols; ++u)
      if (row[u] > 0 && static_cast<size_t>(row[u]) <= counts.size()) ++counts[static_cast<size_t>(row[u] - 1)];
  }
  return counts;
}

}  // namespace gw::segmentation
