#include "projection/overlay.h"
#include "core/numbers.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace gw::projection {

cv::Mat drawDepthOverlay(const cv::Mat& bgr, const std::vector<ProjectedPoint>& points,
                         int radiusPx) {
  cv::Mat out = bgr.clone();
  if (points.empty() || out.empty()) return out;
  // The colour range spans the 2nd to 98th depth percentile: a few far returns would otherwise
  // squeeze every nearby point into the same shade.
  std::vector<double> depths;
  depths.reserve(points.size());
  for (const auto& p : points) depths.push_back(p.depth);
  const auto at = [&](double q) {
    auto it = depths.begin() + static_cast<long>(q * double(depths.size() - 1));
    std::nth_element(depths.begin(), it, depths.end());
    return *it;
  };
  const double minDepth = at(0.02), span = std::max(at(0.98) - minDepth, 1e-6);

  // One 256-entry turbo lookup, indexed by normalised depth.
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);

  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return points[a].depth > points[b].depth; });
  for (size_t i : order) {
    const ProjectedPoint& p = points[i];
    const int level = std::clamp(static_cast<int>((p.depth - minDepth) / span * 255.0), 0, 255);
    const cv::Vec3b c = lut.at<cv::Vec3b>(0, level);
    cv::circle(out,
               cv::Point(static_cast<int>(std::lround(p.u)), static_cast<int>(std::lround(p.v))),
               radiusPx, cv::Scalar(c[0], c[1], c[2]), cv::FILLED, cv::LINE_AA);
  }
  return out;
}

std::string projectedPointsCsv(const std::vector<ProjectedPoint>& points) {
  std::string csv = "index,u,v,depth\n";
  csv.reserve(csv.size() + points.size() * 32);
  for (const auto& p : points) {
    csv += std::to_string(p.index) + ',' + formatFixed(p.u, 3) + ',' + formatFixed(p.v, 3) + ',' +
           formatFixed(p.depth, 4) + '\n';
  }
  return csv;
}

}  // namespace gw::projection
