// The organized tabletop segmenter: table plane by RANSAC, the grid cells above the table, and
// PCL's OrganizedConnectedComponentSegmentation on the image grid with an edge comparator that
// keeps touching objects apart where their surfaces meet in a concave crease or a colour edge.
// Work is done on every `sampleStride`-th pixel; masks are grown back to full resolution.
#include "segmentation/segmentation.h"
#include "segmentation/tabletop_table.h"

#include "core/numbers.h"

#include <pcl/segmentation/comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace gw::segmentation {
namespace {

using tabletop_detail::Cloud;
using tabletop_detail::Table;

// The sampled grid: one cell per `stride`-th pixel; points outside the object band are NaN.
struct Grid {
  int width = 0, height = 0, stride = 1;
  Cloud::Ptr cells = pcl::make_shared<Cloud>();
  std::vector<cv::Vec3f> colour;  // mean BGR over the cell's pixels, band cells only
  int bandCells = 0;
};

cv::Vec3f cellColour(const cv::Mat& bgr, int u0, int v0, int stride) {
  cv::Vec3f sum(0, 0, 0);
  int n = 0;
  for (int v = v0; v < std::min(v0 + stride, bgr.rows); ++v)
    for (int u = u0; u < std::min(u0 + stride, bgr.cols); ++u, ++n) {
      const cv::Vec3b& c = bgr.at<cv::Vec3b>(v, u);
      sum += cv::Vec3f(c[0], c[1], c[2]);
    }
  return sum / static_cast<float>(std::max(n, 1));
}

Grid objectBand(const Frame& frame, const Table& table, const TabletopParams& params, int stride) {
  Grid g;
  g.stride = stride;
  g.width = (frame.width() + stride - 1) / stride;
  g.height = (frame.height() + stride - 1) / stride;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  g.cells->resize(static_cast<size_t>(g.width) * static_cast<size_t>(g.height), pcl::PointXYZ(nan, nan, nan));
  g.cells->width = static_cast<std::uint32_t>(g.width);
  g.cells->height = static_cast<std::uint32_t>(g.height);
  g.cells->is_dense = false;
  g.colour.assign(g.cells->size(), cv::Vec3f(0, 0, 0));
  for (int y = 0; y < g.height; ++y) {
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(y * stride);
    for (int x = 0; x < g.width; ++x) {
      const cv::Vec3f& p = row[x * stride];
      if (!(p[2] <= params.maxDepthM)) continue;  // also skips NaN
      const Eigen::Vector3d q(p[0], p[1], p[2]);
      const double h = table.height(q);
      if (h < params.minHeightM || h > params.maxHeightM || !table.overTable(q)) continue;
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(g.width) + static_cast<size_t>(x);
      (*g.cells)[i] = pcl::PointXYZ(p[0], p[1], p[2]);
      g.colour[i] = cellColour(frame.bgr, x * stride, y * stride, stride);
      ++g.bandCells;
    }
  }
  return g;
}

// Whether two 4-neighbouring band cells belong to the same object (see TabletopSegmenter).
class ObjectEdgeComparator : public pcl::Comparator<pcl::PointXYZ> {
 public:
  ObjectEdgeComparator(const Grid& grid, const TabletopParams& params)
      : grid_(grid), points_(*grid.cells), tolerance2_(params.clusterToleranceM * params.clusterToleranceM),
        step2_(params.colourStepM * params.colourStepM), colour2_(params.colourDistance * params.colourDistance),
        span_(std::max(1, params.creaseSpanCells)), creaseDepth_(params.creaseDepthM),
        spanReach_(params.clusterToleranceM * std::max(1, params.creaseSpanCells)) {}

  bool compare(int a, int b) const override {
    // PCL asks about neighbours outside the band too. Every test below is false for a NaN
    // neighbour, so the answer is "together", which PCL then ignores: give it at once.
    if (!(points_[static_cast<size_t>(b)].z == points_[static_cast<size_t>(b)].z)) return true;
    const double d2 = distance2(a, b);
    if (d2 > tolerance2_) return false;
    if (d2 > step2_ && colourDistance2(a, b) > colour2_) return false;
    return !concaveCrease(a, b);
  }

 private:
  double distance2(int a, int b) const {
    const auto& p = points_[static_cast<size_t>(a)];
    const auto& q = points_[static_cast<size_t>(b)];
    const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
    return dx * dx + dy * dy + dz * dz;
  }
  double colourDistance2(int a, int b) const {
    const cv::Vec3f d = grid_.colour[static_cast<size_t>(a)] - grid_.colour[static_cast<size_t>(b)];
    return static_cast<double>(d.dot(d));
  }
  // The cell `k` steps beyond `from` in the direction `step` (-1: left, -width: up, and their
  // negatives), when it exists, is a band cell, and lies on the same surface run.
  bool usable(int from, int step, int k, int& out) const {
    const int x = from % grid_.width, y = from / grid_.width;
    const int dx = step == 1 ? k : step == -1 ? -k : 0;
    const int dy = step == grid_.width ? k : step == -grid_.width ? -k : 0;
    if (x + dx < 0 || x + dx >= grid_.width || y + dy < 0 || y + dy >= grid_.height) return false;
    out = from + step * k;
    const auto& p = points_[static_cast<size_t>(out)];
    return p.z == p.z && distance2(from, out) <= spanReach_ * spanReach_;
  }
  // a and b are neighbours; the chord runs from `span` cells beyond b to `span` cells beyond a
  // (or fewer, where the surface ends sooner).
  // Along a line of pixels a plane's inverse depth is affine, so the chord's depth over the
  // junction is the mean of its ends' inverse depths; the junction lying farther than the chord
  // by more than creaseDepthM is a valley: a concave crease.
  bool concaveCrease(int a, int b) const {
    const int step = b - a;
    for (int k = span_; k >= 1; k /= 2) {
      int farA = 0, farB = 0;
      if (!usable(a, -step, k, farA) || !usable(b, step, k, farB)) continue;
      const double chord = 0.5 * (1.0 / points_[static_cast<size_t>(farA)].z + 1.0 / points_[static_cast<size_t>(farB)].z);
      const double junction = 0.5 * (1.0 / points_[static_cast<size_t>(a)].z + 1.0 / points_[static_cast<size_t>(b)].z);
      // Near an object's border the full span may not exist: a shorter chord is held to a
      // proportionally shallower valley, so that a crease does not leak round its ends.
      return 1.0 / junction - 1.0 / chord > creaseDepth_ * k / span_;
    }
    return false;  // no surface on both sides to judge by
  }

  const Grid& grid_;
  const Cloud& points_;
  double tolerance2_, step2_, colour2_;
  int span_;
  double creaseDepth_, spanReach_;
};

// Components of at least `minCells` are objects. A smaller one (a strip along a crease, a handle
// cut off by its concave junction) joins the object it touches along most cell edges within the
// cluster tolerance, so that masks keep the pixels the crease test cut off; one that touches no
// object is noise and dropped. Returns the objects' cell indices, largest first.
std::vector<std::vector<int>> attachFragments(const Grid& grid, const pcl::PointCloud<pcl::Label>& labels,
                                              const std::vector<pcl::PointIndices>& components,
                                              size_t minCells, double toleranceM) {
  const auto isObject = [&](std::uint32_t c) { return c < components.size() && components[c].indices.size() >= minCells; };
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> touching;  // (fragment, object) -> edges
  const double tolerance2 = toleranceM * toleranceM;
  const auto& cells = *grid.cells;
  const auto visit = [&](size_t a, size_t b) {
    const std::uint32_t ca = labels[a].label, cb = labels[b].label;
    if (ca == cb || ca >= components.size() || cb >= components.size() || isObject(ca) == isObject(cb)) return;
    const Eigen::Vector3f d = cells[a].getVector3fMap() - cells[b].getVector3fMap();
    if (d.squaredNorm() > tolerance2) return;
    ++touching[isObject(ca) ? std::make_pair(cb, ca) : std::make_pair(ca, cb)];
  };
  const size_t w = static_cast<size_t>(grid.width);
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i % w > 0) visit(i, i - 1);
    if (i >= w) visit(i, i - w);
  }
  std::map<std::uint32_t, std::pair<std::uint32_t, int>> owner;  // fragment -> (object, edges)
  for (const auto& [pair, edges] : touching) {
    auto& best = owner.try_emplace(pair.first, pair.second, 0).first->second;
    if (edges > best.second) best = {pair.second, edges};
  }
  std::map<std::uint32_t, std::vector<int>> objects;
  for (std::uint32_t c = 0; c < components.size(); ++c)
    if (isObject(c)) objects[c] = components[c].indices;
  for (const auto& [fragment, best] : owner) {
    auto& members = objects[best.first];
    members.insert(members.end(), components[fragment].indices.begin(), components[fragment].indices.end());
  }
  std::vector<std::vector<int>> out;
  for (auto& [c, members] : objects) out.push_back(std::move(members));
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

}  // namespace

TabletopSegmenter::TabletopSegmenter(TabletopParams params, ObjectNaming naming)
    : params_(params), naming_(std::move(naming)) {}

Result<Segmentation> TabletopSegmenter::segment(const Frame& frame) {
  auto scene = tabletop_detail::findTable(frame, params_);
  if (!scene) return Error{scene.error()};
  const Table& table = scene->table;
  const int stride = std::max(1, params_.sampleStride);
  const Grid grid = objectBand(frame, table, params_, stride);
  if (grid.bandCells == 0)
    return makeError("tabletop segmenter: nothing stands on the table within " +
                     formatGeneral(params_.maxDepthM, 3) + " m of the camera in " + frame.source);

  auto comparator = pcl::make_shared<ObjectEdgeComparator>(grid, params_);
  comparator->setInputCloud(grid.cells);
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> components(comparator);
  components.setInputCloud(grid.cells);
  pcl::PointCloud<pcl::Label> labels;
  std::vector<pcl::PointIndices> found;
  components.segment(labels, found);

  const size_t minCells = static_cast<size_t>(std::max(10, params_.minClusterPoints / (stride * stride)));
  std::vector<std::vector<cv::Point>> clusters;
  for (const auto& members : attachFragments(grid, labels, found, minCells, params_.clusterToleranceM)) {
    clusters.emplace_back();
    for (int i : members) clusters.back().emplace_back((i % grid.width) * stride, (i / grid.width) * stride);
  }
  if (clusters.empty()) return makeError("tabletop segmenter: no object cluster is large enough");
  return tabletop_detail::labelObjects(frame, std::move(clusters), table, params_, naming_);
}

}  // namespace gw::segmentation
