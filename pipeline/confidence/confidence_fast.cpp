// Fast confidence for organized frames: the window's point count, first and second moments come
// from unnormalised box filters (running sums, constant time per pixel), so H2 and H3 cost the
// same for any window radius. Coordinates are centred on the frame's mean point first, which
// keeps E[xx^T] - mu mu^T well conditioned.
#include "confidence/terms.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace gw {
namespace {


Eigen::Vector3d meanPoint(const Frame& frame) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double n = 0;
  for (int v = 0; v < frame.height(); ++v) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < frame.width(); ++u)
      if (!std::isnan(p[u][2])) {
        sum += Eigen::Vector3d(p[u][0], p[u][1], p[u][2]);
        n += 1;
      }
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

// Window sums of the 10 moments (count; x, y, z; xx, xy, xz, yy, yz, zz) by running sums: a
// column sum per moment slides down the image, and a window sum slides along each row, so every
// pixel costs the same whatever the radius. The per-pixel terms are computed in the same pass.
class MomentWindow {
 public:
  static constexpr int kMoments = 10;

  MomentWindow(const Frame& frame, int radius)
      : frame_(frame), radius_(radius), origin_(meanPoint(frame)),
        columns_(static_cast<size_t>(kMoments * frame.width()), 0.0) {
    for (int v = 0; v < radius_ && v < frame.height(); ++v) addRow(v, 1.0);
  }

  // Moves the column sums to the window rows of output row v.
  void enterRow(int v) {
    if (v + radius_ < frame_.height()) addRow(v + radius_, 1.0);
    if (v - radius_ - 1 >= 0) addRow(v - radius_ - 1, -1.0);
  }

  const double* column(int u) const { return &columns_[static_cast<size_t>(kMoments * u)]; }
  const Eigen::Vector3d& origin() const { return origin_; }

 private:
  // Branch-free so that the compiler vectorises it: an invalid point adds zeros.
  void addRow(int v, double sign) {
    const cv::Vec3f* p = frame_.xyz.ptr<cv::Vec3f>(v);
    double* __restrict c = columns_.data();
    const double ox = origin_.x(), oy = origin_.y(), oz = origin_.z();
    for (int u = 0; u < frame_.width(); ++u, c += kMoments) {
      const bool valid = p[u][2] == p[u][2];
      const double w = valid ? sign : 0.0;
      const double x = valid ? p[u][0] - ox : 0.0, y = valid ? p[u][1] - oy : 0.0,
                   z = valid ? p[u][2] - oz : 0.0;
      const double wx = w * x, wy = w * y, wz = w * z;
      c[0] += w;
      c[1] += wx, c[2] += wy, c[3] += wz;
      c[4] += wx * x, c[5] += wx * y, c[6] += wx * z;
      c[7] += wy * y, c[8] += wy * z, c[9] += wz * z;
    }
  }

  const Frame& frame_;
  int radius_;
  Eigen::Vector3d origin_;
  std::vector<double> columns_;  // kMoments per image column
};

inline void addMoments(double* __restrict sums, const double* __restrict column) {
  for (int k = 0; k < MomentWindow::kMoments; ++k) sums[k] += column[k];
}
inline void subtractMoments(double* __restrict sums, const double* __restrict column) {
  for (int k = 0; k < MomentWindow::kMoments; ++k) sums[k] -= column[k];
}

// -P log P in single precision: its error (~1e-7) is far below the 1e-5 that the fast path
// promises against the double-precision reference, at a third of the cost of the double log.
inline double entropyTermFast(double p) {
  if (!(p > 0.0) || p >= 1.0) return 0.0;
  const float pf = static_cast<float>(p);
  return static_cast<double>(-pf * std::log(pf));
}

// H2 and H3 from a window's moment sums (centred coordinates) for the point `centred`; the same
// arithmetic as confidence_detail::windowTerms, with the single-precision entropy.
inline void termsFromSums(const double* s, const Eigen::Vector3d& centred,
                          const ConfidenceParams& params, double& h2, double& h3) {
  const double n = s[0];
  if (n < params.minNeighbours) {
    h2 = h3 = confidence_detail::kMaxEntropy;
    return;
  }
  const double inv = 1.0 / n;
  const double mx = s[1] * inv, my = s[2] * inv, mz = s[3] * inv;
  const double reg = params.covarianceRegularisation;
  const double varZ = s[9] * inv - mz * mz;
  h3 = entropyTermFast(std::max(varZ, 0.0) / params.depthVarianceMax);
  const double a = s[4] * inv - mx * mx + reg, b = s[5] * inv - mx * my, c = s[6] * inv - mx * mz;
  const double d = s[7] * inv - my * my + reg, e = s[8] * inv - my * mz, f = varZ + reg;
  const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
  const double det = a * A + b * B + c * C;
  if (!(det > 0)) {
    h2 = confidence_detail::kMaxEntropy;
    return;
  }
  const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
  const double x = centred.x() - mx, y = centred.y() - my, z = centred.z() - mz;
  const double quad = (A * x * x + D * y * y + F * z * z + 2.0 * (B * x * y + C * x * z + E * y * z)) / det;
  h2 = entropyTermFast(std::sqrt(std::max(quad, 0.0)) / params.mahalanobisMax);
}

// The whole organized map in one pass over the rows: H1 (mask centroid distance), H2 and H3
// (window moments), H4 (precomputed by reprojection when there is history) and C.
void organizedFast(const Frame& frame, const Segmentation& segmentation,
                   const std::vector<const Frame*>& history, const ConfidenceParams& params,
                   ConfidenceMap& map) {
  const int rows = frame.height(), cols = frame.width(), r = params.windowRadius;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<cv::Point2d> centroids = maskCentroids(segmentation);
  const bool haveLabels = !segmentation.labels.empty();
  cv::Mat temporal;
  if (!history.empty()) temporal = confidence_detail::temporalEntropyOrganized(frame, history, params);
  const auto& lambda = params.weights.lambda;

  MomentWindow window(frame, r);
  double sums[MomentWindow::kMoments];
  for (int v = 0; v < rows; ++v) {
    window.enterRow(v);
    std::fill(std::begin(sums), std::end(sums), 0.0);
    for (int u = 0; u < r && u < cols; ++u)
      for (int k = 0; k < MomentWindow::kMoments; ++k) sums[k] += window.column(u)[k];
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    const int* labels = haveLabels ? segmentation.labels.ptr<int>(v) : nullptr;
    const double* h4in = temporal.empty() ? nullptr : temporal.ptr<double>(v);
    double* out[5] = {map.entropy[0].ptr<double>(v), map.entropy[1].ptr<double>(v),
                      map.entropy[2].ptr<double>(v), map.entropy[3].ptr<double>(v),
                      map.confidence.ptr<double>(v)};
    for (int u = 0; u < cols; ++u) {
      if (u + r < cols) addMoments(sums, window.column(u + r));
      if (u - r - 1 >= 0) subtractMoments(sums, window.column(u - r - 1));
      if (std::isnan(p[u][2])) {
        for (double* o : out) o[u] = nan;
        continue;
      }
      const int label = labels ? labels[u] : 0;
      double h1 = confidence_detail::kMaxEntropy;
      if (label > 0 && static_cast<size_t>(label) <= centroids.size()) {
        const cv::Point2d& c = centroids[static_cast<size_t>(label - 1)];
        const double du = u - c.x, dv = v - c.y;
        h1 = entropyTermFast(1.0 / (1.0 + std::sqrt(du * du + dv * dv)));
      }
      const Eigen::Vector3d centred(p[u][0] - window.origin().x(), p[u][1] - window.origin().y(),
                                    p[u][2] - window.origin().z());
      double h2, h3;
      termsFromSums(sums, centred, params, h2, h3);
      const double h4 = h4in ? h4in[u] : 0.0;
      out[0][u] = h1, out[1][u] = h2, out[2][u] = h3, out[3][u] = h4;
      out[4][u] = static_cast<double>(std::exp(static_cast<float>(
          -(lambda[0] * h1 + lambda[1] * h2 + lambda[2] * h3 + lambda[3] * h4))));
    }
  }
}

}  // namespace

ConfidenceMap computeConfidence(const Frame& frame, const Segmentation& segmentation,
                                const std::vector<const Frame*>& history,
                                const ConfidenceParams& params) {
  ConfidenceMap map;
  computeConfidenceInto(frame, segmentation, history, params, map);
  return map;
}

void computeConfidenceInto(const Frame& frame, const Segmentation& segmentation,
                           const std::vector<const Frame*>& history, const ConfidenceParams& params,
                           ConfidenceMap& map) {
  if (frame.fromLidar()) {
    map = confidence_detail::computeConfidenceLidar(frame, segmentation, history, params);
    return;
  }
  map.confidence.create(frame.height(), frame.width(), CV_64F);
  for (auto& h : map.entropy) h.create(frame.height(), frame.width(), CV_64F);
  organizedFast(frame, segmentation, history, params, map);
}

}  // namespace gw
