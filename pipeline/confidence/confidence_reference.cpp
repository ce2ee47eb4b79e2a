// Reference confidence: the definitions of confidence.h computed the plain way, one window loop
// per pixel with a two-pass mean and covariance and an LDLT solve. Slow on purpose; it exists so
// the fast path can be checked against it (tests) and measured against it (bench).
#include "confidence/terms.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <vector>

namespace gw::confidence {

ConfidenceMap computeConfidenceReference(const Frame& frame, const segmentation::Segmentation& segmentation,
                                         const std::vector<const Frame*>& history,
                                         const ConfidenceParams& params) {
  using detail::kMaxEntropy;
  ConfidenceMap map = detail::emptyMap(frame);
  map.entropy[0] = detail::spatialEntropy(frame, segmentation);
  map.entropy[3] = detail::temporalEntropyOrganized(frame, history, params);
  const int r = params.windowRadius;
  std::vector<Eigen::Vector3d> window;
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v)) continue;
      window.clear();
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= frame.width() || vv >= frame.height()) continue;
          if (frame.hasPoint(uu, vv)) window.push_back(frame.pointCamera(uu, vv));
        }
      double& h2 = map.entropy[1].at<double>(v, u);
      double& h3 = map.entropy[2].at<double>(v, u);
      if (static_cast<int>(window.size()) < params.minNeighbours) {
        h2 = h3 = kMaxEntropy;
        continue;
      }
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : window) mean += p;
      mean /= static_cast<double>(window.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& p : window) cov += (p - mean) * (p - mean).transpose();
      cov /= static_cast<double>(window.size());
      h3 = entropyTerm(cov(2, 2) / params.depthVarianceMax);
      const Eigen::Matrix3d regularised =
          cov + params.covarianceRegularisation * Eigen::Matrix3d::Identity();
      const Eigen::Vector3d d = frame.pointCamera(u, v) - mean;
      const double quad = d.dot(regularised.ldlt().solve(d));
      h2 = entropyTerm(std::sqrt(std::max(quad, 0.0)) / params.mahalanobisMax);
    }
  }
  detail::combineInto(map, params.weights);
  return map;
}

}  // namespace gw::confidence
