// The exported cloud: flying-pixel removal and small isolated pieces dropped on the image grid
// (organized frames), voxel-grid sampling by a hash of voxel keys, and the choice between the
// grid filters and the statistical one (LiDAR).
#include "preprocess/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace gw::preprocess {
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
    growIfFull();
    return find(slots_, x, y, z);
  }
  // slot() in two steps, for a caller that may know the slot already: the table grows exactly
  // when slot() would grow it (true then: every slot index changes), and the lookup.
  bool growIfFull() {
    if ((used_ + 1) * 2 <= slots_.size()) return false;
    grow();
    ++generation_;
    return true;
  }
  Slot& lookUp(std::int32_t x, std::int32_t y, std::int32_t z) { return find(slots_, x, y, z); }
  Slot& at(size_t index) { return slots_[index]; }
  size_t indexOf(const Slot& s) const { return static_cast<size_t>(&s - slots_.data()); }
  size_t generation() const { return generation_; }  // how many times the table grew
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
  size_t generation_ = 0;
};

// One image row's points moved into the output frame and their voxel indices, in plain loops
// that the compiler vectorises (each loop keeps to values of one width: GCC 12 vectorises no
// select across widths); the hash table is then filled in a scalar pass. The same arithmetic as
// one point at a time: p = R c + t in double precision; each index in single precision, as PCL's
// VoxelGrid computes it, so that points on a voxel boundary fall alike, the floor by truncation
// and a step down for negative fractions (std::floor is a library call on the baseline x86-64
// target, no SSE4.1 round). A coordinate too far out or not finite leaves the point out.
struct RowVoxels {
  explicit RowVoxels(int cols)
      : cx(static_cast<size_t>(cols)), cy(cx.size()), cz(cx.size()), scaled(cx.size()), px(cx.size()),
        py(cx.size()), pz(cx.size()), ix(cx.size()), iy(cx.size()), iz(cx.size()), valid(cx.size()) {}

  void compute(const cv::Vec3f* c, const std::uint8_t* kept, const Eigen::Matrix3d& R,
               const Eigen::Vector3d& t, float inverseLeaf) {
    const int cols = static_cast<int>(cx.size());
    deinterleave(reinterpret_cast<const float*>(c), cols, cx.data(), cy.data(), cz.data());
    transform(R.row(0), t.x(), px.data());
    transform(R.row(1), t.y(), py.data());
    transform(R.row(2), t.z(), pz.data());
    pointsWanted(kept, cols, cz.data(), valid.data());
    index(px.data(), inverseLeaf, ix.data());
    index(py.data(), inverseLeaf, iy.data());
    index(pz.data(), inverseLeaf, iz.data());
  }

  std::vector<float> cx, cy, cz, scaled;
  std::vector<double> px, py, pz;
  std::vector<std::int32_t> ix, iy, iz;
  std::vector<std::uint32_t> valid;  // 1: a point that goes in

 private:
  static void deinterleave(const float* __restrict p, int cols, float* __restrict x, float* __restrict y,
                           float* __restrict z) {
    for (int u = 0; u < cols; ++u) x[u] = p[3 * u], y[u] = p[3 * u + 1], z[u] = p[3 * u + 2];
  }
  static void pointsWanted(const std::uint8_t* __restrict kept, int cols, const float* __restrict z,
                           std::uint32_t* __restrict out) {
    if (kept) for (int u = 0; u < cols; ++u) out[u] = kept[u] != 0 ? 1u : 0u;
    else for (int u = 0; u < cols; ++u) out[u] = 1u;
    for (int u = 0; u < cols; ++u) out[u] &= z[u] == z[u] ? 1u : 0u;
  }
  void transform(const Eigen::RowVector3d& r, double t, double* __restrict out) const {
    const double r0 = r[0], r1 = r[1], r2 = r[2];
    const float *__restrict x = cx.data(), *__restrict y = cy.data(), *__restrict z = cz.data();
    const int cols = static_cast<int>(cx.size());
    for (int u = 0; u < cols; ++u) {
      const double a = x[u], b = y[u], c = z[u];
      out[u] = r0 * a + r1 * b + r2 * c + t;
    }
  }
  void index(const double* __restrict p, float inverseLeaf, std::int32_t* __restrict out) {
    const int cols = static_cast<int>(cx.size());
    float* __restrict f = scaled.data();
    std::uint32_t* __restrict ok = valid.data();
    for (int u = 0; u < cols; ++u) f[u] = static_cast<float>(p[u]) * inverseLeaf;
    for (int u = 0; u < cols; ++u) {
      const float x = f[u];
      const bool fits = std::abs(x) < 2e9f;  // also false for NaN; then |floor(x)| < 2^31
      const float safe = fits ? x : 0.0f;
      std::int32_t i = static_cast<std::int32_t>(safe);
      i -= safe < static_cast<float>(i) ? 1 : 0;
      out[u] = i;
      ok[u] &= fits ? 1u : 0u;
    }
  }
};

// Which neighbours each kept pixel of a row joins for dropIsolatedPieces: its left one and the
// three above it, each when kept and its depth within a + b z of the pixel's (z the pixel's own
// depth). `depth` and `depthAbove` hold the rows' kept depths, NaN where a pixel is not kept
// (NaN compares false): plain float loops, which the compiler vectorises.
constexpr std::uint32_t kJoinLeft = 1, kJoinAboveLeft = 2, kJoinAbove = 4, kJoinAboveRight = 8;
constexpr std::uint32_t kJoinsAbove = kJoinAboveLeft | kJoinAbove | kJoinAboveRight;

void keptDepths(const cv::Vec3f* row, const std::uint8_t* kept, int cols, float* depth) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int u = 0; u < cols; ++u) depth[u] = kept[u] ? row[u][2] : nan;
}

void pixelJoins(const float* __restrict depth, const float* __restrict depthAbove, int cols, float a, float b,
                float* __restrict limit, std::uint32_t* __restrict joins) {
  for (int u = 0; u < cols; ++u) limit[u] = a + b * depth[u];
  joins[0] = 0;
  for (int u = 1; u < cols; ++u) joins[u] = std::abs(depth[u - 1] - depth[u]) <= limit[u] ? kJoinLeft : 0;
  if (!depthAbove) return;
  for (int u = 1; u < cols; ++u)
    joins[u] |= std::abs(depthAbove[u - 1] - depth[u]) <= limit[u] ? kJoinAboveLeft : 0;
  for (int u = 0; u < cols; ++u) joins[u] |= std::abs(depthAbove[u] - depth[u]) <= limit[u] ? kJoinAbove : 0;
  for (int u = 0; u + 1 < cols; ++u)
    joins[u] |= std::abs(depthAbove[u + 1] - depth[u]) <= limit[u] ? kJoinAboveRight : 0;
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
  RowVoxels row(frame.width());
  // The slot of each pixel of the row above (-1: none): a pixel mostly falls in the voxel of the
  // one above it, found there without hashing; valid while the table has not grown since.
  std::vector<std::int32_t> slotAbove(static_cast<size_t>(frame.width()), -1), slotHere(slotAbove);
  constexpr size_t kNoRow = ~size_t{0};
  size_t aboveGeneration = kNoRow;
  for (int v = 0; v < frame.height(); ++v) {
    row.compute(frame.xyz.ptr<cv::Vec3f>(v), keep.empty() ? nullptr : keep.ptr<std::uint8_t>(v), R, t, inverse);
    std::fill(slotHere.begin(), slotHere.end(), -1);
    const size_t rowGeneration = sums.generation();
    for (int u = 0; u < frame.width(); ++u) {
      if (!row.valid[static_cast<size_t>(u)]) continue;
      const std::int32_t x = row.ix[static_cast<size_t>(u)], y = row.iy[static_cast<size_t>(u)],
                         z = row.iz[static_cast<size_t>(u)];
      if (!last || x != lx || y != ly || z != lz) {
        // Where the one-step sums.slot(x, y, z) would be called: the same growth, the same slot.
        const bool grew = sums.growIfFull();
        const std::int32_t above = slotAbove[static_cast<size_t>(u)];
        VoxelSums::Slot* known = nullptr;
        if (!grew && above >= 0 && aboveGeneration == sums.generation()) {
          VoxelSums::Slot& s = sums.at(static_cast<size_t>(above));
          if (s.x == x && s.y == y && s.z == z) known = &s;
        }
        last = known ? known : &sums.lookUp(x, y, z);
        lx = x, ly = y, lz = z;
      }
      slotHere[static_cast<size_t>(u)] = static_cast<std::int32_t>(sums.indexOf(*last));
      sums.markUsed(*last);
      ++last->count;
      last->sx += row.px[static_cast<size_t>(u)], last->sy += row.py[static_cast<size_t>(u)],
          last->sz += row.pz[static_cast<size_t>(u)];
    }
    slotAbove.swap(slotHere);
    aboveGeneration = sums.generation() == rowGeneration ? rowGeneration : kNoRow;  // grown: stale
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
  // Connected pieces by runs: a run is a stretch of a row whose pixels each join their left
  // neighbour, so it lies in one piece; the pieces are a union-find over runs (far fewer than
  // pixels), each run joined to the runs above that its pixels join. The pieces, and so each
  // piece's area summed pixel by pixel in raster order, are the same as a union-find over pixels.
  const size_t pixels = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::unique_ptr<std::int32_t[]> runOf(new std::int32_t[pixels]);  // read only where kept
  std::vector<std::int32_t> parent;  // per run; a root is its own parent, every parent <= its run
  parent.reserve(pixels / 16);
  const auto root = [&parent](std::int32_t i) {
    while (parent[static_cast<size_t>(i)] != i) {
      const std::int32_t up = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      parent[static_cast<size_t>(i)] = up;  // path halving
      i = up;
    }
    return i;
  };
  const auto unite = [&](std::int32_t x, std::int32_t y) {
    x = root(x), y = root(y);
    if (x < y) parent[static_cast<size_t>(y)] = x;
    else if (y < x) parent[static_cast<size_t>(x)] = y;
  };
  std::vector<std::uint32_t> joins(static_cast<size_t>(cols));
  std::vector<float> depths(2 * static_cast<size_t>(cols)), limits(static_cast<size_t>(cols));
  float* depth = depths.data();
  float* depthAbove = depths.data() + cols;
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    std::swap(depth, depthAbove);
    keptDepths(frame.xyz.ptr<cv::Vec3f>(v), kept, cols, depth);
    pixelJoins(depth, v > 0 ? depthAbove : nullptr, cols, a, b, limits.data(), joins.data());
    std::int32_t* runs = runOf.get() + static_cast<size_t>(v) * static_cast<size_t>(cols);
    const std::int32_t* runsAbove = runs - cols;
    std::int32_t run = -1, lastAbove = -1;  // the current run; the run above it last joined
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      const std::uint32_t j = joins[static_cast<size_t>(u)];
      if (!(j & kJoinLeft)) {
        run = static_cast<std::int32_t>(parent.size());
        parent.push_back(run);
        lastAbove = -1;
      }
      runs[u] = run;
      if (!(j & kJoinsAbove)) continue;
      for (int du = -1; du <= 1; ++du) {
        if (!(j & (kJoinAboveLeft << (du + 1)))) continue;
        const std::int32_t other = runsAbove[u + du];
        if (other != lastAbove) unite(run, other), lastAbove = other;
      }
    }
  }
  // Each run's piece (parents precede their runs, so one pass in order finds every root), each
  // piece's area summed at its root in raster order; then the small pieces' pixels are dropped.
  for (size_t r = 0; r < parent.size(); ++r) parent[r] = parent[static_cast<size_t>(parent[r])];
  const double fx = frame.K.fx > 0 ? frame.K.fx : 525.0, fy = frame.K.fy > 0 ? frame.K.fy : fx;
  const float perDepth2 = static_cast<float>(1.0 / (fx * fy));
  // The running sum of the current piece stays in a register while the pixels stay in it: the
  // same additions in the same order as adding each pixel to area[] itself.
  std::vector<float> area(parent.size(), 0.0f);
  std::int32_t piece = -1;
  float sum = 0.0f;
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(v);
    const std::int32_t* runs = runOf.get() + static_cast<size_t>(v) * static_cast<size_t>(cols);
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      const std::int32_t p = parent[static_cast<size_t>(runs[u])];
      if (p != piece) {
        if (piece >= 0) area[static_cast<size_t>(piece)] = sum;
        piece = p;
        sum = area[static_cast<size_t>(piece)];
      }
      const float z = row[u][2];
      sum += z * z * perDepth2;
    }
  }
  if (piece >= 0) area[static_cast<size_t>(piece)] = sum;
  const float minArea = static_cast<float>(params.minAreaM2);
  int dropped = 0;
  for (int v = 0; v < rows; ++v) {
    std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    const std::int32_t* runs = runOf.get() + static_cast<size_t>(v) * static_cast<size_t>(cols);
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      if (area[static_cast<size_t>(parent[static_cast<size_t>(runs[u])])] < minArea) {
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

}  // namespace gw::preprocess
