// The large planes of an organized frame and the cells standing above its supports (see the header).
#include "segmentation/scene_planes.h"

#include "preprocess/preprocess.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::segmentation::tabletop_detail {
namespace {

// RANSAC scores its hypotheses on every 4th point, and the winner is refit to all: a plane large
// enough to matter wins as surely, at a quarter of the cost.
constexpr int kRansacEvery = 4;
constexpr double kMinPlaneWidthM = 0.6;  // a chair's back, a box's top are narrower

Table tableOf(const Eigen::Vector4d& plane) {
  Table t;
  t.plane = plane;
  const Eigen::Vector3d n = plane.head<3>();
  t.e1 = n.unitOrthogonal();
  t.e2 = n.cross(t.e1);
  t.origin = -plane[3] * n;
  return t;
}

// The surface one grid cell of depth z sees on a plane with unit normal n (the pixel footprint
// divided by the cosine of the viewing angle, at most 10 times).
double cellArea(const pcl::PointXYZ& p, const Eigen::Vector3d& n, double fx, double fy, int stride) {
  const Eigen::Vector3d ray = Eigen::Vector3d(p.x, p.y, p.z).normalized();
  const double cosine = std::max(0.1, std::abs(ray.dot(n)));
  const double side = stride * static_cast<double>(p.z);
  return side * side / (fx * fy) / cosine;
}

}  // namespace

bool knowsCameraToBase(const Frame& frame) { return !frame.cameraToBase.isApprox(Eigen::Isometry3d::Identity(), 1e-9); }

Result<ScenePlaneSet> findScenePlanes(const Frame& frame, const TabletopParams& params) {
  if (frame.fromLidar())
    return makeError("tabletop segmenter: needs an organized RGB-D frame, " + frame.source + " is a LiDAR scan");
  ScenePlaneSet set;
  set.stride = std::max(1, params.sampleStride);
  set.width = (frame.width() + set.stride - 1) / set.stride;
  set.height = (frame.height() + set.stride - 1) / set.stride;
  set.points = samplePoints(frame, set.stride);
  if (params.maxRangeM > 0) {
    SampledPoints near;
    for (size_t i = 0; i < set.points.cloud->size(); ++i)
      if ((*set.points.cloud)[i].getVector3fMap().norm() <= params.maxRangeM) {
        near.cloud->push_back((*set.points.cloud)[i]);
        near.pixel.push_back(set.points.pixel[i]);
      }
    set.points = std::move(near);
  }
  const Cloud& all = *set.points.cloud;
  if (all.size() < 200) return makeError("tabletop segmenter: too few 3D points in " + frame.source);
  set.owner = cv::Mat(set.height, set.width, CV_8U, cv::Scalar(0));
  const double fx = frame.K.fx > 0 ? frame.K.fx : 525, fy = frame.K.fy > 0 ? frame.K.fy : 525;
  const bool calibrated = knowsCameraToBase(frame);
  if (calibrated) set.up = frame.cameraToBase.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double cosTilt = std::cos(params.supportTiltDeg * M_PI / 180.0);

  // `remaining`: the points on no plane yet; `pool`: those RANSAC still draws from (less the
  // cells of planes that proved to be no more than small pieces).
  std::vector<int> remaining(all.size());
  for (size_t i = 0; i < remaining.size(); ++i) remaining[i] = static_cast<int>(i);
  std::vector<int> pool = remaining;
  int tries = 0, rejected = 0;  // attempts, and those in a row that gave no plane
  cv::Mat mask(set.height, set.width, CV_8U), regions;
  std::vector<double> regionArea;
  for (int k = 0; k < std::max(1, params.maxPlanes) && k < 250 && tries < params.maxPlanes + 2; ++tries) {
    if (pool.size() < 200 || (k > 0 && pool.size() * 20 < all.size())) break;  // little left for a plane
    Cloud::Ptr cloud;
    if (k == 0 && tries == 0) {
      cloud = set.points.cloud;  // as the tabletop segmenter always fitted its table
    } else {
      cloud = pcl::make_shared<Cloud>();
      cloud->reserve(pool.size());
      for (int i : pool) cloud->push_back(all[static_cast<size_t>(i)]);
    }
    pcl::Indices inliers;
    // After the first plane RANSAC scores on every 16th point: what is left is a few planes
    // and the objects, and a plane worth keeping holds thousands of cells.
    auto plane = preprocess::fitSupportPlane(cloud, params.planeDistanceM, inliers, 100,
                                             cloud == set.points.cloud ? kRansacEvery : 4 * kRansacEvery);
    if (!plane) break;
    const Eigen::Vector3d n = plane->head<3>();
    // The plane's cells (depth-scaled distance) among those on no plane yet, in regions.
    mask.setTo(0);
    for (int i : remaining) {
      const auto& p = all[static_cast<size_t>(i)];
      const double h = n.x() * p.x + n.y() * p.y + n.z() * p.z + (*plane)[3];
      // Within the object band's floor: a cell the band would take is never the plane's.
      if (std::abs(h) < std::min(params.planeDistanceM, params.minHeightM) * noiseScale(p.z)) {
        const cv::Point& px = set.points.pixel[static_cast<size_t>(i)];
        mask.at<uchar>(px.y / set.stride, px.x / set.stride) = 255;
      }
    }
    const int count = cv::connectedComponents(mask, regions, 8, CV_32S);
    regionArea.assign(static_cast<size_t>(count), 0.0);
    // Per region the moments of its cells' coordinates in the plane: a region narrower than
    // kMinPlaneWidthM across (a strip of a curved surface, a person, a post) is no plane.
    Table t = tableOf(*plane);
    for (int i : remaining) {
      const cv::Point& px = set.points.pixel[static_cast<size_t>(i)];
      const int r = regions.at<int>(px.y / set.stride, px.x / set.stride);
      if (r > 0) regionArea[static_cast<size_t>(r)] += cellArea(all[static_cast<size_t>(i)], n, fx, fy, set.stride);
    }
    // The width only of the regions large enough to keep (the first plane keeps every region).
    std::vector<Eigen::Matrix<double, 6, 1>> moments(static_cast<size_t>(count), Eigen::Matrix<double, 6, 1>::Zero());
    bool anyLarge = false;
    for (size_t r = 1; r < regionArea.size(); ++r) anyLarge = anyLarge || regionArea[r] >= params.minPlaneAreaM2;
    for (size_t i = 0; k > 0 && anyLarge && i < remaining.size(); ++i) {
      const cv::Point& px = set.points.pixel[static_cast<size_t>(remaining[i])];
      const int r = regions.at<int>(px.y / set.stride, px.x / set.stride);
      if (r == 0 || regionArea[static_cast<size_t>(r)] < params.minPlaneAreaM2) continue;
      const auto& p = all[static_cast<size_t>(remaining[i])];
      const cv::Point2f q = t.inPlane(Eigen::Vector3d(p.x, p.y, p.z));
      moments[static_cast<size_t>(r)] += (Eigen::Matrix<double, 6, 1>() << 1, q.x, q.y, double(q.x) * q.x, double(q.x) * q.y, double(q.y) * q.y).finished();
    }
    for (size_t r = 1; r < regionArea.size() && k > 0; ++r) {
      if (regionArea[r] < params.minPlaneAreaM2) continue;  // too small whatever its width
      const auto& m = moments[r];
      if (m[0] < 3) { regionArea[r] = 0; continue; }
      const double mu = m[1] / m[0], mv = m[2] / m[0];
      Eigen::Matrix2d cov;
      cov << m[3] / m[0] - mu * mu, m[4] / m[0] - mu * mv, m[4] / m[0] - mu * mv, m[5] / m[0] - mv * mv;
      const double narrow = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0]));
      if (std::sqrt(12.0) * narrow < kMinPlaneWidthM) regionArea[r] = 0;  // a uniform strip of width w: sigma w / sqrt(12)
    }
    ScenePlane info;
    info.planeCamera = *plane;
    std::vector<int> kept;
    kept.reserve(remaining.size());
    for (int i : remaining) {
      const cv::Point& px = set.points.pixel[static_cast<size_t>(i)];
      const int r = regions.at<int>(px.y / set.stride, px.x / set.stride);
      // The first plane is the largest in view (the table of a tabletop, however broken up by
      // holes): all of its regions are scene. The others must be large to be more than a face.
      if (r > 0 && (k == 0 || regionArea[static_cast<size_t>(r)] >= params.minPlaneAreaM2)) {
        set.owner.at<uchar>(px.y / set.stride, px.x / set.stride) = static_cast<uchar>(k + 1);
        ++info.cells;
      } else {
        kept.push_back(i);
      }
    }
    for (size_t r = 1; r < regionArea.size(); ++r)
      if (k == 0 || regionArea[r] >= params.minPlaneAreaM2) info.areaM2 += regionArea[r];
    if (info.cells == 0) {
      // Only small pieces lie on it: no plane of the scene. RANSAC looks elsewhere next.
      std::vector<int> rest;
      for (int i : pool) {
        const cv::Point& px = set.points.pixel[static_cast<size_t>(i)];
        if (mask.at<uchar>(px.y / set.stride, px.x / set.stride) == 0) rest.push_back(i);
      }
      if (rest.size() == pool.size() || ++rejected == 2) break;
      pool = std::move(rest);
      continue;
    }
    if (k == 0 && !calibrated && n.dot(Eigen::Vector3d(0, -1, 0)) > std::cos(60.0 * M_PI / 180.0)) set.up = n;
    info.support = n.dot(set.up) > cosTilt;
    // The hull of the plane's inliers: for the first plane all of them (the table as the tabletop
    // segmenter always had it), for the others those on its surface.
    std::vector<cv::Point2f> flat;
    flat.reserve(inliers.size());
    for (int i : inliers) {
      const size_t j = cloud == set.points.cloud ? static_cast<size_t>(i) : static_cast<size_t>(pool[static_cast<size_t>(i)]);
      const cv::Point& px = set.points.pixel[j];
      if (k > 0 && set.owner.at<uchar>(px.y / set.stride, px.x / set.stride) != k + 1) continue;
      const auto& p = all[j];
      flat.push_back(t.inPlane(Eigen::Vector3d(p.x, p.y, p.z)));
    }
    if (flat.size() >= 3) cv::convexHull(hullCandidates(flat), t.hull);
    if (t.hull.size() < 3) info.support = false;  // no extent to stand on
    set.planes.push_back(std::move(t));
    set.info.push_back(info);
    remaining = std::move(kept);
    std::vector<int> rest;
    for (int i : pool) {
      const cv::Point& px = set.points.pixel[static_cast<size_t>(i)];
      if (set.owner.at<uchar>(px.y / set.stride, px.x / set.stride) == 0) rest.push_back(i);
    }
    pool = std::move(rest);
    rejected = 0;
    ++k;
  }
  if (set.planes.empty()) return makeError("tabletop segmenter: found no supporting plane (table) in " + frame.source);
  // A camera_to_base whose z is not up (a world frame with y up, as ICL-NUIM's): no plane lies
  // level in it, and up is taken from the view as for an uncalibrated frame.
  bool anySupport = false;
  for (const auto& info : set.info) anySupport = anySupport || info.support;
  if (!anySupport && calibrated) {
    const Eigen::Vector3d first = set.planes.front().plane.head<3>();
    set.up = first.dot(Eigen::Vector3d(0, -1, 0)) > std::cos(60.0 * M_PI / 180.0) ? first : Eigen::Vector3d(0, -1, 0);
    for (size_t k = 0; k < set.planes.size(); ++k)
      set.info[k].support = set.planes[k].hull.size() >= 3 && set.planes[k].plane.head<3>().dot(set.up) > cosTilt;
  }
  return set;
}

StandingCells standingCells(const Frame& frame, const ScenePlaneSet& set, const TabletopParams& params) {
  StandingCells out;
  out.support = cv::Mat(set.height, set.width, CV_32S, cv::Scalar(-1));
  out.height = cv::Mat(set.height, set.width, CV_32F, cv::Scalar(0));
  const size_t n = set.planes.size();
  std::vector<size_t> supports;
  for (size_t s = 0; s < n; ++s)
    if (set.info[s].support) supports.push_back(s);
  out.maxHeight.assign(n, 0.0);
  if (supports.empty()) return out;

  // The workspace: the box given, else with a calibration the arm's reach above the first
  // (largest) support, else none.
  out.workspace = params.workspace;
  if (!out.workspace && knowsCameraToBase(frame)) {
    const Eigen::Vector4d& pc = set.planes[supports.front()].plane;
    const Eigen::Vector3d nb = frame.cameraToBase.linear() * pc.head<3>();
    const double db = pc[3] - nb.dot(frame.cameraToBase.translation());
    if (std::abs(nb.z()) > 0.5) {
      const double z0 = -db / nb.z();  // the support's height under the base origin
      const double r = params.reachM;
      out.workspace = WorkspaceBox{Eigen::Vector3d(-r, -r, z0 - 0.05), Eigen::Vector3d(r, r, z0 + r)};
    }
  }
  // How high objects reach above each support: with a box, as high as the box; else up to
  // maxHeightM above a table (a support that has another support below it) and
  // maxHeightAboveFloorM above the lowest one.
  for (size_t s : supports) {
    if (out.workspace) {
      out.maxHeight[s] = std::numeric_limits<double>::infinity();
      continue;
    }
    // A point of the support: its hull's centre, lifted back into 3D.
    cv::Point2f c(0, 0);
    for (const auto& q : set.planes[s].hull) c += q;
    c *= 1.0f / static_cast<float>(set.planes[s].hull.size());
    const Eigen::Vector3d centre = set.planes[s].origin + set.planes[s].e1 * c.x + set.planes[s].e2 * c.y;
    bool above = false;
    for (size_t t : supports)
      if (t != s && set.planes[t].plane.head<3>().dot(set.up) > 0 && set.planes[t].height(centre) > 0.2) above = true;
    out.maxHeight[s] = above ? params.maxHeightM : params.maxHeightAboveFloorM;
  }

  const int stride = set.stride;
  const Cloud& all = *set.points.cloud;
  for (size_t i = 0; i < all.size(); ++i) {
    const cv::Point& px = set.points.pixel[i];
    const int gx = px.x / stride, gy = px.y / stride;
    if (set.owner.at<uchar>(gy, gx) != 0) continue;
    const auto& p = all[i];
    const Eigen::Vector3d q(p.x, p.y, p.z);
    const double minHeight = params.minHeightM * noiseScale(p.z);
    int best = -1;
    double bestHeight = 0;
    for (size_t s : supports) {
      const double h = set.planes[s].height(q);
      if (h < minHeight || h > out.maxHeight[s] || (best >= 0 && h >= bestHeight)) continue;
      if (!set.planes[s].overTable(q)) continue;
      best = static_cast<int>(s);
      bestHeight = h;
    }
    if (best < 0) continue;
    if (out.workspace && !out.workspace->contains(frame.cameraToBase * q)) continue;
    out.support.at<int>(gy, gx) = best;
    out.height.at<float>(gy, gx) = static_cast<float>(bestHeight);
    ++out.count;
  }
  return out;
}

}  // namespace gw::segmentation::tabletop_detail
