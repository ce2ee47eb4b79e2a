// Fast confidence for organized frames: the window's point count, first and second moments come
// from running sums, so H2 and H3 cost nearly the same for any window radius. Coordinates are
// centred on the frame's mean point first, which keeps E[xx^T] - mu mu^T well conditioned. A
// column sum per moment slides down the image (the row entering the window added, the row
// leaving it subtracted), and each output row's window sums are box sums of the column sums
// along the row (direct for small radii, by doubling block sums for larger ones). Each row then
// goes through plain loops over arrays (structure of arrays, branch-free selects, a polynomial
// log/exp in single precision) that the compiler vectorises; the hot loops are also built for
// AVX-512 and AVX2 and picked at run time.
#include "confidence/terms.h"
#include "core/row_loop.h"
#include "projection/fusion.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>


namespace gw::confidence {
namespace {

constexpr int kMoments = 10;  // count; x, y, z; xx, xy, xz, yy, yz, zz

// The mean of the valid points of every 4th row: the centre only has to lie among the points
// for the moments to stay well conditioned, and a quarter of the rows find it as well.
Eigen::Vector3d meanPoint(const Frame& frame) {
  double sx = 0, sy = 0, sz = 0, n = 0;
  for (int v = 0; v < frame.height(); v += 4) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < frame.width(); ++u)
      if (p[u][2] == p[u][2]) sx += p[u][0], sy += p[u][1], sz += p[u][2], n += 1;
  }
  return n > 0 ? Eigen::Vector3d(sx / n, sy / n, sz / n) : Eigen::Vector3d::Zero();
}

// The loops below take their arrays as restrict parameters: GCC 12 vectorises none of them with
// the arrays reached through restrict locals, nor an array-of-structures load feeding a select
// on its comparison, hence the split into small passes.

// One image row's x, y, z as three arrays.
GW_ROW_LOOP
void deinterleave(const float* __restrict p, int cols, float* __restrict x, float* __restrict y,
                  float* __restrict z) {
  for (int u = 0; u < cols; ++u) x[u] = p[3 * u], y[u] = p[3 * u + 1], z[u] = p[3 * u + 2];
}

// 1 where the pixel has a point (z not NaN), else 0.
GW_ROW_LOOP
void pointWeights(const float* __restrict z, int cols, double* __restrict w) {
  for (int u = 0; u < cols; ++u) {
    const double d = z[u];
    w[u] = d == d ? 1.0 : 0.0;
  }
}

// The coordinate centred on `origin` where the pixel has a point, else 0.
GW_ROW_LOOP
void centred(const float* __restrict c, const float* __restrict z, int cols, double origin,
             double* __restrict out) {
  for (int u = 0; u < cols; ++u) {
    const double value = c[u], depth = z[u];
    out[u] = depth == depth ? value - origin : 0.0;
  }
}

// A column sum of a first moment (or the count) slides down a row: plus the entering value,
// minus the leaving one.
GW_ROW_LOOP
void slideSum(const double* __restrict in, const double* __restrict out, int cols, double* __restrict c) {
  for (int u = 0; u < cols; ++u) c[u] += in[u] - out[u];
}

// The same for a second moment: plus the entering product, minus the leaving one.
GW_ROW_LOOP
void slideProduct(const double* __restrict inA, const double* __restrict inB, const double* __restrict outA,
                  const double* __restrict outB, int cols, double* __restrict c) {
  for (int u = 0; u < cols; ++u) c[u] += inA[u] * inB[u] - outA[u] * outB[u];
}

inline void copyShifted(const double* __restrict in, int n, double* __restrict out) {
  for (int u = 0; u < n; ++u) out[u] = in[u];
}
inline void addShifted(const double* __restrict in, int n, double* __restrict out) {
  for (int u = 0; u < n; ++u) out[u] += in[u];
}
inline void pairSums(const double* __restrict in, int s, int n, double* __restrict out) {
  for (int u = 0; u < n; ++u) out[u] = in[u] + in[u + s];
}

// out[u] = in[u] + ... + in[u + W - 1] in one pass (the window widths of small radii: one store
// per value instead of one per doubling step).
template <int W>
inline void boxSumDirect(const double* __restrict in, int cols, double* __restrict out) {
  for (int u = 0; u < cols; ++u) {
    double s = in[u];
    for (int j = 1; j < W; ++j) s += in[u + j];
    out[u] = s;
  }
}

// out[u] = in[u] + ... + in[u + width - 1] for u in [0, cols): `in` holds cols + width - 1
// values (the row with zeros on both sides). Small widths sum directly; wider ones build blocks
// of 1, 2, 4, ... values by pairing the previous ones, and the binary digits of `width` pick the
// blocks that tile the window. `scratch` holds two arrays of cols + width values.
GW_ROW_LOOP
void boxSumRow(const double* in, int cols, int width, double* out, double* const scratch[2]) {
  switch (width) {
    case 3: return boxSumDirect<3>(in, cols, out);
    case 5: return boxSumDirect<5>(in, cols, out);
    case 7: return boxSumDirect<7>(in, cols, out);
    case 9: return boxSumDirect<9>(in, cols, out);
    case 11: return boxSumDirect<11>(in, cols, out);
    default: break;
  }
  const int n = cols + width - 1;
  const double* block = in;
  int size = 1, offset = 0, rest = width, which = 0;
  bool first = true;
  for (;;) {
    if (rest & 1) {
      if (first) copyShifted(block + offset, cols, out);
      else addShifted(block + offset, cols, out);
      first = false;
      offset += size;
    }
    rest >>= 1;
    if (rest == 0) break;
    double* next = scratch[which];
    which ^= 1;
    pairSums(block, size, n - 2 * size + 1, next);
    block = next;
    size *= 2;
  }
}

// A zeroed array of doubles whose start is 64-byte aligned, so that rows of it start on a cache
// line and an AVX-512 vector never straddles two lines.
class AlignedDoubles {
 public:
  void assign(size_t n) {
    storage_.assign(n + 8, 0.0);
    const auto address = reinterpret_cast<std::uintptr_t>(storage_.data());
    data_ = storage_.data() + (64 - address % 64) % 64 / sizeof(double);
  }
  double* data() { return data_; }
  const double* data() const { return data_; }

 private:
  std::vector<double> storage_;
  double* data_ = nullptr;
};

inline size_t roundUpTo8(size_t n) { return (n + 7) / 8 * 8; }

// Window sums of the 10 moments for each output row: a column sum per moment slides down the
// image (one array per moment, so the update vectorises; the point entering the window is added
// and the one leaving it subtracted), and each row's window sums are box sums of the column sums
// along the row.
class MomentWindow {
 public:
  MomentWindow(const Frame& frame, int radius)
      : frame_(frame), radius_(radius), cols_(frame.width()),
        stride_(roundUpTo8(static_cast<size_t>(cols_))),
        lead_(roundUpTo8(static_cast<size_t>(radius_))),
        paddedStride_(roundUpTo8(lead_ + stride_ + static_cast<size_t>(radius_))),
        origin_(meanPoint(frame)),
        noPoints_(static_cast<size_t>(cols_), cv::Vec3f(std::nanf(""), std::nanf(""), std::nanf(""))) {
    columns_.assign(kMoments * paddedStride_);  // the pads stay zero
    split_.assign(8 * stride_);
    coordinates_.assign(3 * stride_, 0.0f);
    scratch_.assign(2 * paddedStride_);
    sums_.assign(kMoments * stride_);
    for (int v = 0; v < radius_ && v < frame.height(); ++v) slide(v, -1);
  }

  // Moves the window sums to the window rows of output row v.
  void enterRow(int v) {
    slide(v + radius_ < frame_.height() ? v + radius_ : -1, v - radius_ - 1);
    double* const scratch[2] = {scratch_.data(), scratch_.data() + paddedStride_};
    for (int k = 0; k < kMoments; ++k)
      boxSumRow(column(k) - radius_, cols_, 2 * radius_ + 1,
                sums_.data() + static_cast<size_t>(k) * stride_, scratch);
  }

  const double* sums(int moment) const { return sums_.data() + static_cast<size_t>(moment) * stride_; }
  const Eigen::Vector3d& origin() const { return origin_; }

 private:
  // Each moment's column sums start on a cache line, with r zeros before and after them.
  double* column(int k) { return columns_.data() + static_cast<size_t>(k) * paddedStride_ + lead_; }
  // The column sums gain the entering row's moments and lose the leaving row's (-1: no row).
  void slide(int entering, int leaving) {
    double* in[4];  // weight, x, y, z (centred), each a row
    double* out[4];
    for (int k = 0; k < 4; ++k)
      in[k] = split_.data() + static_cast<size_t>(k) * stride_,
      out[k] = split_.data() + static_cast<size_t>(k + 4) * stride_;
    split(entering, in);
    split(leaving, out);
    for (int k = 0; k < 4; ++k) slideSum(in[k], out[k], cols_, column(k));
    // xx, xy, xz, yy, yz, zz: moments 4..9
    constexpr int kPairs[6][2] = {{1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}};
    for (int k = 0; k < 6; ++k) {
      const int a = kPairs[k][0], b = kPairs[k][1];
      slideProduct(in[a], in[b], out[a], out[b], cols_, column(4 + k));
    }
  }

  void split(int v, double* const arrays[4]) {
    const cv::Vec3f* p = v >= 0 ? frame_.xyz.ptr<cv::Vec3f>(v) : noPoints_.data();
    float* xyz[3];
    for (int k = 0; k < 3; ++k) xyz[k] = coordinates_.data() + static_cast<size_t>(k) * stride_;
    deinterleave(reinterpret_cast<const float*>(p), cols_, xyz[0], xyz[1], xyz[2]);
    pointWeights(xyz[2], cols_, arrays[0]);
    for (int k = 0; k < 3; ++k) centred(xyz[k], xyz[2], cols_, origin_[k], arrays[k + 1]);
  }

  const Frame& frame_;
  int radius_, cols_;
  size_t stride_, lead_, paddedStride_;  // row lengths (whole cache lines), the zeros before a row
  Eigen::Vector3d origin_;
  std::vector<cv::Vec3f> noPoints_;  // a row without points, for rows outside the image
  AlignedDoubles split_;    // split()'s arrays of the entering row, then of the leaving one
  std::vector<float> coordinates_;  // a row's x, y, z
  AlignedDoubles columns_;  // per moment, the column sums with r zeros each side
  AlignedDoubles scratch_;  // the box sum's two block arrays
  AlignedDoubles sums_;     // per moment, the window sums of the current output row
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
  return p < 0.0f ? static_cast<float>(detail::kMaxEntropy) : inRange;
}

constexpr float kNoEvidence = -1.0f;

// Per-row buffers, structure of arrays so that every pass below is a plain vectorisable loop.
struct RowBuffers {
  explicit RowBuffers(int cols) : cols(cols) {
    for (auto* v : {&dist2, &z, &p1, &p2, &p3, &h1, &h2, &h3, &h4, &c})
      v->assign(static_cast<size_t>(cols), 0.0f);
  }
  int cols;
  const double* sums[kMoments] = {};  // the window sums per moment (MomentWindow's)
  std::vector<float> dist2;  // squared pixel distance to the mask centroid, < 0 outside masks
  std::vector<float> z;      // camera z, NaN where the pixel has no 3D point
  std::vector<float> p1, p2, p3, h1, h2, h3, h4, c;
};

// P2 and P3 from the window sums (centred coordinates), the same arithmetic as
// detail::windowTerms: P3 = var_z / sigma_max, P2 = sqrt(d^T Sigma^-1 d) / D_max with
// Sigma^-1 by the adjugate. Too few neighbours or a singular covariance: no evidence.
// With kSensorNoise (fused frames), P3's normaliser is sigma_max plus the variance the pixel's
// sensor would give by itself (`noiseVar`, m^2): P3 = var_z / (sigma_max + sigma_s^2).
// The body is a template inlined into the two cloned row loops below (target_clones takes no
// template: clang refuses it).
template <bool kSensorNoise>
__attribute__((always_inline)) inline void rowProbabilitiesBody(const cv::Vec3f* p, const Eigen::Vector3d& origin,
                                                                const ConfidenceParams& params, RowBuffers& b,
                                                                const float* __restrict noiseVar) {
  const double* __restrict s0 = b.sums[0];
  const double *__restrict s1 = b.sums[1], *__restrict s2 = b.sums[2],
               *__restrict s3 = b.sums[3], *__restrict s4 = b.sums[4],
               *__restrict s5 = b.sums[5], *__restrict s6 = b.sums[6],
               *__restrict s7 = b.sums[7], *__restrict s8 = b.sums[8],
               *__restrict s9 = b.sums[9];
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
    const double m3 = kSensorNoise ? (varZ > 0 ? varZ : 0.0) / (params.depthVarianceMax + noiseVar[u])
                                   : (varZ > 0 ? varZ : 0.0) * invSigma;
    p2[u] = enough && det > 0 ? static_cast<float>(m2) : kNoEvidence;
    p3[u] = enough ? static_cast<float>(m3) : kNoEvidence;
    zs[u] = p[u][2];
  }
}

GW_ROW_LOOP
void rowProbabilities(const cv::Vec3f* p, const Eigen::Vector3d& origin, const ConfidenceParams& params,
                      RowBuffers& b) {
  rowProbabilitiesBody<false>(p, origin, params, b, nullptr);
}

GW_ROW_LOOP
void rowProbabilitiesWithNoise(const cv::Vec3f* p, const Eigen::Vector3d& origin, const ConfidenceParams& params,
                               RowBuffers& b, const float* __restrict noiseVar) {
  rowProbabilitiesBody<true>(p, origin, params, b, noiseVar);
}

// One entropy per loop: GCC 12 vectorises each of these, but not a loop with two logarithms.
inline void entropies(const float* __restrict p, float* __restrict h, int cols) {
  for (int u = 0; u < cols; ++u) h[u] = entropyOf(p[u]);
}

GW_ROW_LOOP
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
GW_ROW_LOOP
void rowConfidence(const std::array<double, 4>& lambda, RowBuffers& b) {
  const float l1 = static_cast<float>(lambda[0]), l2 = static_cast<float>(lambda[1]),
              l3 = static_cast<float>(lambda[2]), l4 = static_cast<float>(lambda[3]);
  const float *__restrict h1 = b.h1.data(), *__restrict h2 = b.h2.data(),
              *__restrict h3 = b.h3.data(), *__restrict h4 = b.h4.data();
  float* __restrict c = b.c.data();
  for (int u = 0; u < b.cols; ++u)
    c[u] = expNonPositive(-(l1 * h1[u] + l2 * h2[u] + l3 * h3[u] + l4 * h4[u]));
}

// A single-precision value widened for the map; the maximum entropy (no evidence) is stored
// exactly, as the reference has it.
inline double widened(float value) {
  return value == static_cast<float>(detail::kMaxEntropy) ? detail::kMaxEntropy
                                                                    : static_cast<double>(value);
}

// The row's H1..H4 and C into the map's double rows in one pass, NaN where the pixel has no 3D
// point.
GW_ROW_LOOP
void storeRow(const RowBuffers& b, double* const out[5]) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const float *__restrict h1 = b.h1.data(), *__restrict h2 = b.h2.data(), *__restrict h3 = b.h3.data(),
              *__restrict h4 = b.h4.data(), *__restrict c = b.c.data(), *__restrict z = b.z.data();
  double *__restrict o1 = out[0], *__restrict o2 = out[1], *__restrict o3 = out[2],
         *__restrict o4 = out[3], *__restrict oc = out[4];
  for (int u = 0; u < b.cols; ++u) {
    const bool point = z[u] == z[u];
    o1[u] = point ? widened(h1[u]) : nan;
    o2[u] = point ? widened(h2[u]) : nan;
    o3[u] = point ? widened(h3[u]) : nan;
    o4[u] = point ? widened(h4[u]) : nan;
    oc[u] = point ? widened(c[u]) : nan;
  }
}

// Squared pixel distance of each pixel to the centroid of its mask, -1 outside every mask.
// `centreU`, `centreV` hold the centroids at index label (index 0 unused).
GW_ROW_LOOP
void rowCentroidDistances(int v, const int* labels, const double* centreU, const double* centreV, int masks,
                          RowBuffers& b) {
  float* __restrict d2 = b.dist2.data();
  for (int u = 0; u < b.cols; ++u) {
    const int label = labels[u];
    const bool inMask = label > 0 && label <= masks;
    const int k = inMask ? label : 0;
    const double du = u - centreU[k], dv = v - centreV[k];
    d2[u] = inMask ? static_cast<float>(du * du + dv * dv) : -1.0f;
  }
}

// The whole organized map, one row at a time: the window moments slide down the image, and each
// row goes through the passes above: H1 (mask centroid distance), H2 and H3 (window moments), H4
// (precomputed by reprojection when there is history, else 0) and C. Every value is written, NaN
// where the pixel has no 3D point.
// `noiseVar` (CV_32F, m^2 per pixel) and `temporalH4` (CV_64F) are given for fused frames: the
// sensor's noise in P3, and H4 computed with it (fusedTemporal).
void organizedFast(const Frame& frame, const segmentation::Segmentation& segmentation,
                   const std::vector<const Frame*>& history, const ConfidenceParams& params,
                   ConfidenceMap& map, const cv::Mat* noiseVar = nullptr, const cv::Mat* temporalH4 = nullptr) {
  const int rows = frame.height(), cols = frame.width(), r = params.windowRadius;
  const std::vector<cv::Point2d> centroids = segmentation::maskCentroids(segmentation);
  std::vector<double> centreU(centroids.size() + 1, 0.0), centreV(centroids.size() + 1, 0.0);
  for (size_t k = 0; k < centroids.size(); ++k) centreU[k + 1] = centroids[k].x, centreV[k + 1] = centroids[k].y;
  const bool haveLabels = !segmentation.labels.empty();
  cv::Mat temporal;
  if (temporalH4) temporal = *temporalH4;
  else if (!history.empty()) temporal = detail::temporalEntropyOrganized(frame, history, params);

  MomentWindow window(frame, r);
  RowBuffers buffers(cols);
  for (int k = 0; k < kMoments; ++k) buffers.sums[k] = window.sums(k);
  for (int v = 0; v < rows; ++v) {
    window.enterRow(v);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    if (haveLabels)
      rowCentroidDistances(v, segmentation.labels.ptr<int>(v), centreU.data(), centreV.data(),
                           static_cast<int>(centroids.size()), buffers);
    else
      std::fill(buffers.dist2.begin(), buffers.dist2.end(), -1.0f);
    if (noiseVar)
      rowProbabilitiesWithNoise(p, window.origin(), params, buffers, noiseVar->ptr<float>(v));
    else
      rowProbabilities(p, window.origin(), params, buffers);
    rowEntropies(buffers);
    if (!temporal.empty()) {
      const double* h4 = temporal.ptr<double>(v);
      for (int u = 0; u < cols; ++u) buffers.h4[static_cast<size_t>(u)] = static_cast<float>(h4[u]);
    }  // else h4 stays 0
    rowConfidence(params.weights.lambda, buffers);
    double* const out[5] = {map.entropy[0].ptr<double>(v), map.entropy[1].ptr<double>(v),
                            map.entropy[2].ptr<double>(v), map.entropy[3].ptr<double>(v),
                            map.confidence.ptr<double>(v)};
    storeRow(buffers, out);
  }
}

// Fused frames: each pixel's sensor noise variance sigma_s(z)^2 (0 where no point).
cv::Mat sensorNoiseVariance(const Frame& frame, const cv::Mat& sensors) {
  cv::Mat out(frame.height(), frame.width(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < frame.height(); ++v) {
    const std::uint8_t* s = sensors.ptr<std::uint8_t>(v);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < frame.width(); ++u) {
      if (s[u] == 0) continue;
      const double sigma = projection::sensorSigmaM(static_cast<projection::PointSensor>(s[u]), p[u][2]);
      o[u] = static_cast<float>(sigma * sigma);
    }
  }
  return out;
}

// H4 of a fused frame: the tracked displacement measured against the motion scale plus the
// difference of two readings of the pixel's sensor (sqrt(2) sigma_s): a LiDAR point's 1 cm range
// noise between scans is not motion. NaN where no point, e^-1 where no counterpart.
cv::Mat fusedTemporal(const Frame& frame, const cv::Mat& sensors, const std::vector<const Frame*>& history,
                      const ConfidenceParams& params) {
  cv::Mat h4 = meanDisplacement(frame, history);
  for (int v = 0; v < h4.rows; ++v) {
    double* row = h4.ptr<double>(v);
    const std::uint8_t* s = sensors.ptr<std::uint8_t>(v);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < h4.cols; ++u) {
      if (std::isnan(row[u])) continue;
      if (row[u] < 0) {
        row[u] = detail::kMaxEntropy;
        continue;
      }
      const double sigma = projection::sensorSigmaM(static_cast<projection::PointSensor>(s[u]), p[u][2]);
      const double scaled = row[u] / (params.motionScale + std::sqrt(2.0) * sigma);
      row[u] = entropyTerm(scaled / (scaled + 1.0));
    }
  }
  return h4;
}

}  // namespace

ConfidenceMap computeConfidence(const Frame& frame, const segmentation::Segmentation& segmentation,
                                const std::vector<const Frame*>& history,
                                const ConfidenceParams& params) {
  ConfidenceMap map;
  computeConfidenceInto(frame, segmentation, history, params, map);
  return map;
}

void computeConfidenceInto(const Frame& frame, const segmentation::Segmentation& segmentation,
                           const std::vector<const Frame*>& history, const ConfidenceParams& params,
                           ConfidenceMap& map) {
  const bool fused = projection::isFusedFrame(frame);
  if (frame.fromLidar()) {
    detail::computeConfidenceLidar(frame, segmentation, history, params, map);
    return;
  }
  // A buffer someone else still holds (a previous frame's map handed on) is not overwritten.
  const auto reuse = [&](cv::Mat& m) {
    if (m.u && m.u->refcount > 1) m.release();
    m.create(frame.height(), frame.width(), CV_64F);
  };
  reuse(map.confidence);
  for (auto& h : map.entropy) reuse(h);
  if (!fused) {
    organizedFast(frame, segmentation, history, params, map);
    return;
  }
  // A fused frame is organized (depth points, scan points and the points densified around them
  // share the pixel grid): the window path, with each pixel's sensor noise in H3 and H4.
  const cv::Mat sensors = projection::sensorMap(frame);
  const cv::Mat noise = sensorNoiseVariance(frame, sensors);
  cv::Mat temporal;
  if (!history.empty()) temporal = fusedTemporal(frame, sensors, history, params);
  organizedFast(frame, segmentation, history, params, map, &noise, temporal.empty() ? nullptr : &temporal);
}

}  // namespace gw::confidence
