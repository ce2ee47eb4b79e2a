// Fast confidence for organized frames: the window's point count, first and second moments come
// from unnormalised box filters (running sums, constant time per pixel), so H2 and H3 cost the
// same for any window radius. Coordinates are centred on the frame's mean point first, which
// keeps E[xx^T] - mu mu^T well conditioned. Each row then goes through plain loops over arrays
// (structure of arrays, branch-free selects, a polynomial log/exp in single precision) that the
// compiler vectorises; the hot loops are also built for AVX2 and picked at run time.
#include "confidence/terms.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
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

// Adds (sign 1) or removes (sign -1) one image row's points to the column moment sums `c`
// (count; x, y, z; xx, xy, xz, yy, yz, zz of the centred coordinates). Branch-free so that the
// compiler vectorises it: an invalid point adds zeros.
__attribute__((target_clones("avx2", "default")))
void accumulateRow(const cv::Vec3f* p, int cols, double sign, double ox, double oy, double oz,
                   double* const c[10]) {
  double *__restrict c0 = c[0], *__restrict c1 = c[1], *__restrict c2 = c[2],
         *__restrict c3 = c[3], *__restrict c4 = c[4], *__restrict c5 = c[5],
         *__restrict c6 = c[6], *__restrict c7 = c[7], *__restrict c8 = c[8],
         *__restrict c9 = c[9];
  for (int u = 0; u < cols; ++u) {
    const double px = p[u][0], py = p[u][1], pz = p[u][2];
    const bool valid = pz == pz;
    const double w = valid ? sign : 0.0;
    const double x = valid ? px - ox : 0.0, y = valid ? py - oy : 0.0, z = valid ? pz - oz : 0.0;
    const double wx = w * x, wy = w * y, wz = w * z;
    c0[u] += w;
    c1[u] += wx, c2[u] += wy, c3[u] += wz;
    c4[u] += wx * x, c5[u] += wx * y, c6[u] += wx * z;
    c7[u] += wy * y, c8[u] += wy * z, c9[u] += wz * z;
  }
}

// Window sums of the 10 moments (count; x, y, z; xx, xy, xz, yy, yz, zz) by running sums: a
// column sum per moment slides down the image (one array per moment, so the update vectorises),
// and each row's window sums are differences of prefix sums along the row, so every pixel costs
// the same whatever the radius.
class MomentWindow {
 public:
  static constexpr int kMoments = 10;

  MomentWindow(const Frame& frame, int radius)
      : frame_(frame), radius_(radius), origin_(meanPoint(frame)) {
    for (auto& c : columns_) c.assign(static_cast<size_t>(frame.width()), 0.0);
    for (int v = 0; v < radius_ && v < frame.height(); ++v) addRow(v, 1.0);
  }

  // Moves the column sums to the window rows of output row v.
  void enterRow(int v) {
    if (v + radius_ < frame_.height()) addRow(v + radius_, 1.0);
    if (v - radius_ - 1 >= 0) addRow(v - radius_ - 1, -1.0);
  }

  const double* column(int moment) const { return columns_[static_cast<size_t>(moment)].data(); }
  const Eigen::Vector3d& origin() const { return origin_; }

 private:
  void addRow(int v, double sign) {
    double* c[kMoments];
    for (int k = 0; k < kMoments; ++k) c[k] = columns_[static_cast<size_t>(k)].data();
    accumulateRow(frame_.xyz.ptr<cv::Vec3f>(v), frame_.width(), sign, origin_.x(), origin_.y(),
                  origin_.z(), c);
  }

  const Frame& frame_;
  int radius_;
  Eigen::Vector3d origin_;
  std::array<std::vector<double>, kMoments> columns_;  // per moment, one value per image column
};

// Branch-free single-precision log and exp (Cephes' polynomials, relative error ~1e-7) that the
// compiler vectorises, unlike std::log/std::exp. Their error is far below the 1e-5 that the fast
// path promises against the double-precision reference.
inline float bitsToFloat(std::uint32_t b) { return __builtin_bit_cast(float, b); }
inline std::uint32_t floatToBits(float f) { return __builtin_bit_cast(std::uint32_t, f); }

// log(x) for normal x > 0.
inline float logPositive(float x) {
  const std::uint32_t bits = floatToBits(x);
  float e = static_cast<float>(static_cast<int>(bits >> 23) - 127);
  float m = bitsToFloat((bits & 0x007fffffu) | 0x3f800000u);  // [1, 2)
  const bool high = m > 1.41421356f;
  m = high ? m * 0.5f : m;
  e = high ? e + 1.0f : e;
  const float f = m - 1.0f, z = f * f;
  float y = 7.0376836292e-2f;
  y = y * f - 1.1514610310e-1f;
  y = y * f + 1.1676998740e-1f;
  y = y * f - 1.2420140846e-1f;
  y = y * f + 1.4249322787e-1f;
  y = y * f - 1.6668057665e-1f;
  y = y * f + 2.0000714765e-1f;
  y = y * f - 2.4999993993e-1f;
  y = y * f + 3.3333331174e-1f;
  y = y * f * z - 2.12194440e-4f * e - 0.5f * z;
  return f + y + 0.693359375f * e;
}

// exp(x) for x <= 0 (clamped at -87, where the result is below 1e-37 anyway).
inline float expNonPositive(float x) {
  x = x < -87.0f ? -87.0f : x;
  const float n = static_cast<float>(static_cast<int>(x * 1.44269504088896341f - 0.5f));
  const float r = x - n * 0.693359375f + n * 2.12194440e-4f;
  float y = 1.9875691500e-4f;
  y = y * r + 1.3981999507e-3f;
  y = y * r + 8.3334519073e-3f;
  y = y * r + 4.1665795894e-2f;
  y = y * r + 1.6666665459e-1f;
  y = y * r + 5.0000001201e-1f;
  y = y * r * r + r + 1.0f;
  return y * bitsToFloat(static_cast<std::uint32_t>(static_cast<int>(n) + 127) << 23);
}

// -P log P, with P < 0 standing for "no evidence" (the maximum, e^-1); 0 outside (0, 1).
inline float entropyOf(float p) {
  const bool inside = (p > 1e-30f) & (p < 1.0f);
  const float safe = inside ? p : 0.5f;
  const float h = -safe * logPositive(safe);
  const float inRange = inside ? h : 0.0f;
  return p < 0.0f ? static_cast<float>(confidence_detail::kMaxEntropy) : inRange;
}

constexpr float kNoEvidence = -1.0f;

// Per-row buffers, structure of arrays so that every pass below is a plain vectorisable loop.
struct RowBuffers {
  explicit RowBuffers(int cols) : cols(cols) {
    for (auto& m : sums) m.assign(static_cast<size_t>(cols), 0.0);
    for (auto& m : prefix) m.assign(static_cast<size_t>(cols) + 1, 0.0);
    for (auto* v : {&dist2, &z, &p1, &p2, &p3, &h1, &h2, &h3, &h4, &c})
      v->assign(static_cast<size_t>(cols), 0.0f);
  }
  int cols;
  std::array<std::vector<double>, MomentWindow::kMoments> sums;  // window sums per moment
  std::array<std::vector<double>, MomentWindow::kMoments> prefix;  // prefix sums along the row
  std::vector<float> dist2;  // squared pixel distance to the mask centroid, < 0 outside masks
  std::vector<float> z;      // camera z, NaN where the pixel has no 3D point
  std::vector<float> p1, p2, p3, h1, h2, h3, h4, c;
};

// The window sums of every pixel of the row: prefix sums of the column sums along the row (ten
// independent chains in one loop), then one difference per pixel and moment.
__attribute__((target_clones("avx2", "default")))
void windowSums(const MomentWindow& window, int cols, int r, RowBuffers& b) {
  constexpr int M = MomentWindow::kMoments;
  const double* c[M];
  double* prefix[M];
  for (int k = 0; k < M; ++k) c[k] = window.column(k), prefix[k] = b.prefix[static_cast<size_t>(k)].data();
  double run[M] = {};
  for (int k = 0; k < M; ++k) prefix[k][0] = 0.0;
  for (int u = 0; u < cols; ++u)
    for (int k = 0; k < M; ++k) prefix[k][u + 1] = run[k] += c[k][u];
  for (int k = 0; k < M; ++k) {
    const double* __restrict P = prefix[k];
    double* __restrict S = b.sums[static_cast<size_t>(k)].data();
    const int lo = std::min(r, cols), hi = std::max(lo, cols - r);  // [lo, hi): full windows
    for (int u = 0; u < lo; ++u) S[u] = P[std::min(u + r + 1, cols)] - P[0];
    for (int u = lo; u < hi; ++u) S[u] = P[u + r + 1] - P[u - r];
    for (int u = hi; u < cols; ++u) S[u] = P[cols] - P[std::max(u - r, 0)];
  }
}

// P2 and P3 from the window sums (centred coordinates), the same arithmetic as
// confidence_detail::windowTerms: P3 = var_z / sigma_max, P2 = sqrt(d^T Sigma^-1 d) / D_max with
// Sigma^-1 by the adjugate. Too few neighbours or a singular covariance: no evidence.
__attribute__((target_clones("avx2", "default")))
void rowProbabilities(const cv::Vec3f* p, const Eigen::Vector3d& origin,
                      const ConfidenceParams& params, RowBuffers& b) {
  const double* __restrict s0 = b.sums[0].data();
  const double *__restrict s1 = b.sums[1].data(), *__restrict s2 = b.sums[2].data(),
               *__restrict s3 = b.sums[3].data(), *__restrict s4 = b.sums[4].data(),
               *__restrict s5 = b.sums[5].data(), *__restrict s6 = b.sums[6].data(),
               *__restrict s7 = b.sums[7].data(), *__restrict s8 = b.sums[8].data(),
               *__restrict s9 = b.sums[9].data();
  float* __restrict p2 = b.p2.data();
  float* __restrict p3 = b.p3.data();
  float* __restrict zs = b.z.data();
  const double minN = params.minNeighbours, reg = params.covarianceRegularisation;
  const double invDMax = 1.0 / params.mahalanobisMax, invSigma = 1.0 / params.depthVarianceMax;
  const double ox = origin.x(), oy = origin.y(), oz = origin.z();
  for (int u = 0; u < b.cols; ++u) {
    const double n = s0[u];
    const bool enough = n >= minN;
    const double inv = 1.0 / (enough ? n : 1.0);
    const double mx = s1[u] * inv, my = s2[u] * inv, mz = s3[u] * inv;
    const double varZ = s9[u] * inv - mz * mz;
    const double a = s4[u] * inv - mx * mx + reg, bb = s5[u] * inv - mx * my,
                 c = s6[u] * inv - mx * mz;
    const double d = s7[u] * inv - my * my + reg, e = s8[u] * inv - my * mz, f = varZ + reg;
    const double A = d * f - e * e, B = c * e - bb * f, C = bb * e - c * d;
    const double det = a * A + bb * B + c * C;
    const double D = a * f - c * c, E = bb * c - a * e, F = a * d - bb * bb;
    const double x = p[u][0] - ox - mx, y = p[u][1] - oy - my, z = p[u][2] - oz - mz;
    const double quad = (A * x * x + D * y * y + F * z * z + 2.0 * (B * x * y + C * x * z + E * y * z)) /
                        (det > 0 ? det : 1.0);
    const double m2 = std::sqrt(quad > 0 ? quad : 0.0) * invDMax;
    const double m3 = (varZ > 0 ? varZ : 0.0) * invSigma;
    p2[u] = enough && det > 0 ? static_cast<float>(m2) : kNoEvidence;
    p3[u] = enough ? static_cast<float>(m3) : kNoEvidence;
    zs[u] = p[u][2];
  }
}

// One entropy per loop: GCC 12 vectorises each of these, but not a loop with two logarithms.
__attribute__((target_clones("avx2", "default")))
void entropies(const float* __restrict p, float* __restrict h, int cols) {
  for (int u = 0; u < cols; ++u) h[u] = entropyOf(p[u]);
}

__attribute__((target_clones("avx2", "default")))
void rowEntropies(RowBuffers& b) {
  float* __restrict p1 = b.p1.data();
  const float* __restrict d2 = b.dist2.data();
  for (int u = 0; u < b.cols; ++u)
    p1[u] = d2[u] < 0 ? kNoEvidence : 1.0f / (1.0f + std::sqrt(d2[u] > 0 ? d2[u] : 0.0f));
  entropies(b.p1.data(), b.h1.data(), b.cols);
  entropies(b.p2.data(), b.h2.data(), b.cols);
  entropies(b.p3.data(), b.h3.data(), b.cols);
}

// C = exp(-sum lambda_n H_n) for the row, in single precision.
__attribute__((target_clones("avx2", "default")))
void rowConfidence(const std::array<double, 4>& lambda, RowBuffers& b) {
  const float l1 = static_cast<float>(lambda[0]), l2 = static_cast<float>(lambda[1]),
              l3 = static_cast<float>(lambda[2]), l4 = static_cast<float>(lambda[3]);
  const float *__restrict h1 = b.h1.data(), *__restrict h2 = b.h2.data(),
              *__restrict h3 = b.h3.data(), *__restrict h4 = b.h4.data();
  float* __restrict c = b.c.data();
  for (int u = 0; u < b.cols; ++u)
    c[u] = expNonPositive(-(l1 * h1[u] + l2 * h2[u] + l3 * h3[u] + l4 * h4[u]));
}

// Widens a row of values into the map's double row, NaN where the pixel has no 3D point.
__attribute__((target_clones("avx2", "default")))
void storeRow(const float* __restrict values, const float* __restrict z, int cols,
              double* __restrict out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const float maxFloat = static_cast<float>(confidence_detail::kMaxEntropy);
  for (int u = 0; u < cols; ++u) {
    // The maximum entropy (no evidence) is stored exactly, as the reference has it.
    const double value = values[u] == maxFloat ? confidence_detail::kMaxEntropy
                                               : static_cast<double>(values[u]);
    out[u] = z[u] == z[u] ? value : nan;
  }
}

// Squared pixel distance of each pixel to the centroid of its mask (a gather, kept scalar).
void rowCentroidDistances(int v, const int* labels, const std::vector<cv::Point2d>& centroids,
                          RowBuffers& b) {
  for (int u = 0; u < b.cols; ++u) {
    const int label = labels ? labels[u] : 0;
    if (label > 0 && static_cast<size_t>(label) <= centroids.size()) {
      const cv::Point2d& c = centroids[static_cast<size_t>(label - 1)];
      const double du = u - c.x, dv = v - c.y;
      b.dist2[static_cast<size_t>(u)] = static_cast<float>(du * du + dv * dv);
    } else {
      b.dist2[static_cast<size_t>(u)] = -1.0f;
    }
  }
}

// The whole organized map, one row at a time: the window moments slide down the image, and each
// row goes through the passes above: H1 (mask centroid distance), H2 and H3 (window moments), H4
// (precomputed by reprojection when there is history) and C. Every value is written, NaN where
// the pixel has no 3D point.
void organizedFast(const Frame& frame, const Segmentation& segmentation,
                   const std::vector<const Frame*>& history, const ConfidenceParams& params,
                   ConfidenceMap& map) {
  const int rows = frame.height(), cols = frame.width(), r = params.windowRadius;
  const std::vector<cv::Point2d> centroids = maskCentroids(segmentation);
  const bool haveLabels = !segmentation.labels.empty();
  cv::Mat temporal;
  if (!history.empty()) temporal = confidence_detail::temporalEntropyOrganized(frame, history, params);

  MomentWindow window(frame, r);
  RowBuffers buffers(cols);
  for (int v = 0; v < rows; ++v) {
    window.enterRow(v);
    windowSums(window, cols, r, buffers);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    rowCentroidDistances(v, haveLabels ? segmentation.labels.ptr<int>(v) : nullptr, centroids,
                         buffers);
    rowProbabilities(p, window.origin(), params, buffers);
    rowEntropies(buffers);
    if (temporal.empty()) {
      std::fill(buffers.h4.begin(), buffers.h4.end(), 0.0f);
    } else {
      const double* h4 = temporal.ptr<double>(v);
      for (int u = 0; u < cols; ++u) buffers.h4[static_cast<size_t>(u)] = static_cast<float>(h4[u]);
    }
    rowConfidence(params.weights.lambda, buffers);
    const float* values[5] = {buffers.h1.data(), buffers.h2.data(), buffers.h3.data(),
                              buffers.h4.data(), buffers.c.data()};
    double* const out[5] = {map.entropy[0].ptr<double>(v), map.entropy[1].ptr<double>(v),
                            map.entropy[2].ptr<double>(v), map.entropy[3].ptr<double>(v),
                            map.confidence.ptr<double>(v)};
    for (int k = 0; k < 5; ++k) storeRow(values[k], buffers.z.data(), cols, out[k]);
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
    confidence_detail::computeConfidenceLidar(frame, segmentation, history, params, map);
    return;
  }
  // A buffer someone else still holds (a previous frame's map handed on) is not overwritten.
  const auto reuse = [&](cv::Mat& m) {
    if (m.u && m.u->refcount > 1) m.release();
    m.create(frame.height(), frame.width(), CV_64F);
  };
  reuse(map.confidence);
  for (auto& h : map.entropy) reuse(h);
  organizedFast(frame, segmentation, history, params, map);
}

}  // namespace gw
