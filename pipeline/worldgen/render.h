// The CPU ray caster: a work cell seen by its pinhole camera (colour, depth in metres, exact
// instance labels, surface normals), an optional Kinect-like depth noise model, and a spinning
// multi-beam LiDAR scan. Headless and exact: no display, no GPU.
#pragma once

#include "worldgen/cell.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gw::worldgen {

struct RenderedView {
  cv::Mat bgr;      // CV_8UC3, shaded colours with some texture
  cv::Mat depth;    // CV_32F, metres along the optical axis; 0 where nothing was hit or dropped
  cv::Mat labels;   // CV_8U, 0 for the table and background, else the object's label (exact)
  cv::Mat trueDepth;  // CV_32F, noise-free depth (the labels and the truth come from it)
  std::vector<Eigen::Vector3d> basePoints;  // per pixel (row-major), the exact hit point; NaN if none
};

// Kinect-like noise (after Nguyen, Izadi and Lovell 2012, and Khoshelham and Elberink 2012):
// axial sigma_z = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 per metre squared; depth quantised in steps of
// 2.85e-3 * z^2 (1/8 pixel of disparity); pixels dropped where the surface is seen at more than
// 75 degrees from its normal, with probability 0.6 at depth edges (a 4-neighbour more than 2 cm
// nearer or farther), and 0.3 % at random.
struct NoiseModel {
  bool enabled = false;
  std::uint64_t seed = 0;
};

RenderedView renderView(const WorkCell& cell, const NoiseModel& noise = {});

// A spinning multi-beam LiDAR: `beams` rows spread evenly over [minElevationDeg, maxElevationDeg],
// `columns` azimuth steps over 360 degrees. The defaults (64 beams, 2000 columns, 0.18 degrees)
// give about 120,000 rays; the points come back in the sensor frame (x ahead, y left, z up).
struct LidarSpec {
  int beams = 64;
  int columns = 2000;
  double minElevationDeg = -24.9, maxElevationDeg = 2.0;
  double maxRange = 30.0;
  Eigen::Isometry3d sensorToBase = Eigen::Isometry3d::Identity();
};

LidarSpec defaultLidar();  // on a post at the side of the table, 0.35 m above it

struct LidarScan {
  std::vector<Eigen::Vector4f> points;  // x, y, z (sensor frame), intensity in [0, 1]
  std::vector<int> labels;              // the object's label per point, 0 for the table
};

LidarScan scanLidar(const WorkCell& cell, const LidarSpec& spec);

}  // namespace gw::worldgen
