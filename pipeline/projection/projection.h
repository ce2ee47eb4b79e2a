// Pinhole projection between 3D points and image pixels: LiDAR scans projected into the camera
// image (nearest point per pixel wins), and metric depth images back-projected to 3D points.
#pragma once

#include "core/frame.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

namespace gw::projection {

// Points closer than this along the optical axis are behind or on the lens: never projected.
constexpr double kMinProjectionDepthM = 0.01;

// One scan point that lands in the image. `index` is the point's position in the scan (the row of
// a KITTI .bin), so results trace back to the raw data.
struct ProjectedPoint {
  int index = 0;
  double u = 0, v = 0;  // sub-pixel image position
  double depth = 0;     // camera-frame z, metres
};

// Every point with z > kMinProjectionDepthM whose pixel (round(u), round(v)) lies inside the
// K.width x K.height image, in scan order. Non-finite points are skipped. Computed in double
// precision from the scan and the transform, so the figures match P * X to round-off.
std::vector<ProjectedPoint> projectPoints(const std::vector<Eigen::Vector3f>& scan,
                                          const Eigen::Affine3d& scanToCamera, const Intrinsics& K);

// The scan moved into the camera frame, index for index (non-finite points stay NaN).
std::vector<Eigen::Vector3f> transformPoints(const std::vector<Eigen::Vector3f>& scan,
                                             const Eigen::Affine3d& scanToCamera);

// Fills frame.lidarCamera, frame.lidarIndex and frame.xyz from a scan already in the camera frame:
// each pixel gets the nearest point that projects onto it (a z-buffer), NaN / -1 where none.
// frame.bgr and frame.K (with width and height) must be set. Returns the number of pixels filled.
int registerCameraPoints(Frame& frame, std::vector<Eigen::Vector3f> cameraPoints);

// Metric depth (CV_32FC1, metres, NaN or <= 0 where no reading) -> CV_32FC3 camera-frame points,
// NaN where there is no depth. Pixel (u, v) back-projects through its centre.
cv::Mat backProjectDepth(const cv::Mat& depthM, const Intrinsics& K);

}  // namespace gw::projection
