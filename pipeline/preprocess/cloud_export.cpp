// The exported cloud: flying-pixel removal and small isolated pieces dropped on the image grid
// (organized frames), voxel-grid sampling by a hash of voxel keys, and the choice between the
// grid filters and the statistical one (LiDAR).
#include "preprocess/preprocess.h"

#include "core/row_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

// The row loops (GW_ROW_LOOP) are cloned per instruction set; this file is compiled with
// -ffp-contract=off, so every clone computes the baseline's values bit for bit.

namespace gw::preprocess {
namespace {

// The voxels met so far, in the order first met, with the sum of their points; found by key
// through an open-addressing table of their indices (linear probing, grown at half load). The
// table is laid out in bricks: the 4x4x4 voxels of a brick have neighbouring entries (a brick
// is hashed to a block of 64 entries, its voxels take their offsets in the block), so the voxels
// a row of pixels meets one after another mostly share the table's cache lines; each entry
// carries its key, so that a probe never reads the voxels (one cache miss a lookup where every
// pixel is a voxel of its own, as far out in a room). The voxels stay where they are when the
// table grows, so a caller may keep a voxel's index.
class VoxelSums {
 public:
  struct Voxel {
    std::int32_t x = 0, y = 0, z = 0;
    std::uint32_t count = 0;
    double sx = 0, sy = 0, sz = 0;
  };

  // Room for `room` voxels; the table first sized for `expected` (it grows past them).
  VoxelSums(size_t expected, size_t room) {
    size_t cap = 1024;
    while (cap < expected * 2) cap *= 2;
    table_.assign(cap, Entry{});
    voxels_.reserve(room);
  }

  // The index of voxel (x, y, z), a new empty one when not met before.
  std::int32_t find(std::int32_t x, std::int32_t y, std::int32_t z) {
    const size_t mask = table_.size() - 1;
    for (size_t i = slot(x, y, z) & mask;; i = (i + 1) & mask) {
      Entry& e = table_[i];
      if (e.index < 0) {
        const std::int32_t added = static_cast<std::int32_t>(voxels_.size());
        e = {x, y, z, added};
        Voxel v;
        v.x = x, v.y = y, v.z = z;
        voxels_.push_back(v);
        if (voxels_.size() * 2 > table_.size()) grow();
        return added;
      }
      if (e.x == x && e.y == y && e.z == z) return e.index;
    }
  }
  Voxel& at(std::int32_t index) { return voxels_[static_cast<size_t>(index)]; }
  const std::vector<Voxel>& voxels() const { return voxels_; }

 private:
  struct Entry {
    std::int32_t x = 0, y = 0, z = 0;
    std::int32_t index = -1;  // -1: empty
  };
  // The brick's block (the hash of the key divided by 4, floored), then the offset in it.
  static size_t slot(std::int32_t x, std::int32_t y, std::int32_t z) {
    const std::uint32_t bx = static_cast<std::uint32_t>(x) >> 2 | (x < 0 ? 0xc0000000u : 0u);
    const std::uint32_t by = static_cast<std::uint32_t>(y) >> 2 | (y < 0 ? 0xc0000000u : 0u);
    const std::uint32_t bz = static_cast<std::uint32_t>(z) >> 2 | (z < 0 ? 0xc0000000u : 0u);
    const std::uint32_t block = bx * 73856093u ^ by * 19349663u ^ bz * 83492791u;
    const std::uint32_t offset = (static_cast<std::uint32_t>(x) & 3u) | (static_cast<std::uint32_t>(y) & 3u) << 2 |
                                 (static_cast<std::uint32_t>(z) & 3u) << 4;
    return static_cast<size_t>(block) << 6 | offset;
  }
  void grow() {
    std::vector<Entry> bigger(table_.size() * 2);
    const size_t mask = bigger.size() - 1;
    for (const Entry& e : table_) {
      if (e.index < 0) continue;
      size_t i = slot(e.x, e.y, e.z) & mask;
      while (bigger[i].index >= 0) i = (i + 1) & mask;
      bigger[i] = e;
    }
    table_.swap(bigger);
  }

  std::vector<Entry> table_;
  std::vector<Voxel> voxels_;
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
               const Eigen::Vector3d& t, float inverseLeaf);

  std::vector<float> cx, cy, cz, scaled;
  std::vector<double> px, py, pz;
  std::vector<std::int32_t> ix, iy, iz;
  std::vector<std::uint32_t> valid;  // 1: a point that goes in
};

inline void deinterleave(const float* __restrict p, int cols, float* __restrict x, float* __restrict y,
                         float* __restrict z) {
  for (int u = 0; u < cols; ++u) x[u] = p[3 * u], y[u] = p[3 * u + 1], z[u] = p[3 * u + 2];
}
inline void pointsWanted(const std::uint8_t* __restrict kept, int cols, const float* __restrict z,
                         std::uint32_t* __restrict out) {
  if (kept) for (int u = 0; u < cols; ++u) out[u] = kept[u] != 0 ? 1u : 0u;
  else for (int u = 0; u < cols; ++u) out[u] = 1u;
  for (int u = 0; u < cols; ++u) out[u] &= z[u] == z[u] ? 1u : 0u;
}
inline void transform(const float* __restrict x, const float* __restrict y, const float* __restrict z, int cols,
                      double r0, double r1, double r2, double t, double* __restrict out) {
  for (int u = 0; u < cols; ++u) {
    const double a = x[u], b = y[u], c = z[u];
    out[u] = r0 * a + r1 * b + r2 * c + t;
  }
}
inline void index(const double* __restrict p, int cols, float inverseLeaf, float* __restrict f,
                  std::int32_t* __restrict out, std::uint32_t* __restrict ok) {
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

GW_ROW_LOOP void rowVoxels(const float* c, const std::uint8_t* kept, int cols, const double* R, const double* t,
                           float inverseLeaf, RowVoxels& row) {
  deinterleave(c, cols, row.cx.data(), row.cy.data(), row.cz.data());
  for (int k = 0; k < 3; ++k) {
    double* out = k == 0 ? row.px.data() : k == 1 ? row.py.data() : row.pz.data();
    transform(row.cx.data(), row.cy.data(), row.cz.data(), cols, R[3 * k], R[3 * k + 1], R[3 * k + 2], t[k], out);
  }
  pointsWanted(kept, cols, row.cz.data(), row.valid.data());
  index(row.px.data(), cols, inverseLeaf, row.scaled.data(), row.ix.data(), row.valid.data());
  index(row.py.data(), cols, inverseLeaf, row.scaled.data(), row.iy.data(), row.valid.data());
  index(row.pz.data(), cols, inverseLeaf, row.scaled.data(), row.iz.data(), row.valid.data());
}

void RowVoxels::compute(const cv::Vec3f* c, const std::uint8_t* kept, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& t, float inverseLeaf) {
  const double rows[9] = {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
  const double shift[3] = {t.x(), t.y(), t.z()};
  rowVoxels(reinterpret_cast<const float*>(c), kept, static_cast<int>(cx.size()), rows, shift, inverseLeaf, *this);
}

// Which neighbours each kept pixel of a row joins for dropIsolatedPieces: its left one and the
// three above it, each when kept and its depth within a + b z of the pixel's (z the pixel's own
// depth). `depth` and `depthAbove` hold the rows' kept depths, NaN where a pixel is not kept
// (NaN compares false): plain float loops, which the compiler vectorises.
constexpr std::uint32_t kJoinLeft = 1, kJoinAboveLeft = 2, kJoinAbove = 4, kJoinAboveRight = 8;
constexpr std::uint32_t kJoinsAbove = kJoinAboveLeft | kJoinAbove | kJoinAboveRight;

// A row's depths where kept, NaN elsewhere; in passes of one value width each (`wanted` scratch).
GW_ROW_LOOP void keptDepths(const cv::Vec3f* row, const std::uint8_t* __restrict kept, int cols, float* __restrict depth,
                std::uint32_t* __restrict wanted) {
  const float* __restrict xyz = reinterpret_cast<const float*>(row);
  for (int u = 0; u < cols; ++u) wanted[u] = kept[u];
  for (int u = 0; u < cols; ++u) depth[u] = xyz[3 * u + 2];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int u = 0; u < cols; ++u) depth[u] = wanted[u] != 0 ? depth[u] : nan;
}

GW_ROW_LOOP void pixelJoins(const float* __restrict depth, const float* __restrict depthAbove, int cols, float a, float b,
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

// A row's depths out of its interleaved points.
GW_ROW_LOOP void depthRow(const float* __restrict xyz, int cols, float* __restrict depth) {
  for (int u = 0; u < cols; ++u) depth[u] = xyz[3 * u + 2];
}

// One row of flyingPixelInliers: 255 where at least `minAgreeing` of the eight ring neighbours
// lie within a + b z of the pixel's depth z (NaN on either side compares false).
inline void countAgreeing(const float* __restrict n, const float* __restrict centre, const float* __restrict limit,
                          int cols, std::uint32_t* __restrict count) {
  for (int u = 0; u < cols; ++u) count[u] += std::abs(n[u] - centre[u]) <= limit[u] ? 1u : 0u;
}

// The counts are 32-bit, the width of the depths: GCC 12 vectorises no select across widths.
GW_ROW_LOOP void ringAgreement(const float* __restrict centre, const float* const* neighbours, int cols, float a,
                               float b, int minAgreeing, float* __restrict limit, std::uint32_t* __restrict count,
                               std::uint8_t* __restrict out) {
  for (int u = 0; u < cols; ++u) limit[u] = a + b * centre[u];
  for (int u = 0; u < cols; ++u) count[u] = 0;
  for (int k = 0; k < 8; ++k) countAgreeing(neighbours[k], centre, limit, cols, count);
  const std::uint32_t least = static_cast<std::uint32_t>(std::max(minAgreeing, 0));
  for (int u = 0; u < cols; ++u) count[u] = count[u] >= least ? 255u : 0u;
  for (int u = 0; u < cols; ++u) out[u] = static_cast<std::uint8_t>(count[u]);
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
  // A 640x480 tabletop frame at 1 cm has some 10,000-30,000 voxels; a room seen to 5 m and beyond
  // has a voxel for nearly every pixel (a pixel there spans more than the leaf). The table is sized
  // for the voxels a sparse sample of the pixels foretells, so that it seldom grows (each growth
  // rehashes every voxel): a pixel of depth z spans z / f on a side, so a surface facing the
  // camera has about (z / f / leaf)^2 voxels per pixel where that is under one, and a floor or a
  // wall seen at a slant about twice as many (the rendered corridor of room_segmenter_test:
  // 73,000 foretold facing the camera, 159,000 met).
  const size_t pixels = static_cast<size_t>(frame.width()) * static_cast<size_t>(frame.height());
  const double f = frame.K.fx > 0 ? frame.K.fx : 525.0;
  double foretold = 0;
  int sampled = 0;
  for (int v = 0; v < frame.height(); v += 8) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < frame.width(); u += 8, ++sampled) {
      const double side = static_cast<double>(p[u][2]) / (f * leafM);
      if (side > 0) foretold += std::min(1.0, side * side);  // false for NaN
    }
  }
  const size_t expected =
      sampled > 0 ? std::min(pixels, static_cast<size_t>(2.0 * foretold / sampled * static_cast<double>(pixels))) : 0;
  VoxelSums sums(std::max(pixels / 16, expected), std::max(pixels / 8, expected));
  RowVoxels row(frame.width());
  // The voxel of each pixel of the row above (-1: none): on the image grid a pixel mostly falls
  // in the voxel of its left neighbour or of the one above it, found there without hashing.
  std::vector<std::int32_t> voxelAbove(static_cast<size_t>(frame.width()), -1), voxelHere(voxelAbove);
  const int cols = frame.width();
  for (int v = 0; v < frame.height(); ++v) {
    row.compute(frame.xyz.ptr<cv::Vec3f>(v), keep.empty() ? nullptr : keep.ptr<std::uint8_t>(v), R, t, inverse);
    // The row's arrays through local pointers: the stores into the voxels below cannot then
    // make the compiler read the vectors' pointers again for every pixel.
    const std::uint32_t* __restrict valid = row.valid.data();
    const std::int32_t *__restrict ix = row.ix.data(), *__restrict iy = row.iy.data(), *__restrict iz = row.iz.data();
    const double *__restrict px = row.px.data(), *__restrict py = row.py.data(), *__restrict pz = row.pz.data();
    const std::int32_t* __restrict above = voxelAbove.data();
    std::int32_t* __restrict here = voxelHere.data();
    // The current voxel's count and sums stay in registers while the row stays in it: the same
    // additions in the same order as adding each point to the voxel's sums in memory.
    std::int32_t current = -1;
    std::int32_t lx = 0, ly = 0, lz = 0;
    std::uint32_t count = 0;
    double sx = 0, sy = 0, sz = 0;
    for (int u = 0; u < cols; ++u) {
      if (!valid[u]) {
        here[u] = -1;
        continue;
      }
      const std::int32_t x = ix[u], y = iy[u], z = iz[u];
      if (current < 0 || x != lx || y != ly || z != lz) {
        if (current >= 0) {
          VoxelSums::Voxel& s = sums.at(current);
          s.count = count, s.sx = sx, s.sy = sy, s.sz = sz;
        }
        const std::int32_t a = above[u];
        if (a >= 0) {
          const VoxelSums::Voxel& s = sums.at(a);
          current = s.x == x && s.y == y && s.z == z ? a : sums.find(x, y, z);
        } else {
          current = sums.find(x, y, z);
        }
        const VoxelSums::Voxel& s = sums.at(current);
        count = s.count, sx = s.sx, sy = s.sy, sz = s.sz;
        lx = x, ly = y, lz = z;
      }
      here[u] = current;
      ++count;
      sx += px[u], sy += py[u], sz += pz[u];
    }
    if (current >= 0) {
      VoxelSums::Voxel& s = sums.at(current);
      s.count = count, s.sx = sx, s.sy = sy, s.sz = sz;
    }
    voxelAbove.swap(voxelHere);
  }
  // The voxels' means in the order their voxels were first met (raster order of the pixels).
  const auto& voxels = sums.voxels();
  out->resize(voxels.size());
  for (size_t k = 0; k < voxels.size(); ++k) {
    const VoxelSums::Voxel& s = voxels[k];
    (*out)[k] = pcl::PointXYZ(static_cast<float>(s.sx / s.count), static_cast<float>(s.sy / s.count),
                              static_cast<float>(s.sz / s.count));
  }
  return out;
}

cv::Mat flyingPixelInliers(const Frame& frame, const FlyingPixelParams& params) {
  const int rows = frame.height(), cols = frame.width(), r = std::max(1, params.ringPixels);
  // The depths with a NaN border r pixels wide (only the border filled with NaN).
  cv::Mat z(rows + 2 * r, cols + 2 * r, CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < r; ++v) {
    z.row(v).setTo(cv::Scalar(nan));
    z.row(rows + r + v).setTo(cv::Scalar(nan));
  }
  for (int v = 0; v < rows; ++v) {
    float* out = z.ptr<float>(v + r);
    std::fill(out, out + r, nan);
    std::fill(out + r + cols, out + 2 * r + cols, nan);
    depthRow(frame.xyz.ptr<float>(v), cols, out + r);
  }
  const float a = static_cast<float>(params.toleranceM);
  const float b = static_cast<float>(params.slopePixels / (frame.K.fx > 0 ? frame.K.fx : 525.0));
  cv::Mat keep(rows, cols, CV_8U);
  std::vector<std::uint32_t> agreeing(static_cast<size_t>(cols));
  std::vector<float> limit(static_cast<size_t>(cols));
  const int ring[8][2] = {{-r, -r}, {0, -r}, {r, -r}, {-r, 0}, {r, 0}, {-r, r}, {0, r}, {r, r}};
  const float* neighbours[8];
  for (int v = 0; v < rows; ++v) {
    for (int k = 0; k < 8; ++k) neighbours[k] = z.ptr<float>(v + r + ring[k][1]) + r + ring[k][0];
    ringAgreement(z.ptr<float>(v + r) + r, neighbours, cols, a, b, params.minAgreeing, limit.data(), agreeing.data(),
                  keep.ptr<std::uint8_t>(v));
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
  struct Run {
    std::int32_t v, begin, end;  // row, columns [begin, end)
  };
  std::vector<Run> runs;
  runs.reserve(static_cast<size_t>(rows) * 8);
  std::vector<std::int32_t> parent;  // per run; a root is its own parent, every parent <= its run
  parent.reserve(static_cast<size_t>(rows) * 8);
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
  std::vector<std::uint32_t> joins(static_cast<size_t>(cols)), wanted(static_cast<size_t>(cols));
  std::vector<float> depths(2 * static_cast<size_t>(cols)), limits(static_cast<size_t>(cols));
  // Each kept pixel's run in this row and the row above (read only where kept).
  std::vector<std::int32_t> runRows(2 * static_cast<size_t>(cols));
  float* depth = depths.data();
  float* depthAbove = depths.data() + cols;
  std::int32_t* runsHere = runRows.data();
  std::int32_t* runsAbove = runRows.data() + cols;
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* kept = keep.ptr<std::uint8_t>(v);
    std::swap(depth, depthAbove);
    std::swap(runsHere, runsAbove);
    keptDepths(frame.xyz.ptr<cv::Vec3f>(v), kept, cols, depth, wanted.data());
    pixelJoins(depth, v > 0 ? depthAbove : nullptr, cols, a, b, limits.data(), joins.data());
    // The current run (its first column), the run above it last joined (a second union with
    // it changes nothing: the pieces do not depend on which unions are made twice or in which
    // order, and each root is the piece's first run).
    std::int32_t run = -1, begin = 0, end = 0, lastAbove = -1;
    const std::uint32_t* __restrict j = joins.data();
    for (int u = 0; u < cols; ++u) {
      if (!kept[u]) continue;
      if (!(j[u] & kJoinLeft)) {
        if (run >= 0 && end > begin) runs.push_back({v, begin, end});
        run = static_cast<std::int32_t>(parent.size());
        parent.push_back(run);
        begin = u;
        lastAbove = -1;
      }
      end = u + 1;
      runsHere[u] = run;
      if (!(j[u] & kJoinsAbove)) continue;
      if (j[u] & kJoinAboveLeft) {
        const std::int32_t other = runsAbove[u - 1];
        if (other != lastAbove) unite(run, other), lastAbove = other;
      }
      if (j[u] & kJoinAbove) {
        const std::int32_t other = runsAbove[u];
        if (other != lastAbove) unite(run, other), lastAbove = other;
      }
      if (j[u] & kJoinAboveRight) {
        const std::int32_t other = runsAbove[u + 1];
        if (other != lastAbove) unite(run, other), lastAbove = other;
      }
    }
    if (run >= 0 && end > begin) runs.push_back({v, begin, end});
  }
  // Each run's piece (parents precede their runs, so one pass in order finds every root), each
  // piece's area summed at its root in raster order; then the small pieces' pixels are dropped.
  for (size_t r = 0; r < parent.size(); ++r) parent[r] = parent[static_cast<size_t>(parent[r])];
  const double fx = frame.K.fx > 0 ? frame.K.fx : 525.0, fy = frame.K.fy > 0 ? frame.K.fy : fx;
  const float perDepth2 = static_cast<float>(1.0 / (fx * fy));
  // The running sum of the current piece stays in a register while the pixels stay in it: the
  // same additions in the same order as adding each pixel to area[] itself. The runs are in
  // raster order and cover exactly the kept pixels.
  std::vector<float> area(parent.size(), 0.0f);
  std::int32_t piece = -1;
  float sum = 0.0f;
  for (size_t r = 0; r < runs.size(); ++r) {
    const std::int32_t p = parent[r];
    if (p != piece) {
      if (piece >= 0) area[static_cast<size_t>(piece)] = sum;
      piece = p;
      sum = area[static_cast<size_t>(piece)];
    }
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(runs[r].v);
    for (std::int32_t u = runs[r].begin; u < runs[r].end; ++u) {
      const float z = row[u][2];
      sum += z * z * perDepth2;
    }
  }
  if (piece >= 0) area[static_cast<size_t>(piece)] = sum;
  const float minArea = static_cast<float>(params.minAreaM2);
  int dropped = 0;
  for (size_t r = 0; r < runs.size(); ++r) {
    if (!(area[static_cast<size_t>(parent[r])] < minArea)) continue;
    std::uint8_t* kept = keep.ptr<std::uint8_t>(runs[r].v);
    std::fill(kept + runs[r].begin, kept + runs[r].end, std::uint8_t{0});
    dropped += runs[r].end - runs[r].begin;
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
