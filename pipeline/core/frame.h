// The camera model and the frame every perception stage reads: colour, a camera-frame 3D point
// per pixel, the camera-to-robot-base transform, and (for LiDAR input) the raw scan.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw {

// Lens distortion models of ROS's camera_info (and OpenCV's): plumb_bob is k1 k2 p1 p2 k3,
// rational_polynomial adds k4 k5 k6.
enum class DistortionModel { None, PlumbBob, RationalPolynomial };

// Pinhole intrinsics in pixels. Pixel (u, v) has its centre at integer coordinates, so a point
// projects to pixel (round(u), round(v)). `distortion` describes the raw image of a calibrated
// camera (OpenCV's coefficient order); the loaders undistort such images
// (registration/distortion.h), so a Frame's K is always pinhole (model None) and project() /
// backProject() are exact for it.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  DistortionModel distortionModel = DistortionModel::None;
  std::vector<double> distortion{};  // 5 (plumb_bob) or 8 (rational_polynomial) coefficients

  bool valid() const { return fx > 0 && fy > 0 && width > 0 && height > 0; }
  bool distorted() const {
    for (double d : distortion)
      if (d != 0) return distortionModel != DistortionModel::None;
    return false;
  }
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
  Eigen::Vector3d backProject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
};

// One registered frame. `xyz` holds, for every pixel, the 3D point seen there in the camera frame
// (x right, y down, z forward, metres), NaN where the sensor gave none.
struct Frame {
  cv::Mat bgr;  // CV_8UC3, OpenCV channel order
  cv::Mat xyz;  // CV_32FC3, same size as bgr
  Intrinsics K;
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  double timestampS = 0;
  std::string source;  // the file(s) it came from, for messages and traceability

  // LiDAR input only: the whole scan in the camera frame, and for each pixel the index of the
  // scan point drawn there (the nearest one), -1 where none. Empty for organized sources.
  std::vector<Eigen::Vector3f> lidarCamera;
  cv::Mat lidarIndex;  // CV_32S

  bool fromLidar() const { return !lidarCamera.empty(); }
  int width() const { return bgr.cols; }
  int height() const { return bgr.rows; }
  bool hasPoint(int u, int v) const {
    const cv::Vec3f& p = xyz.at<cv::Vec3f>(v, u);
    return p[2] == p[2];  // false for NaN
  }
  Eigen::Vector3d pointCamera(int u, int v) const {
    const cv::Vec3f& p = xyz.at<cv::Vec3f>(v, u);
    return {p[0], p[1], p[2]};
  }
  Eigen::Vector3d pointBase(int u, int v) const { return cameraToBase * pointCamera(u, v); }
};

}  // namespace gw
