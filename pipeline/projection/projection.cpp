#include "projection/projection.h"

#include <cmath>
#include <limits>

namespace gw::projection {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool finitePoint(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// The pixel a camera-frame point lands on, or false when it is behind the camera or outside.
bool pixelOf(const Eigen::Vector3d& p, const Intrinsics& K, double& u, double& v, int& col,
             int& row) {
  if (!(p.z() > kMinProjectionDepthM)) return false;
  u = K.fx * p.x() / p.z() + K.cx;
  v = K.fy * p.y() / p.z() + K.cy;
  const double ru = std::round(u), rv = std::round(v);
  if (!(ru >= 0 && ru < K.width && rv >= 0 && rv < K.height)) return false;  // NaN-safe
  col = static_cast<int>(ru);
  row = static_cast<int>(rv);
  return true;
}

}  // namespace

std::vector<ProjectedPoint> projectPoints(const std::vector<Eigen::Vector3f>& scan,
                                          const Eigen::Affine3d& scanToCamera,
                                          const Intrinsics& K) {
  std::vector<ProjectedPoint> out;
  if (!K.valid()) return out;
  for (size_t i = 0; i < scan.size(); ++i) {
    if (!finitePoint(scan[i])) continue;
    const Eigen::Vector3d p = scanToCamera * scan[i].cast<double>();
    double u, v;
    int col, row;
    if (pixelOf(p, K, u, v, col, row)) out.push_back({static_cast<int>(i), u, v, p.z()});
  }
  return out;
}

std::vector<Eigen::Vector3f> transformPoints(const std::vector<Eigen::Vector3f>& scan,
                                             const Eigen::Affine3d& scanToCamera) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.size());
  for (const auto& p : scan) {
    if (!finitePoint(p)) {
      out.emplace_back(kNaN, kNaN, kNaN);
      continue;
    }
    out.push_back((scanToCamera * p.cast<double>()).cast<float>());
  }
  return out;
}

int registerCameraPoints(Frame& frame, std::vector<Eigen::Vector3f> cameraPoints) {
  const Intrinsics& K = frame.K;
  frame.xyz = cv::Mat(K.height, K.width, CV_32FC3, cv::Scalar::all(kNaN));
  frame.lidarIndex = cv::Mat(K.height, K.width, CV_32S, cv::Scalar(-1));
  int filled = 0;
  if (K.valid()) {
    for (size_t i = 0; i < cameraPoints.size(); ++i) {
      const Eigen::Vector3f& pf = cameraPoints[i];
      if (!finitePoint(pf)) continue;
      double u, v;
      int col, row;
      if (!pixelOf(pf.cast<double>(), K, u, v, col, row)) continue;
      cv::Vec3f& cell = frame.xyz.at<cv::Vec3f>(row, col);
      if (std::isnan(cell[2]))
        ++filled;
      else if (cell[2] <= pf.z())
        continue;  // keep the nearest: the one the camera sees
      cell = cv::Vec3f(pf.x(), pf.y(), pf.z());
      frame.lidarIndex.at<int>(row, col) = static_cast<int>(i);
    }
  }
  frame.lidarCamera = std::move(cameraPoints);
  return filled;
}

cv::Mat backProjectDepth(const cv::Mat& depthM, const Intrinsics& K) {
  CV_Assert(depthM.type() == CV_32FC1);
  cv::Mat xyz(depthM.size(), CV_32FC3, cv::Scalar::all(kNaN));
  for (int v = 0; v < depthM.rows; ++v) {
    const float* d = depthM.ptr<float>(v);
    cv::Vec3f* out = xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < depthM.cols; ++u) {
      const float z = d[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = K.backProject(u, v, z);
      out[u] = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), z);
    }
  }
  return xyz;
}

}  // namespace gw::projection
