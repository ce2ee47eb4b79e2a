#include "plan/obstacles.h"

#include "sensors/cloud_blob.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gw::plan {

struct ObstacleCloud::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;

  void build() {
    cloud->width = static_cast<std::uint32_t>(cloud->size());
    cloud->height = 1;
    cloud->is_dense = true;
    if (!cloud->empty()) tree.setInputCloud(cloud);
  }
};

ObstacleCloud::ObstacleCloud() : impl_(std::make_unique<Impl>()) {}
ObstacleCloud::~ObstacleCloud() = default;

std::size_t ObstacleCloud::size() const { return impl_->cloud->size(); }

std::vector<Eigen::Vector3d> ObstacleCloud::points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->cloud->size());
  for (const auto& p : *impl_->cloud) out.emplace_back(p.x, p.y, p.z);
  return out;
}

Result<std::vector<LabelledPoint>> loadLabelledPoints(const std::string& pcdPath) {
  constexpr std::uint64_t kMaxFileBytes = 512ull * 1024 * 1024;
  auto header = sensors::readPcdHeader(pcdPath, kMaxFileBytes);
  if (!header) return Error{header.error()};
  const std::size_t count = static_cast<std::size_t>(header->width) * header->height;
  if (count > ObstacleCloud::kMaxPoints)
    return makeError(pcdPath + ": more than " + std::to_string(ObstacleCloud::kMaxPoints) + " points");
  std::vector<LabelledPoint> out;
  if (count == 0) return out;
  auto blob = sensors::readPcdBlob(pcdPath, kMaxFileBytes);
  if (!blob) return Error{blob.error()};
  auto columns = sensors::extractCloud(*blob, false, pcdPath);
  if (!columns) return Error{columns.error()};
  // The label column, checked as extractCloud checks x, y and z: inside point_step, and the
  // data as large as width x height points.
  const pcl::PCLPointField* label = nullptr;
  for (const auto& f : blob->fields)
    if (f.name == "label") label = &f;
  if (!label || label->count != 1 ||
      (label->datatype != pcl::PCLPointField::UINT32 && label->datatype != pcl::PCLPointField::INT32))
    return makeError(pcdPath + ": the PCD file has no 32-bit integer label field");
  const std::size_t points = columns->xyz.size();
  if (static_cast<std::uint64_t>(label->offset) + 4 > blob->point_step ||
      static_cast<std::uint64_t>(blob->point_step) * points > blob->data.size())
    return makeError(pcdPath + ": the label field lies outside the point data");
  out.reserve(points);
  for (std::size_t i = 0; i < points; ++i) {
    const Eigen::Vector3f& p = columns->xyz[i];
    if (!p.allFinite()) continue;
    std::uint32_t l = 0;
    std::memcpy(&l, blob->data.data() + i * blob->point_step + label->offset, 4);
    out.push_back({l, p.cast<double>()});
  }
  return out;
}

Result<std::shared_ptr<ObstacleCloud>> ObstacleCloud::load(const std::string& pcdPath) {
  // The sensors stage's bounded reader: header checked before PCL allocates or reads anything.
  constexpr std::uint64_t kMaxFileBytes = 1024ull * 1024 * 1024;
  auto header = sensors::readPcdHeader(pcdPath, kMaxFileBytes);
  if (!header) return Error{header.error()};
  bool hasX = false, hasY = false, hasZ = false;
  for (const auto& f : header->fields) {
    hasX |= f.name == "x";
    hasY |= f.name == "y";
    hasZ |= f.name == "z";
  }
  if (!hasX || !hasY || !hasZ) return makeError(pcdPath + ": the PCD file has no x, y, z fields");
  const std::size_t count = static_cast<std::size_t>(header->width) * header->height;
  if (count > kMaxPoints)
    return makeError(pcdPath + ": more than " + std::to_string(kMaxPoints) + " points");
  if (count == 0) return std::shared_ptr<ObstacleCloud>(new ObstacleCloud());
  auto blob = sensors::readPcdBlob(pcdPath, kMaxFileBytes);
  if (!blob) return Error{blob.error()};
  auto columns = sensors::extractCloud(*blob, false, pcdPath);
  if (!columns) return Error{columns.error()};
  return fromPoints(columns->xyz);
}

std::shared_ptr<ObstacleCloud> ObstacleCloud::fromPoints(
    const std::vector<Eigen::Vector3f>& points) {
  std::shared_ptr<ObstacleCloud> out(new ObstacleCloud());
  for (const auto& p : points)
    if (p.allFinite() && out->impl_->cloud->size() < kMaxPoints)
      out->impl_->cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  out->impl_->build();
  return out;
}

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, double* along) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  if (along) *along = t;
  return (a + t * ab - p).norm();
}

SegmentClearance ObstacleCloud::clearance(
    const Eigen::Vector3d& a, const Eigen::Vector3d& b, double clearance, double collision,
    const std::function<bool(const Eigen::Vector3d&)>& excluded) const {
  SegmentClearance out;
  if (impl_->cloud->empty() || !(clearance > 0) || !a.allFinite() || !b.allFinite()) return out;
  // Samples every `step` along the segment with radius clearance + step / 2 find every point
  // within `clearance` of the segment: its nearest segment point is at most step / 2 from a sample.
  const double length = (b - a).norm();
  constexpr double kMaxSamples = 10000;
  const double step = std::max({clearance / 2, length / kMaxSamples, 1e-4});
  const double radius = clearance + step / 2;
  const int samples = static_cast<int>(std::ceil(length / step)) + 1;
  std::vector<int> candidates, found;
  std::vector<float> distances;
  for (int s = 0; s < samples; ++s) {
    const double t = samples > 1 ? static_cast<double>(s) / (samples - 1) : 0.0;
    const Eigen::Vector3d q = a + t * (b - a);
    const pcl::PointXYZ query(static_cast<float>(q.x()), static_cast<float>(q.y()),
                              static_cast<float>(q.z()));
    if (impl_->tree.radiusSearch(query, radius, found, distances) > 0)
      candidates.insert(candidates.end(), found.begin(), found.end());
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (int idx : candidates) {
    const auto& pt = (*impl_->cloud)[static_cast<std::size_t>(idx)];
    const Eigen::Vector3d p(pt.x, pt.y, pt.z);
    double along = 0;
    const double d = pointSegmentDistance(p, a, b, &along);
    if (d >= clearance || (excluded && excluded(p))) continue;
    ++out.pointsWithin;
    if (d < collision) ++out.pointsColliding;
    if (d < out.minDistance) {
      out.minDistance = d;
      out.closest = p;
      out.along = along;
    }
  }
  return out;
}

}  // namespace gw::plan
