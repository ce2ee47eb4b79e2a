// Ground / table removal. The cone-cell method follows the paper: the camera frustum is divided
// into cells by viewing direction, a PCA plane is fitted per cell, and the points of flat cells
// that agree with the support plane are removed. RANSAC (PCL) gives that support plane and is
// also offered on its own.
#include "preprocess/preprocess.h"

#include <Eigen/Eigenvalues>
#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::preprocess {
namespace {

Result<Eigen::Vector4d> ransacPlane(const Frame& frame, double threshold) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int v = 0; v < frame.height(); v += 2)
    for (int u = 0; u < frame.width(); u += 2)
      if (frame.hasPoint(u, v)) {
        const cv::Vec3f& p = frame.xyz.at<cv::Vec3f>(v, u);
        cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
      }
  if (cloud->size() < 100) return makeError(frame.source + ": too few 3D points to find a ground plane");
  pcl::Indices inliers;
  auto plane = fitSupportPlane(cloud, threshold, inliers, 50);
  if (!plane) return makeError(frame.source + ": no ground or table plane found");
  return plane;
}

struct CellStats {
  double n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sumOuter = Eigen::Matrix3d::Zero();
  bool ground = false;
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
};

// Whether `q` lies within `threshold` of the plane (a, b, c, d), as PCL 1.13's plane model
// decides it in selectWithinDistance and countWithinDistance: a packed product of (x, y, z, 1)
// and the plane, summed as (xa + zc) + (yb + d) in single precision, compared in double.
inline bool nearPlane(const pcl::PointXYZ& q, float a, float b, float c, float d, double threshold) {
  const float s = (q.x * a + q.z * c) + (q.y * b + d);
  return static_cast<double>(std::abs(s)) < threshold;
}

// How many of the model's points lie within `threshold` of a plane: PCL 1.13's
// countWithinDistance (its Standard variant, which Debian's library runs), in a loop the
// compiler keeps free of PCL's per-call indirections.
// `step` > 1 counts every step-th of the indices only.
size_t countPlaneInliers(const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::Indices& indices,
                         const Eigen::VectorXf& plane, double threshold, size_t step = 1) {
  const float a = plane[0], b = plane[1], c = plane[2], d = plane[3];
  const pcl::PointXYZ* __restrict p = cloud.points.data();
  const int* __restrict index = indices.data();
  size_t n = 0;
  for (size_t i = 0; i < indices.size(); i += step) n += nearPlane(p[index[i]], a, b, c, d, threshold) ? 1 : 0;
  return n;
}

// PCL's plane model, scoring RANSAC's hypotheses with countPlaneInliers, and a preemptive test
// first: once a hypothesis holds kPreemptAfter points, each later one is counted on every
// kPreemptStep-th point, and one whose estimate from that count is under half the best count so
// far loses at once (RANSAC keeps a hypothesis only when it beats the best, so the estimate it
// returns, under the best, changes nothing). Where the plane is a small part of the view (a floor
// seen across a room, 24 % of it) RANSAC runs all its iterations, and most hypotheses are
// hopeless: they cost a sixteenth. A hypothesis near the best is counted in full, so the winner
// and its count are those of the plain count but for a hypothesis whose sample holds less than
// half its share of inliers: for the thousands of points a plane worth finding has, never seen.
class PlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  using pcl::SampleConsensusModelPlane<pcl::PointXYZ>::SampleConsensusModelPlane;
  std::size_t countWithinDistance(const Eigen::VectorXf& plane, const double threshold) const override {
    if (!isModelValid(plane)) return 0;
    if (best_ >= kPreemptAfter) {
      const size_t estimate = countPlaneInliers(*input_, *indices_, plane, threshold, kPreemptStep) * kPreemptStep;
      if (2 * estimate < best_) return estimate;
    }
    const size_t n = countPlaneInliers(*input_, *indices_, plane, threshold);
    best_ = std::max(best_, n);
    return n;
  }

 private:
  static constexpr size_t kPreemptAfter = 320, kPreemptStep = 16;
  mutable size_t best_ = 0;  // RANSAC in PCL 1.13 scores on one thread unless given threads
};

}  // namespace

void planeInliers(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::VectorXf& plane, double thresholdM,
                  pcl::Indices& inliers) {
  // PCL 1.13's SampleConsensusModelPlane::selectWithinDistance's test (nearPlane): the same
  // inliers, without its per-point bookkeeping (a vector of distances), in a loop over the points.
  inliers.clear();
  if (plane.size() != 4) return;
  const float a = plane[0], b = plane[1], c = plane[2], d = plane[3];
  const size_t n = cloud.size();
  inliers.resize(n);
  const pcl::PointXYZ* __restrict p = cloud.points.data();
  int* __restrict out = inliers.data();
  size_t kept = 0;
  for (size_t i = 0; i < n; ++i) {
    out[kept] = static_cast<int>(i);
    kept += nearPlane(p[i], a, b, c, d, thresholdM) ? 1 : 0;
  }
  inliers.resize(kept);
}

Result<Eigen::Vector4d> fitSupportPlane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                                        double thresholdM, pcl::Indices& inliers, size_t minInliers,
                                        int ransacEvery) {
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr hypotheses = cloud;
  if (ransacEvery > 1) {
    auto every = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    every->reserve(cloud->size() / static_cast<size_t>(ransacEvery) + 1);
    for (size_t i = 0; i < cloud->size(); i += static_cast<size_t>(ransacEvery)) every->push_back((*cloud)[i]);
    hypotheses = every;
  }
  // What pcl::SACSegmentation (plane, RANSAC, 300 iterations, coefficients optimised) does,
  // step by step, with the plane model's scoring of each hypothesis in a plain loop.
  pcl::Indices all(hypotheses->size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  auto scored = pcl::make_shared<PlaneModel>(hypotheses, all, false);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(scored, thresholdM);
  ransac.setMaxIterations(300);
  if (!ransac.computeModel(0)) return makeError("no supporting plane found");
  ransac.getInliers(inliers);
  Eigen::VectorXf best(4), optimised(4);
  ransac.getModelCoefficients(best);
  if (best.size() != 4) return makeError("no supporting plane found");
  scored->optimizeModelCoefficients(inliers, best, optimised);
  planeInliers(*hypotheses, optimised, thresholdM, inliers);
  pcl::ModelCoefficients c;
  c.values.assign(optimised.data(), optimised.data() + 4);
  if (ransacEvery > 1) {
    // The winner refit by least squares to its inliers among all the points, as SACSegmentation
    // refits it to the sampled ones, and the inliers taken again from the refit plane.
    if (inliers.size() * static_cast<size_t>(ransacEvery) < minInliers) return makeError("no supporting plane found");
    pcl::SampleConsensusModelPlane<pcl::PointXYZ> model(cloud);
    Eigen::VectorXf coefficients(4), refined(4);
    coefficients << c.values[0], c.values[1], c.values[2], c.values[3];
    planeInliers(*cloud, coefficients, thresholdM, inliers);
    model.optimizeModelCoefficients(inliers, coefficients, refined);
    planeInliers(*cloud, refined, thresholdM, inliers);
    for (int k = 0; k < 4; ++k) c.values[static_cast<size_t>(k)] = refined[k];
  }
  if (inliers.size() < minInliers) return makeError("no supporting plane found");
  Eigen::Vector4d plane(c.values[0], c.values[1], c.values[2], c.values[3]);
  plane /= plane.head<3>().norm();
  if (plane[3] < 0) plane = -plane;
  return plane;
}

Result<GroundResult> removeGroundRansac(Frame& frame, double thresholdM) {
  auto plane = ransacPlane(frame, thresholdM);
  if (!plane) return Error{plane.error()};
  GroundResult out;
  out.plane = *plane;
  out.removed = cv::Mat(frame.height(), frame.width(), CV_8U, cv::Scalar(0));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v)) continue;
      if (std::abs(plane->head<3>().dot(frame.pointCamera(u, v)) + (*plane)[3]) > thresholdM) continue;
      frame.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(nan, nan, nan);
      if (frame.fromLidar()) frame.lidarIndex.at<int>(v, u) = -1;
      out.removed.at<uchar>(v, u) = 255;
      ++out.removedPoints;
    }
  return out;
}

Result<GroundResult> removeGroundConeCells(Frame& frame, const GroundRemovalParams& params) {
  auto reference = ransacPlane(frame, params.planeThresholdM);
  if (!reference) return Error{reference.error()};
  const int na = std::max(1, params.azimuthCells), ne = std::max(1, params.elevationCells);
  // Cell of a point: its viewing direction, binned over the frustum's angular extent.
  const double halfU = std::atan2(std::max(frame.K.cx, frame.width() - frame.K.cx), frame.K.fx);
  const double halfV = std::atan2(std::max(frame.K.cy, frame.height() - frame.K.cy), frame.K.fy);
  auto cellOf = [&](const Eigen::Vector3d& p) {
    const double az = std::atan2(p.x(), p.z()), el = std::atan2(p.y(), p.z());
    const int a = std::clamp(static_cast<int>((az + halfU) / (2 * halfU) * na), 0, na - 1);
    const int e = std::clamp(static_cast<int>((el + halfV) / (2 * halfV) * ne), 0, ne - 1);
    return e * na + a;
  };
  std::vector<CellStats> cells(static_cast<size_t>(na * ne));
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v)) continue;
      const Eigen::Vector3d p = frame.pointCamera(u, v);
      if (p.z() <= 0) continue;
      CellStats& c = cells[static_cast<size_t>(cellOf(p))];
      c.n += 1;
      c.sum += p;
      c.sumOuter += p * p.transpose();
    }
  const double cosTilt = std::cos(params.maxTiltDeg * M_PI / 180.0);
  GroundResult out;
  out.plane = *reference;
  for (auto& c : cells) {
    if (c.n < params.minCellPoints) continue;
    const Eigen::Vector3d mean = c.sum / c.n;
    const Eigen::Matrix3d cov = c.sumOuter / c.n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
    const Eigen::Vector3d lambda = pca.eigenvalues().cwiseMax(0.0);  // ascending
    const double curvature = lambda[0] / std::max(lambda.sum(), 1e-12);
    Eigen::Vector3d normal = pca.eigenvectors().col(0);
    if (normal.dot(reference->head<3>()) < 0) normal = -normal;
    if (curvature > params.maxCurvature || normal.dot(reference->head<3>()) < cosTilt) continue;
    c.ground = true;
    c.plane << normal, -normal.dot(mean);
    ++out.groundCells;
  }
  out.removed = cv::Mat(frame.height(), frame.width(), CV_8U, cv::Scalar(0));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.hasPoint(u, v)) continue;
      const Eigen::Vector3d p = frame.pointCamera(u, v);
      if (p.z() <= 0) continue;
      const CellStats& c = cells[static_cast<size_t>(cellOf(p))];
      if (!c.ground || std::abs(c.plane.head<3>().dot(p) + c.plane[3]) > params.planeThresholdM) continue;
      frame.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(nan, nan, nan);
      if (frame.fromLidar()) frame.lidarIndex.at<int>(v, u) = -1;
      out.removed.at<uchar>(v, u) = 255;
      ++out.removedPoints;
    }
  return out;
}

}  // namespace gw::preprocess
