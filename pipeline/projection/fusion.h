// RGB-D and LiDAR in one frame: the scan's points, moved into the camera frame, fill the pixels
// the depth camera left empty (nearest point per pixel, as registerCameraPoints does), and the
// empty pixels around them are densified from them. A fused frame stays organized: lidarCamera is
// empty, so fromLidar() is false and every stage treats it as the depth camera's pixel grid. Which
// sensor each pixel's point came from is kept in frame.lidarIndex, which only LiDAR frames have
// otherwise: i >= 0 the scan's point i, -2 - i a point densified around scan point i, -1 the depth
// camera's point (or none, where xyz is NaN).
#pragma once

#include "core/frame.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gw::projection {

enum class PointSensor : std::uint8_t { None = 0, DepthCamera = 1, Lidar = 2, LidarDensified = 3 };

// "none", "depth", "lidar", "lidar_densified": the names scene.json and the views use.
const char* sensorName(PointSensor sensor);

struct FusionParams {
  // An empty pixel is densified from the kept LiDAR pixels within this many pixels (a 64-beam
  // scan's rows land about 4 pixels apart on a 640x480 camera at a metre).
  int densifyRadius = 4;
  // A scan point is hidden from the camera (the LiDAR, seeing from elsewhere, looked past an edge
  // or saw the object's far side) when a point of either sensor within occlusionRadius pixels lies
  // nearer than it by more than occlusionGapM + occlusionSlope * (their distance across the image
  // in metres at the point's depth): a surface rising at up to atan(2) = 63 degrees is not taken
  // for an occluder. Hidden points are dropped.
  int occlusionRadius = 8;
  double occlusionGapM = 0.005;
  double occlusionSlope = 2.0;
  // Densification averages only the scan points within this of the nearest one (one surface).
  double surfaceGapM = 0.015;
};

struct FusionStats {
  int landedPoints = 0;     // scan points that land in the image (on any pixel)
  int depthPixels = 0;      // points from the depth camera
  int lidarPixels = 0;      // empty pixels filled with a scan point
  int densifiedPixels = 0;  // empty pixels filled by interpolation around scan points
  int occludedPoints = 0;   // scan points dropped as hidden from the camera
};

// `frame` is an RGB-D frame (bgr, xyz from the depth camera, K); `cameraPoints` the whole scan
// already in the camera frame (transformPoints). Fills frame.lidarIndex and the empty pixels of
// frame.xyz as described above; depth pixels are never changed.
FusionStats fuseLidarIntoDepth(Frame& frame, const std::vector<Eigen::Vector3f>& cameraPoints,
                               const FusionParams& params = {});

// lidarIndex codes of a fused frame.
constexpr int kDepthCameraIndex = -1;
inline int densifiedIndex(int scanIndex) { return -2 - scanIndex; }
// The scan point a fused pixel's point came from or was densified around; -1 for the depth camera.
inline int scanIndexOf(int code) { return code >= 0 ? code : code <= -2 ? -2 - code : -1; }

// A fused frame: organized, with per-pixel sensor codes (lidarIndex) beside its depth points.
bool isFusedFrame(const Frame& frame);

// The sensor of pixel (u, v)'s point; for frames of one sensor: DepthCamera (organized) or Lidar.
PointSensor sensorAt(const Frame& frame, int u, int v);

// sensorAt for every pixel, CV_8U (PointSensor values).
cv::Mat sensorMap(const Frame& frame);

// Axial noise (one sigma, metres) of each sensor's point at camera depth z: the depth camera's
// grows with the square of the distance (a structured-light camera: 1.2 mm + 1.9 mm per m^2 beyond
// 0.4 m, as worldgen's noise model), a LiDAR's range noise is constant (1 cm), and a densified
// point carries the LiDAR's noise and the interpolation's (1.5 cm in all).
double sensorSigmaM(PointSensor sensor, double z);

// The same frame with the LiDAR taken out: the depth camera's points only, lidarIndex empty
// (what the RGB-D camera alone gives).
Frame depthOnlyFrame(const Frame& fused);
// The same camera with the depth camera taken out: the scan (camera frame) registered alone, as
// a LiDAR-and-camera frame is (registerCameraPoints).
Frame lidarOnlyFrame(const Frame& fused, std::vector<Eigen::Vector3f> cameraPoints);

}  // namespace gw::projection
