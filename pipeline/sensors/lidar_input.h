// LiDAR scans (KITTI .bin, PCD, PLY) and their calibration to a camera (KITTI calib.txt or an
// explicit 4x4), and the LiDAR + camera frame that registration builds from them.
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace gw::sensors {

struct LidarScan {
  std::vector<Eigen::Vector3f> points;  // scan frame, in file order (index = row in the file)
  std::vector<float> intensity;         // KITTI reflectance; empty for formats without it
  std::string source;
};

// How a scan reaches the image: camera pixel = K * (lidarToCamera * X) / Z. lidarToCamera is
// affine rather than rigid because KITTI's R0_rect * Tr_velo_to_cam is only rigid to round-off.
// K's width and height are 0 until an image is paired with it.
struct LidarCalibration {
  Intrinsics K;
  Eigen::Affine3d lidarToCamera = Eigen::Affine3d::Identity();
  std::string source;
};

// N x 4 float32 (x, y, z, reflectance); a size that is not a multiple of 16 bytes is "truncated".
Result<LidarScan> loadKittiBin(const std::string& path);
// x y z from a PCD or PLY file through PCL (other fields ignored).
Result<LidarScan> loadPointCloudScan(const std::string& path);
// By extension: .bin (KITTI), .pcd, .ply; anything else is an error naming the extension.
Result<LidarScan> loadLidarScan(const std::string& path);

// KITTI object calib.txt: P2 (3x4), R0_rect (3x3), Tr_velo_to_cam (3x4). K comes from P2's left
// 3x3 and P2's 4th column is folded into the transform (K^-1 * P2[:,3]), so that
// K * (T * X) / Z equals P2 * R0_rect * Tr_velo_to_cam * X exactly.
// Also KITTI raw calibration: `path` is calib_cam_to_cam.txt (P_rect_02, R_rect_00, S_rect_02:
// camera 2's rectified image) with calib_velo_to_cam.txt (R, T) beside it, or their folder (a
// folder with calib.txt is read as the object benchmark's). Raw calibration fixes K's image size.
Result<LidarCalibration> loadKittiCalib(const std::string& path);
// An explicit LiDAR-to-camera matrix (from a scene file) with pinhole intrinsics.
Result<LidarCalibration> makeLidarCalibration(const Intrinsics& K,
                                              const Eigen::Affine3d& lidarToCamera,
                                              const std::string& source);

// The image and the scan registered: bgr from the image, K sized to it, lidarCamera = the whole
// scan in the camera frame, lidarIndex / xyz from the nearest point per pixel. Fails when no scan
// point lands in the image (a wrong calibration or a scan from elsewhere).
Result<Frame> loadLidarCamera(const std::string& imagePath, const std::string& lidarPath,
                              const LidarCalibration& calib);

}  // namespace gw::sensors
