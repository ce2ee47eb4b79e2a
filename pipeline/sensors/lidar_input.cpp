#include "sensors/lidar_input.h"
#include "core/numbers.h"

#include "core/files.h"
#include "projection/distortion.h"
#include "projection/projection.h"
#include "sensors/cloud_blob.h"
#include "sensors/frame_format.h"  // lowerExtension
#include "sensors/intrinsics_io.h"
#include "sensors/rgbd_input.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

namespace gw::sensors {
namespace {

constexpr std::uint64_t kMaxScanBytes = 1ull << 30;
constexpr std::uint64_t kMaxCalibBytes = 1 << 20;

// calib.txt lines are "KEY: n n n ...". Values are kept as text until a key is asked for, so a
// malformed line only fails when its key matters.
using CalibLines = std::map<std::string, std::string>;

Result<std::vector<double>> calibNumbers(const CalibLines& lines, const std::string& key,
                                         size_t expected, const std::string& path) {
  const auto it = lines.find(key);
  if (it == lines.end()) return makeError(path + ": missing key '" + key + "'");
  std::vector<double> values;
  std::istringstream in(it->second);
  std::string token;
  while (in >> token) {
    const auto d = parseDouble(token);
    if (!d) {
      if (namesNonFinite(token)) return makeError(path + ": key '" + key + "' holds a non-finite value");
      return makeError(path + ": key '" + key + "': '" + token + "' is not a number");
    }
    values.push_back(*d);
  }
  if (values.size() != expected)
    return makeError(path + ": key '" + key + "' has " + std::to_string(values.size()) +
                     " numbers, expected " + std::to_string(expected));
  return values;
}

}  // namespace

Result<LidarScan> loadKittiBin(const std::string& path) {
  auto bytes = readFile(path, kMaxScanBytes);
  if (!bytes) return Error{bytes.error()};
  if (bytes->size() % 16 != 0)
    return makeError(path + ": truncated: " + std::to_string(bytes->size()) +
                     " bytes is not a whole number of points (16 bytes each: x y z reflectance)");
  const size_t n = bytes->size() / 16;
  LidarScan scan;
  scan.points.resize(n);
  scan.intensity.resize(n);
  for (size_t i = 0; i < n; ++i) {
    float rec[4];
    std::memcpy(rec, bytes->data() + 16 * i, sizeof rec);
    scan.points[i] = Eigen::Vector3f(rec[0], rec[1], rec[2]);
    scan.intensity[i] = rec[3];
  }
  scan.source = path;
  return scan;
}

Result<LidarScan> loadPointCloudScan(const std::string& path) {
  const std::string ext = lowerExtension(path);
  Result<pcl::PCLPointCloud2> blob = makeError("");
  if (ext == ".pcd")
    blob = readPcdBlob(path, kMaxScanBytes);
  else if (ext == ".ply")
    blob = readPlyBlob(path, kMaxScanBytes);
  else
    return makeError(path + ": unknown point cloud format '" + ext + "' (expected .pcd or .ply)");
  if (!blob) return Error{blob.error()};
  auto cloud = extractCloud(*blob, false, path);
  if (!cloud) return Error{cloud.error()};
  LidarScan scan;
  scan.points = std::move(cloud->xyz);
  scan.source = path;
  return scan;
}

Result<LidarScan> loadLidarScan(const std::string& path) {
  const std::string ext = lowerExtension(path);
  Result<LidarScan> scan = makeError("");
  if (ext == ".bin")
    scan = loadKittiBin(path);
  else if (ext == ".pcd" || ext == ".ply")
    scan = loadPointCloudScan(path);
  else
    return makeError(path + ": unknown LiDAR format '" + ext +
                     "' (expected .bin (KITTI), .pcd or .ply)");
  if (scan && scan->points.empty()) return makeError(path + ": empty cloud (0 points)");
  return scan;
}

namespace {

Result<CalibLines> readCalibLines(const std::string& path) {
  auto text = readFile(path, kMaxCalibBytes);
  if (!text) return Error{text.error()};
  CalibLines lines;
  std::istringstream in(*text);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;  // blank or comment lines
    std::string key = line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t\r") + 1);
    lines[key] = line.substr(colon + 1);
  }
  return lines;
}

// image point = P * R0 * Tr * X, as the calibration of the camera and the scan.
Result<LidarCalibration> calibrationOf(const std::vector<double>& p, const std::vector<double>& r0,
                                       const std::vector<double>& tr, const std::string& pKey,
                                       const std::string& path) {
  const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> P(p.data());
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R0(r0.data());
  const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> Tr(tr.data());
  if (P(0, 1) != 0 || P(1, 0) != 0 || P(2, 0) != 0 || P(2, 1) != 0 || P(2, 2) <= 0 ||
      P(0, 0) <= 0 || P(1, 1) <= 0)
    return makeError(path + ": key '" + pKey +
                     "' is not a pinhole projection without skew "
                     "([fx 0 cx tx; 0 fy cy ty; 0 0 1 tz])");
  // Scaling P2 by 1/P(2,2) leaves every projected pixel unchanged and makes K(2,2) = 1.
  const Eigen::Matrix<double, 3, 4> Pn = P / P(2, 2);
  Eigen::Matrix3d K = Pn.leftCols<3>();
  LidarCalibration calib;
  calib.K.fx = K(0, 0), calib.K.fy = K(1, 1), calib.K.cx = K(0, 2), calib.K.cy = K(1, 2);

  Eigen::Matrix4d velo = Eigen::Matrix4d::Identity();
  velo.topRows<3>() = Tr;
  Eigen::Matrix4d rect = Eigen::Matrix4d::Identity();
  rect.topLeftCorner<3, 3>() = R0;
  Eigen::Matrix4d T = rect * velo;
  T.block<3, 1>(0, 3) += K.inverse() * Pn.col(3);
  calib.lidarToCamera.matrix() = T;
  calib.source = path;
  return calib;
}

bool isDirectory(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

// KITTI raw: calib_cam_to_cam.txt (P_rect_02, R_rect_00, S_rect_02) and calib_velo_to_cam.txt
// (R, T) in one folder.
Result<LidarCalibration> loadKittiRawCalib(const std::string& folder) {
  const std::string camPath = (std::filesystem::path(folder) / "calib_cam_to_cam.txt").string();
  const std::string veloPath = (std::filesystem::path(folder) / "calib_velo_to_cam.txt").string();
  auto cam = readCalibLines(camPath);
  if (!cam) return Error{cam.error()};
  auto velo = readCalibLines(veloPath);
  if (!velo) return Error{velo.error()};
  auto p = calibNumbers(*cam, "P_rect_02", 12, camPath);
  if (!p) return Error{p.error()};
  auto r0 = calibNumbers(*cam, "R_rect_00", 9, camPath);
  if (!r0) return Error{r0.error()};
  auto size = calibNumbers(*cam, "S_rect_02", 2, camPath);
  if (!size) return Error{size.error()};
  if (!((*size)[0] >= 1 && (*size)[0] <= 100000 && (*size)[1] >= 1 && (*size)[1] <= 100000))
    return makeError(camPath + ": key 'S_rect_02' must be the image size in pixels (width height)");
  auto r = calibNumbers(*velo, "R", 9, veloPath);
  if (!r) return Error{r.error()};
  auto t = calibNumbers(*velo, "T", 3, veloPath);
  if (!t) return Error{t.error()};
  const std::vector<double> tr = {(*r)[0], (*r)[1], (*r)[2], (*t)[0], (*r)[3], (*r)[4],
                                  (*r)[5], (*t)[1], (*r)[6], (*r)[7], (*r)[8], (*t)[2]};
  auto calib = calibrationOf(*p, *r0, tr, "P_rect_02", camPath);
  if (!calib) return calib;
  calib->K.width = static_cast<int>(std::lround((*size)[0]));
  calib->K.height = static_cast<int>(std::lround((*size)[1]));
  calib->source = camPath + " + " + veloPath;
  return calib;
}

}  // namespace

Result<LidarCalibration> loadKittiCalib(const std::string& path) {
  if (isDirectory(path)) {
    const std::string object = (std::filesystem::path(path) / "calib.txt").string();
    if (std::filesystem::exists(object)) return loadKittiCalib(object);
    return loadKittiRawCalib(path);
  }
  if (std::filesystem::path(path).filename() == "calib_cam_to_cam.txt")
    return loadKittiRawCalib(std::filesystem::path(path).parent_path().string());
  auto lines = readCalibLines(path);
  if (!lines) return Error{lines.error()};
  auto p2 = calibNumbers(*lines, "P2", 12, path);
  if (!p2) return Error{p2.error()};
  auto r0 = calibNumbers(*lines, "R0_rect", 9, path);
  if (!r0) return Error{r0.error()};
  auto tr = calibNumbers(*lines, "Tr_velo_to_cam", 12, path);
  if (!tr) return Error{tr.error()};
  return calibrationOf(*p2, *r0, *tr, "P2", path);
}

Result<LidarCalibration> makeLidarCalibration(const Intrinsics& K,
                                              const Eigen::Affine3d& lidarToCamera,
                                              const std::string& source) {
  if (!(K.fx > 0) || !(K.fy > 0) || !std::isfinite(K.cx) || !std::isfinite(K.cy))
    return makeError(source + ": LiDAR-to-camera calibration needs positive fx, fy");
  if (!lidarToCamera.matrix().allFinite())
    return makeError(source + ": LiDAR-to-camera matrix holds a non-finite value");
  if (lidarToCamera.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    return makeError(source + ": LiDAR-to-camera matrix's last row must be 0 0 0 1");
  return LidarCalibration{K, lidarToCamera, source};
}

Result<Frame> loadLidarCamera(const std::string& imagePath, const std::string& lidarPath,
                              const LidarCalibration& calib) {
  auto bgr = loadColorImage(imagePath);
  if (!bgr) return Error{bgr.error()};
  auto scan = loadLidarScan(lidarPath);
  if (!scan) return Error{scan.error()};
  Frame frame;
  frame.K = calib.K;
  if (auto st = fitIntrinsicsToImage(frame.K, bgr->cols, bgr->rows, imagePath); !st)
    return Error{st.error()};
  frame.bgr = std::move(*bgr);
  projection::undistortImages(frame.bgr, nullptr, frame.K);  // a distorted camera: the image made pinhole first
  const int filled =
      projection::registerCameraPoints(frame, projection::transformPoints(scan->points, calib.lidarToCamera));
  if (filled == 0)
    return makeError(lidarPath + ": no LiDAR point lands in " + imagePath + " (wrong calibration " +
                     calib.source + ", or a scan from another frame?)");
  frame.source = imagePath + " + " + lidarPath;
  return frame;
}

}  // namespace gw::sensors
