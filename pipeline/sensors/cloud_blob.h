// Groundwork's own PCD and PLY readers (no pcl_io: its VTK chain stays out of the headless
// commands) and bounds-checked reading of the PCLPointCloud2 blobs they return, with
// header checks made before anything is allocated: a corrupt file becomes an error, never an
// out-of-bounds read or a huge allocation.
#pragma once

#include "core/result.h"

#include <pcl/PCLPointCloud2.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gw::sensors {

struct CloudColumns {
  std::uint32_t width = 0, height = 0;
  std::vector<Eigen::Vector3f> xyz;  // row-major, width * height
  std::vector<cv::Vec3b> bgr;        // same order; empty unless colour was asked for
};

// x y z (float32 or float64) and, with needColour, rgb or rgba (4 bytes, packed 0x00RRGGBB).
// Checks every field offset against point_step and the data size against width x height.
Result<CloudColumns> extractCloud(const pcl::PCLPointCloud2& blob, bool needColour,
                                  const std::string& path);

// PCD: reads the header only and refuses clouds whose declared size exceeds maxBytes.
Result<pcl::PCLPointCloud2> readPcdHeader(const std::string& path, std::uint64_t maxBytes);
// Reads a PCD or PLY file into a blob, after the header checks above (PLY: the declared vertex
// count must fit the file size). Exceptions (bad_alloc included) become errors.
Result<pcl::PCLPointCloud2> readPcdBlob(const std::string& path, std::uint64_t maxBytes);
Result<pcl::PCLPointCloud2> readPlyBlob(const std::string& path, std::uint64_t maxBytes);

}  // namespace gw::sensors
