// Organized colour point clouds (PCD, one point per pixel) read through PCL: each gives a colour
// image, a camera-frame point per pixel, and the pinhole intrinsics recovered from the points.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "sensors/cloud_blob.h"

#include <opencv2/core.hpp>

#include <string>

namespace gw::sensors {

// Fewer valid points than this cannot pin the intrinsics down reliably.
constexpr int kMinPointsForIntrinsics = 100;

struct IntrinsicsFit {
  Intrinsics K;
  int points = 0;    // valid points used
  double rmsPx = 0;  // reprojection residual of the fit, pixels
};

// Least squares over the valid points of an organized CV_32FC3 cloud: u = fx*x/z + cx and
// v = fy*y/z + cy, each a straight-line fit. Fails when fewer than kMinPointsForIntrinsics points
// have depth or the points do not spread over both image axes. `what` names the source in errors.
Result<IntrinsicsFit> recoverIntrinsics(const cv::Mat& xyz, const std::string& what);

// An organized PCD (height > 1) with fields x y z and rgb or rgba (float-packed or uint32):
// bgr CV_8UC3, xyz CV_32FC3 (NaN where there is no depth), K from recoverIntrinsics.
Result<Frame> loadOrganizedPcd(const std::string& path);

// The per-pixel layout of an organized cloud (height > 1), from a PCD or a PointCloud2 message:
// one pixel per point, NaN where a point has no depth, mid grey without colour, K recovered.
Result<Frame> organizedCloudFrame(const CloudColumns& cloud, bool colour, const std::string& what);

}  // namespace gw::sensors
