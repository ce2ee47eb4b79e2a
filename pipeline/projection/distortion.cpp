// Lens distortion through OpenCV's calib3d: cv::projectPoints for the forward model,
// cv::undistortPoints (with an explicit termination criterion) for its inverse, and
// initUndistortRectifyMap + remap for whole images.
#include "projection/distortion.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace gw::projection {
namespace {

cv::Matx33d cameraMatrix(const Intrinsics& K) { return {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1}; }

cv::Mat coefficients(const Intrinsics& K) { return cv::Mat(K.distortion, true).reshape(1, 1); }

}  // namespace

Status setDistortion(Intrinsics& K, const std::string& modelName, const std::vector<double>& coefficients,
                     const std::string& what) {
  for (size_t i = 0; i < coefficients.size(); ++i)
    if (!std::isfinite(coefficients[i]))
      return makeError(what + ": distortion coefficient " + std::to_string(i) + " is not finite");
  bool allZero = true;
  for (double d : coefficients) allZero = allZero && d == 0;
  if (modelName.empty() || modelName == "none") {
    if (!allZero)
      return makeError(what + ": distortion coefficients are given but no distortion_model names them");
    K.distortionModel = DistortionModel::None;
    K.distortion.clear();
    return {};
  }
  size_t expected = 0;
  if (modelName == "plumb_bob") K.distortionModel = DistortionModel::PlumbBob, expected = 5;
  else if (modelName == "rational_polynomial") K.distortionModel = DistortionModel::RationalPolynomial, expected = 8;
  else
    return makeError(what + ": distortion_model '" + modelName +
                     "' is not supported (expected plumb_bob or rational_polynomial)");
  if (coefficients.size() != expected)
    return makeError(what + ": distortion_model " + modelName + " needs " + std::to_string(expected) +
                     " coefficients, got " + std::to_string(coefficients.size()));
  K.distortion = coefficients;
  return {};
}

Eigen::Vector2d projectDistorted(const Intrinsics& K, const Eigen::Vector3d& pCamera) {
  if (!K.distorted()) return K.project(pCamera);
  std::vector<cv::Point3d> in{{pCamera.x(), pCamera.y(), pCamera.z()}};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cameraMatrix(K), coefficients(K), out);
  return {out[0].x, out[0].y};
}

Eigen::Vector2d undistortPixel(const Intrinsics& K, double u, double v) {
  if (!K.distorted()) return {u, v};
  std::vector<cv::Point2d> in{{u, v}}, out;
  cv::undistortPoints(in, out, cameraMatrix(K), coefficients(K), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  // OpenCV's fixed-point iteration converges slowly where a strong lens folds the image edge;
  // Newton steps on the forward model finish it (a few at most).
  const Eigen::Vector2d target(u, v);
  Eigen::Vector2d x(out[0].x, out[0].y);
  auto raw = [&](const Eigen::Vector2d& m) { return projectDistorted(K, Eigen::Vector3d(m.x(), m.y(), 1)); };
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d f = raw(x) - target;
    if (!f.allFinite() || f.norm() < 1e-9) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (raw(x + Eigen::Vector2d(h, 0)) - raw(x)) / h;
    J.col(1) = (raw(x + Eigen::Vector2d(0, h)) - raw(x)) / h;
    if (std::abs(J.determinant()) < 1e-12) break;
    x -= J.inverse() * f;
  }
  return {K.fx * x.x() + K.cx, K.fy * x.y() + K.cy};
}

Eigen::Vector3d backProjectDistorted(const Intrinsics& K, double u, double v, double z) {
  const Eigen::Vector2d p = undistortPixel(K, u, v);
  return K.backProject(p.x(), p.y(), z);
}

void undistortImages(cv::Mat& bgr, cv::Mat* depthM, Intrinsics& K) {
  if (!K.distorted()) return;
  const cv::Matx33d M = cameraMatrix(K);
  cv::Mat mapU, mapV;
  cv::initUndistortRectifyMap(M, coefficients(K), cv::noArray(), M, bgr.size(), CV_32FC1, mapU, mapV);
  cv::Mat undistorted;
  cv::remap(bgr, undistorted, mapU, mapV, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  bgr = undistorted;
  if (depthM && !depthM->empty()) {
    cv::Mat depth;
    cv::remap(*depthM, depth, mapU, mapV, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
              cv::Scalar::all(std::numeric_limits<double>::quiet_NaN()));
    *depthM = depth;
  }
  K.distortionModel = DistortionModel::None;
  K.distortion.clear();
}

}  // namespace gw::projection
