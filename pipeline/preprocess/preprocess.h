// Preprocessing (docs/architecture.md step 2), each step optional and applied in place to a Frame: ground or
// table removal, depth filtering and cropping, colour histogram equalisation; and redundancy
// (voxel) sampling of the frame's points into a cloud.
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <optional>

namespace gw::preprocess {

// Equalises the luminance histogram (YCrCb's Y), leaving hue alone.
cv::Mat equalizeColour(const cv::Mat& bgr);

// Points with camera-frame depth outside [minZ, maxZ] become NaN. Returns how many were removed.
int filterDepth(Frame& frame, double minZ, double maxZ);

// Points outside the axis-aligned box [min, max] in the robot base frame become NaN.
int cropToBox(Frame& frame, const Eigen::Vector3d& min, const Eigen::Vector3d& max);

// Voxel-grid sampling of the frame's valid points (those set in `keep`, CV_8U, when given): one
// point per occupied voxel of side `leafM`, the mean of its points, voxels aligned to multiples of
// the leaf as PCL's VoxelGrid has them (the same points, in another order), in the base frame
// when `inBaseFrame`, else the camera frame. A hash of the voxel keys, one pass over the image.
pcl::PointCloud<pcl::PointXYZ>::Ptr voxelSample(const Frame& frame, double leafM, bool inBaseFrame,
                                                const cv::Mat& keep = cv::Mat());

// PCL's statistical outlier removal: drops points whose mean distance to their `neighbours`
// nearest points exceeds the cloud's mean by `sigmas` standard deviations (a k-d tree search per
// point). Used on LiDAR clouds, where the image grid holds no neighbourhood.
pcl::PointCloud<pcl::PointXYZ>::Ptr removeStatisticalOutliers(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int neighbours = 8, double sigmas = 1.0);

// Flying pixels of an organized frame: depth sensors interpolate between foreground and
// background at depth edges, and those points would stand as phantom obstacles for the verifier.
// A point is kept when at least `minAgreeing` of the 8 pixels `ringPixels` away (the ring around
// it) have a depth within toleranceM + slopePixels * z / fx of its own: a surface continues
// through its neighbours, a point floating between two surfaces has few.
struct FlyingPixelParams {
  int ringPixels = 2;
  int minAgreeing = 3;
  double toleranceM = 0.005;
  double slopePixels = 8;  // the depth change over this many pixel footprints still agrees (tilt)
};
cv::Mat flyingPixelInliers(const Frame& frame, const FlyingPixelParams& params = {});

// Small isolated pieces of surface: what is left of flying pixels after the ring test (a blob of
// mixed depths a few pixels across agrees with itself), speckle of the stereo matcher, single
// points behind a hole. The kept pixels of `keep` (CV_8U, changed in place) fall into connected
// pieces on the image grid, two 8-neighbours joined when their depths agree (toleranceM +
// slopePixels * z / fx, as in the flying-pixel test); a piece whose points cover less than
// `minAreaM2` of surface, each pixel counted as the (z / fx) * (z / fy) square it sees, is
// dropped: a real obstacle is that large wherever it stands, a floating blob is not. Returns how
// many pixels were dropped.
struct IsolatedPieceParams {
  double minAreaM2 = 2e-4;  // 2 cm², a 1.4 cm square
  double toleranceM = 0.005;
  double slopePixels = 8;
};
int dropIsolatedPieces(const Frame& frame, cv::Mat& keep, const IsolatedPieceParams& params = {});

// The pixels of an organized frame that go into the exported cloud: flying-pixel inliers less
// the small isolated pieces (CV_8U, 255 = kept).
cv::Mat exportInliers(const Frame& frame);

// The cloud that perception exports (robot base frame): organized frames keep exportInliers and
// voxel-sample them; LiDAR frames voxel-sample and then remove statistical outliers.
pcl::PointCloud<pcl::PointXYZ>::Ptr exportCloud(const Frame& frame, double leafM);

// RANSAC plane (PCL) through `cloud`: unit normal oriented towards the camera (the origin lies on
// the positive side), `inliers` filled. Fails with fewer than `minInliers` inliers. With
// `ransacEvery` > 1 the hypotheses are drawn and scored on every `ransacEvery`-th point only (a
// dominant plane wins as surely, at that fraction of the cost) and the winner is refit by least
// squares to its inliers among all the points.
Result<Eigen::Vector4d> fitSupportPlane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                                        double thresholdM, pcl::Indices& inliers,
                                        size_t minInliers = 100, int ransacEvery = 1);

// The points of `cloud` within `thresholdM` of `plane` (a, b, c, d: a x + b y + c z + d, unit
// normal), exactly as PCL's SampleConsensusModelPlane::selectWithinDistance selects them.
void planeInliers(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::VectorXf& plane, double thresholdM,
                  pcl::Indices& inliers);

struct GroundRemovalParams {
  // Cone-shaped cells: the frustum is cut into cells by the direction of each point from the
  // camera centre (angle bins around the optical axis), so every cell is a cone from the camera.
  int azimuthCells = 16;
  int elevationCells = 12;
  int minCellPoints = 30;
  double planeThresholdM = 0.012;  // a point this close to its cell's plane is ground
  double maxTiltDeg = 20.0;        // a cell's plane must be this close to the reference plane
  double maxCurvature = 0.02;      // smallest eigenvalue share: the cell must be flat
};

struct GroundResult {
  cv::Mat removed;            // CV_8U, 255 where a point was removed as ground
  int removedPoints = 0;
  Eigen::Vector4d plane;      // reference plane, camera frame, normal towards the camera
  int groundCells = 0;
};

// The paper's method: PCA plane per cone cell; a flat cell whose plane agrees with the dominant
// support plane (found by RANSAC) in tilt has its near-plane points removed.
Result<GroundResult> removeGroundConeCells(Frame& frame, const GroundRemovalParams& params = {});
// The alternative: one RANSAC plane (PCL), its inliers removed.
Result<GroundResult> removeGroundRansac(Frame& frame, double thresholdM = 0.012);

}  // namespace gw::preprocess
