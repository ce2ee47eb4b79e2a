#include "confidence/terms.h"
#include "core/numbers.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace gw::confidence {

double entropyTerm(double p) {
  if (!(p > 0.0)) return 0.0;  // also NaN
  if (p >= 1.0) return 0.0;
  return -p * std::log(p);
}

double combineConfidence(const std::array<double, 4>& entropy, const ConfidenceWeights& weights) {
  double sum = 0;
  for (int n = 0; n < 4; ++n) sum += weights.lambda[static_cast<size_t>(n)] * entropy[static_cast<size_t>(n)];
  return std::exp(-sum);
}

Result<ConfidenceWeights> parseWeights(const std::string& text) {
  ConfidenceWeights w;
  w.preset = text;
  if (text == "default") w.lambda = {1.0, 1.0, 1.0, 1.0};
  else if (text == "precision") w.lambda = {2.0, 2.0, 0.5, 0.5};   // trust position and shape
  else if (text == "dynamic") w.lambda = {0.5, 0.5, 0.5, 2.0};     // penalise motion
  else if (text == "cluttered") w.lambda = {0.5, 0.5, 2.0, 0.5};   // penalise depth noise
  else {
    std::stringstream in(text);
    std::string item;
    std::vector<double> values;
    while (std::getline(in, item, ',')) {
      const auto v = parseDouble(item);
      if (!v || *v < 0) return makeError("weights: '" + item + "' is not a non-negative number");
      values.push_back(*v);
    }
    if (values.size() != 4)
      return makeError("weights: expected a preset (default, precision, dynamic, cluttered) or "
                       "four numbers l1,l2,l3,l4, got '" + text + "'");
    for (size_t i = 0; i < 4; ++i) w.lambda[i] = values[i];
    w.preset = "custom";
  }
  return w;
}

double maxAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == CV_64F && b.type() == CV_64F);
  double worst = 0;
  for (int v = 0; v < a.rows; ++v) {
    const double* pa = a.ptr<double>(v);
    const double* pb = b.ptr<double>(v);
    for (int u = 0; u < a.cols; ++u) {
      const bool na = std::isnan(pa[u]), nb = std::isnan(pb[u]);
      if (na && nb) continue;
      if (na != nb) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, std::abs(pa[u] - pb[u]));
    }
  }
  return worst;
}

namespace detail {

ConfidenceMap emptyMap(const Frame& frame) {
  ConfidenceMap map;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  map.confidence = cv::Mat(frame.height(), frame.width(), CV_64F, cv::Scalar(nan));
  for (auto& h : map.entropy) h = cv::Mat(frame.height(), frame.width(), CV_64F, cv::Scalar(nan));
  return map;
}

void resetMap(const Frame& frame, ConfidenceMap& map) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto reset = [&](cv::Mat& m) {
    if (m.u && m.u->refcount > 1) m.release();
    m.create(frame.height(), frame.width(), CV_64F);
    m.setTo(cv::Scalar(nan));
  };
  reset(map.confidence);
  for (auto& h : map.entropy) reset(h);
}

cv::Mat spatialEntropy(const Frame& frame, const segmentation::Segmentation& segmentation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cv::Mat h1(frame.height(), frame.width(), CV_64F, cv::Scalar(nan));
  spatialEntropyInto(frame, segmentation, h1);
  return h1;
}

void spatialEntropyInto(const Frame& frame, const segmentation::Segmentation& segmentation, cv::Mat& h1) {
  const std::vector<cv::Point2d> centroids = segmentation::maskCentroids(segmentation);
  const bool haveLabels = !segmentation.labels.empty();
  for (int v = 0; v < frame.height(); ++v) {
    const cv::Vec3f* xyz = frame.xyz.ptr<cv::Vec3f>(v);
    const int* labels = haveLabels ? segmentation.labels.ptr<int>(v) : nullptr;
    double* out = h1.ptr<double>(v);
    for (int u = 0; u < frame.width(); ++u) {
      if (std::isnan(xyz[u][2])) continue;
      const int k = labels ? labels[u] : 0;
      if (k <= 0 || static_cast<size_t>(k) > centroids.size()) {
        out[u] = kMaxEntropy;
        continue;
      }
      const cv::Point2d& c = centroids[static_cast<size_t>(k - 1)];
      const double d = std::hypot(u - c.x, v - c.y);
      out[u] = entropyTerm(1.0 / (1.0 + d));
    }
  }
}

cv::Mat temporalEntropyOrganized(const Frame& frame, const std::vector<const Frame*>& history,
                                 const ConfidenceParams& params) {
  cv::Mat h4 = meanDisplacement(frame, history);
  for (int v = 0; v < h4.rows; ++v) {
    double* row = h4.ptr<double>(v);
    for (int u = 0; u < h4.cols; ++u) {
      if (std::isnan(row[u])) continue;
      if (row[u] < 0) {
        row[u] = kMaxEntropy;  // no counterpart in the previous frame
        continue;
      }
      const double s = row[u] / params.motionScale;
      row[u] = entropyTerm(s / (s + 1.0));
    }
  }
  return h4;
}

}  // namespace detail

cv::Mat meanDisplacement(const Frame& frame, const std::vector<const Frame*>& history) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cv::Mat out(frame.height(), frame.width(), CV_64F, cv::Scalar(nan));
  std::vector<Eigen::Isometry3d> baseToCamera;
  for (const Frame* f : history) baseToCamera.push_back(f->cameraToBase.inverse());
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v)) continue;
      Eigen::Vector3d current = frame.pointBase(u, v);
      double travelled = 0;
      int steps = 0;
      for (size_t j = history.size(); j-- > 0;) {
        const Frame& previous = *history[j];
        const Eigen::Vector3d inCamera = baseToCamera[j] * current;
        if (inCamera.z() <= 1e-6) break;
        const Eigen::Vector2d px = previous.K.project(inCamera);
        const int pu = static_cast<int>(std::lround(px.x()));
        const int pv = static_cast<int>(std::lround(px.y()));
        if (pu < 0 || pv < 0 || pu >= previous.width() || pv >= previous.height()) break;
        if (!previous.hasPoint(pu, pv)) break;
        const Eigen::Vector3d before = previous.pointBase(pu, pv);
        travelled += (current - before).norm();
        ++steps;
        current = before;
      }
      out.at<double>(v, u) = history.empty() ? 0.0 : steps == 0 ? -1.0 : travelled / steps;
    }
  }
  return out;
}

namespace detail {

void windowTerms(double count, const Eigen::Vector3d& offset, const Eigen::Matrix3d& covariance,
                 const ConfidenceParams& params, double& h2, double& h3) {
  if (count < params.minNeighbours) {
    h2 = h3 = kMaxEntropy;
    return;
  }
  const double varZ = std::max(covariance(2, 2), 0.0);
  h3 = entropyTerm(varZ / params.depthVarianceMax);
  // Closed-form inverse of the regularised symmetric 3x3 covariance.
  const double r = params.covarianceRegularisation;
  const double a = covariance(0, 0) + r, b = covariance(0, 1), c = covariance(0, 2);
  const double d = covariance(1, 1) + r, e = covariance(1, 2), f = covariance(2, 2) + r;
  const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
  const double det = a * A + b * B + c * C;
  if (!(det > 0)) {
    h2 = kMaxEntropy;
    return;
  }
  const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
  const double x = offset.x(), y = offset.y(), z = offset.z();
  const double quad = (A * x * x + D * y * y + F * z * z + 2.0 * (B * x * y + C * x * z + E * y * z)) / det;
  const double mahalanobis = std::sqrt(std::max(quad, 0.0));
  h2 = entropyTerm(mahalanobis / params.mahalanobisMax);
}

void combineInto(ConfidenceMap& map, const ConfidenceWeights& weights) {
  for (int v = 0; v < map.confidence.rows; ++v) {
    double* out = map.confidence.ptr<double>(v);
    const double* h[4] = {map.entropy[0].ptr<double>(v), map.entropy[1].ptr<double>(v),
                          map.entropy[2].ptr<double>(v), map.entropy[3].ptr<double>(v)};
    for (int u = 0; u < map.confidence.cols; ++u) {
      if (std::isnan(h[0][u]) || std::isnan(h[1][u])) continue;
      out[u] = combineConfidence({h[0][u], h[1][u], h[2][u], h[3][u]}, weights);
    }
  }
}

}  // namespace detail
}  // namespace gw::confidence
