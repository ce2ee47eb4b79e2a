// The organized tabletop segmenter: table plane by RANSAC, the grid cells above the table, and
// PCL's OrganizedConnectedComponentSegmentation on the image grid with an edge comparator that
// keeps touching objects apart where their surfaces meet in a concave crease or a colour edge.
// Work is done on every `sampleStride`-th pixel; masks are grown back to full resolution.
#include "segmentation/segmentation.h"
#include "segmentation/scene_planes.h"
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
using tabletop_detail::noiseScale;
using tabletop_detail::ScenePlaneSet;
using tabletop_detail::spacingScale;
using tabletop_detail::StandingCells;
using tabletop_detail::Table;

// The sampled grid: one cell per `stride`-th pixel; cells that stand on no support are NaN.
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

Grid objectBand(const Frame& frame, const StandingCells& standing, int stride) {
  Grid g;
  g.stride = stride;
  g.width = standing.support.cols;
  g.height = standing.support.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  g.cells->resize(static_cast<size_t>(g.width) * static_cast<size_t>(g.height), pcl::PointXYZ(nan, nan, nan));
  g.cells->width = static_cast<std::uint32_t>(g.width);
  g.cells->height = static_cast<std::uint32_t>(g.height);
  g.cells->is_dense = false;
  g.colour.assign(g.cells->size(), cv::Vec3f(0, 0, 0));
  for (int y = 0; y < g.height; ++y) {
    const int* support = standing.support.ptr<int>(y);
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(y * stride);
    for (int x = 0; x < g.width; ++x) {
      if (support[x] < 0) continue;
      const cv::Vec3f& p = row[x * stride];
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
    // Farther away the cells lie farther apart and the depth is noisier: the thresholds grow
    // with depth beyond 1.3 m (spacingScale, noiseScale).
    const double z = points_[static_cast<size_t>(a)].z;
    const double spacing = spacingScale(z);
    const double d2 = distance2(a, b);
    if (d2 > tolerance2_ * spacing * spacing) return false;
    if (d2 > step2_ * spacing * spacing && colourDistance2(a, b) > colour2_) return false;
    return !concaveCrease(a, b, spacing, noiseScale(z));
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
  bool usable(int from, int step, int k, double spacing, int& out) const {
    const int x = from % grid_.width, y = from / grid_.width;
    const int dx = step == 1 ? k : step == -1 ? -k : 0;
    const int dy = step == grid_.width ? k : step == -grid_.width ? -k : 0;
    if (x + dx < 0 || x + dx >= grid_.width || y + dy < 0 || y + dy >= grid_.height) return false;
    out = from + step * k;
    const auto& p = points_[static_cast<size_t>(out)];
    return p.z == p.z && distance2(from, out) <= spanReach_ * spanReach_ * spacing * spacing;
  }
  // a and b are neighbours; the chord runs from `span` cells beyond b to `span` cells beyond a
  // (or fewer, where the surface ends sooner).
  // Along a line of pixels a plane's inverse depth is affine, so the chord's depth over the
  // junction is the mean of its ends' inverse depths; the junction lying farther than the chord
  // by more than creaseDepthM is a valley: a concave crease.
  bool concaveCrease(int a, int b, double spacing, double noise) const {
    const int step = b - a;
    for (int k = span_; k >= 1; k /= 2) {
      int farA = 0, farB = 0;
      if (!usable(a, -step, k, spacing, farA) || !usable(b, step, k, spacing, farB)) continue;
      const double chord = 0.5 * (1.0 / points_[static_cast<size_t>(farA)].z + 1.0 / points_[static_cast<size_t>(farB)].z);
      const double junction = 0.5 * (1.0 / points_[static_cast<size_t>(a)].z + 1.0 / points_[static_cast<size_t>(b)].z);
      // Near an object's border the full span may not exist: a shorter chord is held to a
      // proportionally shallower valley, so that a crease does not leak round its ends.
      return 1.0 / junction - 1.0 / chord > creaseDepth_ * noise * k / span_;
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
    const double spacing = spacingScale(cells[a].z);
    if (d.squaredNorm() > tolerance2 * spacing * spacing) return;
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

namespace {

constexpr double kJoinGapM = 0.1;

// The segmentation from the objects' cells (largest first): the `maxObjects` largest, numbered
// left to right by mean column; a pixel of a labelled cell takes its label when its own point
// stands in the band above the cell's support.
Segmentation labelCells(const Frame& frame, std::vector<std::vector<int>> objects, const Grid& grid,
                        const StandingCells& standing, const ScenePlaneSet& planes, const TabletopParams& params,
                        const ObjectNaming& naming) {
  if (static_cast<int>(objects.size()) > params.maxObjects) objects.resize(static_cast<size_t>(params.maxObjects));
  std::vector<std::pair<double, size_t>> order;
  for (size_t k = 0; k < objects.size(); ++k) {
    double sum = 0;
    for (int i : objects[k]) sum += i % grid.width;
    order.emplace_back(sum / static_cast<double>(objects[k].size()), k);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Segmentation out;
  cv::Mat cellLabel(grid.height, grid.width, CV_32S, cv::Scalar(0));
  for (size_t k = 0; k < order.size(); ++k) {
    ObjectInfo info = naming.infoFor(static_cast<int>(k) + 1);
    info.label = static_cast<int>(k) + 1;
    out.objects.push_back(info);
    for (int i : objects[order[k].second]) cellLabel.at<int>(i / grid.width, i % grid.width) = info.label;
  }
  const int stride = grid.stride;
  out.labels = cv::Mat(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  for (int v = 0; v < frame.height(); ++v) {
    const int* cells = cellLabel.ptr<int>(v / stride);
    const int* support = standing.support.ptr<int>(v / stride);
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    int* labels = out.labels.ptr<int>(v);
    for (int x = 0; x < grid.width; ++x) {
      const int k = cells[x];
      if (k == 0) continue;
      const size_t s = static_cast<size_t>(support[x]);
      const Eigen::Vector4d& plane = planes.planes[s].plane;
      for (int u = x * stride; u < std::min(frame.width(), x * stride + stride); ++u) {
        if (!(p[u][2] == p[u][2])) continue;
        if (params.maxRangeM > 0 && cv::norm(p[u]) > params.maxRangeM) continue;
        const double height = plane[0] * p[u][0] + plane[1] * p[u][1] + plane[2] * p[u][2] + plane[3];
        if (height >= params.minHeightM * noiseScale(p[u][2]) && height <= standing.maxHeight[s]) labels[u] = k;
      }
    }
  }
  return out;
}

}  // namespace

Result<Segmentation> TabletopSegmenter::segment(const Frame& frame) {
  if (frame.fromLidar()) return LidarClusterSegmenter(params_, naming_).segment(frame);
  auto planes = tabletop_detail::findScenePlanes(frame, params_);
  if (!planes) return Error{planes.error()};
  bool anySupport = false;
  for (const auto& p : planes->info) anySupport = anySupport || p.support;
  if (!anySupport)
    return makeError("tabletop segmenter: found no supporting plane (table, floor, shelf) in " + frame.source);
  const StandingCells standing = tabletop_detail::standingCells(frame, *planes, params_);
  const int stride = planes->stride;
  const Grid grid = objectBand(frame, standing, stride);
  if (grid.bandCells == 0)
    return makeError("tabletop segmenter: nothing stands on a support plane (table, floor, shelf)" +
                     std::string(standing.workspace ? " inside the workspace" : "") + " in " + frame.source);

  auto comparator = pcl::make_shared<ObjectEdgeComparator>(grid, params_);
  comparator->setInputCloud(grid.cells);
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> components(comparator);
  components.setInputCloud(grid.cells);
  pcl::PointCloud<pcl::Label> labels;
  std::vector<pcl::PointIndices> found;
  components.segment(labels, found);

  const size_t minCells = static_cast<size_t>(std::max(10, params_.minClusterPoints / (stride * stride)));
  // An object stands on its support: its lowest cell lies near the plane. A piece that does not
  // (a box's top cut off its front at a colour edge, a chair's seat above its legs) belongs to the
  // object it touches along most cell edges, once that one stands; a piece touching none that
  // stands (a lamp on a wall) is not an object.
  std::vector<std::vector<int>> pieces = attachFragments(grid, labels, found, minCells, params_.clusterToleranceM);
  const size_t n = pieces.size();
  std::vector<int> pieceOf(grid.cells->size(), -1), lowestCell(n, -1), group(n, -1);
  for (size_t k = 0; k < n; ++k) {
    float lowestHeight = std::numeric_limits<float>::infinity();
    for (int i : pieces[k]) {
      pieceOf[static_cast<size_t>(i)] = static_cast<int>(k);
      const float h = standing.height.at<float>(i / grid.width, i % grid.width);
      if (h < lowestHeight) lowestHeight = h, lowestCell[k] = i;
    }
    const double z = (*grid.cells)[static_cast<size_t>(lowestCell[k])].z;
    // A piece standing on the support is an object. So is one that floats within the near range
    // (1.3 m, where the thresholds are the tabletop's and a depth edge is an object's boundary):
    // a headphone hanging on its stand, a mug on a shelf bracket. Farther out, noise cuts objects
    // into pieces, and a floating one joins what it belongs to (below).
    if (lowestHeight <= std::max(0.1, 4 * params_.minHeightM * noiseScale(z)) || spacingScale(z) <= 1.0)
      group[k] = static_cast<int>(k);
  }
  std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> box(n, {Eigen::Vector3f::Constant(1e9f), Eigen::Vector3f::Constant(-1e9f)});
  for (size_t k = 0; k < n; ++k)
    for (int i : pieces[k]) {
      const Eigen::Vector3f p = (*grid.cells)[static_cast<size_t>(i)].getVector3fMap();
      box[k].first = box[k].first.cwiseMin(p);
      box[k].second = box[k].second.cwiseMax(p);
    }
  std::map<std::pair<int, int>, int> touching;  // (piece, piece), first < second -> cell edges
  {
    const auto& cells = *grid.cells;
    const double tolerance2 = params_.clusterToleranceM * params_.clusterToleranceM;
    const auto visit = [&](size_t a, size_t b) {
      const int pa = pieceOf[a], pb = pieceOf[b];
      if (pa < 0 || pb < 0 || pa == pb) return;
      const double spacing = spacingScale(cells[a].z);
      if ((cells[a].getVector3fMap() - cells[b].getVector3fMap()).squaredNorm() > tolerance2 * spacing * spacing) return;
      ++touching[{std::min(pa, pb), std::max(pa, pb)}];
    };
    const size_t w = static_cast<size_t>(grid.width);
    for (size_t i = 0; i < cells.size(); ++i) {
      if (pieceOf[i] < 0) continue;
      if (i % w > 0) visit(i, i - 1);
      if (i >= w) visit(i, i - w);
    }
  }
  for (bool changed = true; changed;) {  // floating pieces join, nearest the ground first
    changed = false;
    for (size_t k = 0; k < n; ++k) {
      if (group[k] >= 0) continue;
      int best = -1, bestEdges = 0;
      for (const auto& [pair, edges] : touching) {
        const int other = pair.first == static_cast<int>(k) ? pair.second : pair.second == static_cast<int>(k) ? pair.first : -1;
        if (other < 0 || group[static_cast<size_t>(other)] < 0 || edges <= bestEdges) continue;
        best = group[static_cast<size_t>(other)], bestEdges = edges;
      }
      if (best < 0) {
        // Touching none (the surface between them unseen: a chair's seat at a grazing angle
        // between its back and its legs): the nearest one whose box is within kJoinGapM.
        double nearest = kJoinGapM * spacingScale(box[k].first.z());
        for (size_t j = 0; j < n; ++j) {
          if (j == k || group[j] < 0) continue;
          const Eigen::Vector3f gap = (box[j].first - box[k].second).cwiseMax(box[k].first - box[j].second).cwiseMax(0.0f);
          if (gap.norm() < nearest) nearest = gap.norm(), best = group[j];
        }
      }
      if (best >= 0) group[k] = best, changed = true;
    }
  }
  std::vector<std::vector<int>> objects;
  std::vector<int> objectsOn(planes->planes.size(), 0);
  for (size_t k = 0; k < n; ++k) {
    if (group[k] != static_cast<int>(k)) continue;
    std::vector<int> members = pieces[k];
    for (size_t j = 0; j < n; ++j)
      if (j != k && group[j] == static_cast<int>(k)) members.insert(members.end(), pieces[j].begin(), pieces[j].end());
    const int lowest = lowestCell[k];
    ++objectsOn[static_cast<size_t>(standing.support.at<int>(lowest / grid.width, lowest % grid.width))];
    objects.push_back(std::move(members));
  }
  std::stable_sort(objects.begin(), objects.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  if (objects.empty()) return makeError("tabletop segmenter: no object cluster is large enough");
  Segmentation out = labelCells(frame, std::move(objects), grid, standing, *planes, params_, naming_);
  // The main support: the one most objects stand on (the first found of those, the largest).
  size_t main = 0;
  for (size_t s = 0; s < objectsOn.size(); ++s)
    if (objectsOn[s] > objectsOn[main]) main = s;
  out.tablePlaneCamera = planes->planes[main].plane;
  out.planes = planes->info;
  for (size_t s = 0; s < out.planes.size(); ++s) out.planes[s].objects = objectsOn[s];
  out.workspace = standing.workspace;
  return out;
}

}  // namespace gw::segmentation
