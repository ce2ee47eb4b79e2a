// Lens distortion (ROS camera_info's plumb_bob and rational_polynomial, through OpenCV): the
// model named and checked, pixels distorted and undistorted, and raw images undistorted so that
// everything after loading works with the pinhole model.
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::projection {

// Sets K's model from its ROS name ("plumb_bob", "rational_polynomial"; "" or "none" with all-zero
// or no coefficients means none) and checks the coefficient count (5 or 8) and that every one is
// finite. `what` names the file or topic in the error.
Status setDistortion(Intrinsics& K, const std::string& modelName, const std::vector<double>& coefficients,
                     const std::string& what);

// Where a camera-frame point lands in the raw (distorted) image.
Eigen::Vector2d projectDistorted(const Intrinsics& K, const Eigen::Vector3d& pCamera);
// The pinhole pixel (the pixel of the undistorted image) of raw pixel (u, v): OpenCV's iterative
// undistortion, finished by Newton steps on the forward model (to 1e-9 px where it converges).
Eigen::Vector2d undistortPixel(const Intrinsics& K, double u, double v);
// The camera-frame point at depth z seen at raw pixel (u, v).
Eigen::Vector3d backProjectDistorted(const Intrinsics& K, double u, double v, double z);

// Undistorts a raw colour image (bilinear) and, when given, its registered metric depth
// (nearest neighbour, so no depth is invented between a surface and the background; NaN where no
// raw pixel maps) into the pinhole camera with the same fx, fy, cx, cy; K's distortion is then
// cleared. Nothing happens when K has no distortion.
void undistortImages(cv::Mat& bgr, cv::Mat* depthM, Intrinsics& K);

}  // namespace gw::projection
