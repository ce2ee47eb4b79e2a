#include "preprocess/preprocess.h"

#include <opencv2/imgproc.hpp>
#include <pcl/filters/statistical_outlier_removal.h>

#include <cmath>
#include <limits>

namespace gw::preprocess {

cv::Mat equalizeColour(const cv::Mat& bgr) {
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  std::vector<cv::Mat> channels;
  cv::split(ycrcb, channels);
  cv::equalizeHist(channels[0], channels[0]);
  cv::merge(channels, ycrcb);
  cv::Mat out;
  cv::cvtColor(ycrcb, out, cv::COLOR_YCrCb2BGR);
  return out;
}

namespace {
template <typename Reject>
int clearPoints(Frame& frame, Reject reject) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int removed = 0;
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v) || !reject(u, v)) continue;
      frame.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(nan, nan, nan);
      if (frame.fromLidar()) frame.lidarIndex.at<int>(v, u) = -1;
      ++removed;
    }
  return removed;
}
}  // namespace

int filterDepth(Frame& frame, double minZ, double maxZ) {
  return clearPoints(frame, [&](int u, int v) {
    const double z = frame.xyz.at<cv::Vec3f>(v, u)[2];
    return z < minZ || z > maxZ;
  });
}

int cropToBox(Frame& frame, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  return clearPoints(frame, [&](int u, int v) {
    const Eigen::Vector3d p = frame.pointBase(u, v);
    return (p.array() < min.array()).any() || (p.array() > max.array()).any();
  });
}

pcl::PointCloud<pcl::PointXYZ>::Ptr removeStatisticalOutliers(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int neighbours, double sigmas) {
  if (cloud->size() <= static_cast<size_t>(neighbours) * 2) return cloud;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(neighbours);
  sor.setStddevMulThresh(sigmas);
  auto kept = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  sor.filter(*kept);
  return kept;
}

}  // namespace gw::preprocess
