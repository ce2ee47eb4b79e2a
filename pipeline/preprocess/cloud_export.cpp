// The exported cloud: flying-pixel removal and small isolated pieces dropped on the image grid
// (organized frames), voxel-grid sampling by a hash of voxel keys, and the choice between the
// grid filters and the statistical one (LiDAR).
#include "preprocess/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace gw {
namespace {

// Open-addressing hash table from voxel key to the sum of its points (linear probing, grown at
// half load). Consecutive pixels mostly fall in the same voxel, so the caller caches the last slot.
class VoxelSums {
 public:
  struct Slot {
    std::int32_t x = 0, y = 0, z = 0;
    std::uint32_t count = 0;  // 0: empty
    double sx = 0, sy = 0, sz = 0;
  };

  explicit VoxelSums(size_t expected) {
    size_t cap = 1024;
    while (cap < expected * 2) cap *= 2;
    slots_.resize(cap);
  }

  Slot& slot(std::int32_t x, std::int32_t y, std::int32_t z) {
    if ((used_ + 1) * 2 > slots_.size()) grow();
    return find(slots_, x, y, z);
  }
  void markUsed(Slot& s) {
    if (s.count == 0) ++used_;
  }
  const std::vector<Slot>& slots() const { return slots_; }
  size_t used() const { return used_; }

 private:
  static size_t hash(std::int32_t x, std::int32_t y, std::int32_t z) {
    return static_cast<size_t>(static_cast<std::uint32_t>(x) * 73856093u ^
                               static_cast<std::uint32_t>(y) * 19349663u ^
                               static_cast<std::uint32_t>(z) * 83492791u);
  }
  static Slot& find(std::vector<Slot>& table, std::int32_t x, std::int32_t y, std::int32_t z) {
    const size_t mask = table.size() - 1;
    for (size_t i = hash(x, y, z) & mask;; i = (i + 1) & mask) {
      Slot& s = table[i];
      if (s.count == 0 || (s.x == x && s.y == y && s.z == z)) {
        s.x = x, s.y = y, s.z = z;
        return s;
      }
    }
  }
  void grow() {
    std::vector<Slot> bigger(slots_.size() * 2);
    for (const Slot& s : slots_)
      if (s.count > 0) find(bigger, s.x, s.y, s.z) = s;
    slots_.swap(bigger);
  }

  std::vector<Slot> slots_;
  size_t used_ = 0;
};

// A voxel index that fits the key, or false (a coordinate too far out or not finite). In single
// precision, as PCL's VoxelGrid computes it, so that points on a voxel boundary fall alike.
// The floor by truncation and a step down for negative fractions: std::floor is a library call on
// the baseline x86-64 target (no SSE4.1 round), three per point. The same value for every float.
inline bool voxelIndex(double c, float inverseLeaf, std::int32_t& out) {
  const float x = static_cast<float>(c) * inverseLeaf;
  if (!(std::abs(x) < 2e9f)) return false;  // also NaN; |floor(x)| < 2^31 below
  std::int32_t i = static_cast<std::int32_t>(x);
  i -= x < static_cast<float>(i) ? 1 : 0;
  if (!(std::abs(static_cast<float>(i)) < 2e9)) return false;
  out = i;
  return true;
}

}  // namespace

pcl::PointCloud<pcl::PointXYZ>::Ptr voxelSample(const Frame& frame, double leafM, bool inBaseFrame,
                                                const cv::Mat& keep) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  if (!(leafM > 0)) return out;
  const float inverse = 1.0f / static_cast<float>(leafM);
  const Eigen::Isometry3d T = inBaseFrame ? frame.cameraToBase : Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  VoxelSums sums(static_cast<size_t>(frame.width()) * static_cast<size_t>(frame.height()) / 64);
  VoxelSums::Slot* last = nullptr;
  std::int32_t lx = 0, ly = 0, lz = 0;
  for (int v = 0; v < frame.height(); ++v) {
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(v);
    const std::uint8_t* kept = keep.empty() ? nullptr : keep.ptr<std::uint8_t>(v);
    for (int u = 0; u < frame.width(); ++u) {
      const cv::Vec3f& c = row[u];
      if (!(c[2] == c[2]) || (kept && !kept[u])) continue;
      const Eigen::Vector3d p = R * Eigen::Vector3d(c[0], c[1], c[2]) + t;
      std::int32_t x, y, z;
      if (!voxelIndex(p.x(), inverse, x) || !voxelIndex(p.y(), inverse, y) || !voxelIndex(p.z(), inverse, z)) continue;
      if (!last || x != lx || y != ly || z != lz) {
        last = &sums.slot(x, y, z);
        lx = x, ly = y, lz = z;
      }
      sums.markUsed(*last);
      ++last->count;
      last->sx += p.x(), last->sy += p.y(), last->sz += p.z();
    }
  }
  out->reserve(sums.used());
  for (const auto& s : sums.slots())
    if (s.count > 0)
      out->push_back(pcl::PointXYZ(static_cast<float>(s.sx / s.count), static_cast<float>(s.sy / s.count),
                                   static_cast<float>(s.sz / s.count)));
  return out;
}

cv::Mat flyingPixelInliers(const Frame& frame, const FlyingPixelParams& params) {
  const int rows = frame.height(), cols = frame.width(), r = std::max(1, params.ringPixels);
  cv::Mat z(rows + 2 * r, cols + 2 * r, CV_32F, cv::Scalar(std::nanf("")));  // depth with a NaN border
  for (int v = 0; v < rows; ++v) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    float* out = z.ptr<float>(v + r) + r;
    for (int u = 0; u < cols; ++u) out[u] = p[u][2];
  }
  const float a = static_cast<float>(params.toleranceM);
  const float b = static_cast<float>(params.slopePixels / (frame.K.fx > 0 ? frame.K.fx : 525.0));
  cv::Mat keep(rows, cols, CV_8U);
  std::vector<std::uint8_t> agreeing(static_cast<size_t>(cols));
  const int ring[8][2] = {{-r, -r}, {0, -r}, {r, -r}, {-r, 0}, {r, 0}, {-r, r}, {0, r}, {r, r}};
  for (int v = 0; v < rows; ++v) {
    const float* centre = z.ptr<float>(v + r) + r;
    std::fill(agreeing.begin(), agreeing.end(), 0);
    for (const auto& o : ring) {
      const float* n = z.ptr<float>(v + r + o[1]) + r + o[0];
      std::uint8_t* __restrict count = agreeing.data();
      for (int u = 0; u < cols; ++u)  // NaN on either side compares false
        count[u] += std::abs(n[u] - centre[u]) <= a + b * centre[u] ? 1 : 0;
    }
    std::uint8_t* out = keep.ptr<std::uint8_t>(v);
    for (int u = 0; u < cols; ++u) out[u] = agreeing[static_cast<size_t>(u)] >= params.minAgreeing ? 255 : 0;
  }
  return keep;
}

int dropIsolatedPieces(const Frame& frame, cv::Mat& keep, const IsolatedPieceParams& params) {
  const int rows = frame.height(), cols = frame.width();
  if (rows == 0 || cols == 0 || keep.size() != frame.xyz.size() || keep.type() != CV_8U) return 0;
  const float a = static_cast<float>(params.toleranceM);
  const float b = static_cast<float>(params.slopePixels / (frame.K.fx > 0 ? frame.K.fx : 525.0));
  // Union-find over pixel indices, in raster order: a pixel joins its kept neighbours to the left
  // and in the row above, so every set's root is the set's first pixel.
  std::vector<std::int32_t> parent(static_cast<size_t>(rows) * static_cast<size_t>(cols), -1);
  const auto root = [&parent](std::int32_t i) {
    while (parent[static_cast<size_t>(i)] != i) {
      const std::int32_t up = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      parent[static_cast<size_t>(i)] = up;  // path halving
      i = up;
    }
    return i;
  };
  // `ri` is the root of pixel i's set so far (i's own set is new, so no walk is needed for it);
  // the smaller root wins every join, so each set's root ends as its first pixel whatever the order.
  const auto join = [&](std::int32_t& ri, std::int32_t j) {
    const std::int32_t rj = root(j);
    if (ri < rj) parent[static_cast<size_t>(rj)] = ri;
    else if (rj < ri) parent[static_cast<size_t>(ri)] = rj, ri = rj;
  };
  const auto depth = [&frame](int v, int u) { return frame.xyz.ptr<cv::Vec3f>(v)[u][2]; };
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    const std::uint8_t* keptAbove = v > 0 ? keep.ptr<std::uint8_t>(v - 1) : nullptr;
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(v);
    const cv::Vec3f* above = v > 0 ? frame.xyz.ptr<cv::Vec3f>(v - 1) : nullptr;
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      const std::int32_t i = v * cols + u;
      std::int32_t ri = i;
      parent[static_cast<size_t>(i)] = i;
      const float z = row[u][2], limit = a + b * z;
      if (u > 0 && kept[u - 1] && std::abs(row[u - 1][2] - z) <= limit) join(ri, i - 1);
      if (!keptAbove) continue;
      for (int du = -1; du <= 1; ++du) {
        const int nu = u + du;
        if (nu >= 0 && nu < cols && keptAbove[nu] && std::abs(above[nu][2] - z) <= limit) join(ri, i - cols + du);
      }
    }
  }
  // Each piece's area, summed at its root; then the small pieces' pixels are dropped.
  const double fx = frame.K.fx > 0 ? frame.K.fx : 525.0, fy = frame.K.fy > 0 ? frame.K.fy : fx;
  const float perDepth2 = static_cast<float>(1.0 / (fx * fy));
  std::vector<float> area(parent.size(), 0.0f);
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      const float z = depth(v, u);
      const std::int32_t i = v * cols + u, r = root(i);
      parent[static_cast<size_t>(i)] = r;  // so that the last pass reads the root directly
      area[static_cast<size_t>(r)] += z * z * perDepth2;
    }
  }
  const float minArea = static_cast<float>(params.minAreaM2);
  int dropped = 0;
  for (int v = 0; v < rows; ++v) {
    std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      const std::int32_t i = v * cols + u;
      if (area[static_cast<size_t>(parent[static_cast<size_t>(i)])] < minArea) {
        kept[u] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

cv::Mat exportInliers(const Frame& frame) {
  cv::Mat keep = flyingPixelInliers(frame);
  dropIsolatedPieces(frame, keep);
  return keep;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr exportCloud(const Frame& frame, double leafM) {
  if (frame.fromLidar()) return removeStatisticalOutliers(voxelSample(frame, leafM, true));
  return voxelSample(frame, leafM, true, exportInliers(frame));
}

}  // namespace gw
