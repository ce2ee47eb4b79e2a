#include "sensors/fused_input.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "projection/projection.h"
#include "sensors/rgbd_input.h"

namespace gw::sensors {

Result<Frame> loadRgbdLidar(const RgbdLidarPaths& paths, const projection::FusionParams& params,
                            projection::FusionStats* stats) {
  auto frame = loadRgbd(paths.rgb, paths.depth, paths.depthScale, paths.K);
  if (!frame) return frame;
  auto scan = loadLidarScan(paths.lidar);
  if (!scan) return Error{scan.error()};
  if (!paths.lidarToCamera.matrix().allFinite())
    return makeError(paths.calibrationSource + ": the LiDAR-to-camera matrix holds a non-finite value");
  const projection::FusionStats s =
      projection::fuseLidarIntoDepth(*frame, projection::transformPoints(scan->points, paths.lidarToCamera), params);
  if (s.landedPoints == 0)
    return makeError(paths.lidar + ": no LiDAR point lands in " + paths.rgb + " (wrong extrinsic " +
                     paths.calibrationSource + ", or a scan from another frame?)");
  if (stats) *stats = s;
  frame->source = paths.rgb + " + " + paths.depth + " + " + paths.lidar;
  return frame;
}

Result<Eigen::Affine3d> loadLidarToCameraFile(const std::string& path) {
  auto text = readFile(path, 1 << 20);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  const nlohmann::json& j = *parsed;
  const nlohmann::json* matrix = &j;
  if (j.is_object()) {
    if (!j.contains("lidar_to_camera") || j.size() != 1)
      return makeError(path + ": expected a 4x4 matrix or {\"lidar_to_camera\": 4x4 matrix}");
    matrix = &j["lidar_to_camera"];
  }
  auto T = transformFromJson(*matrix, "lidar_to_camera");
  if (!T) return makeError(path + ": " + T.error());
  return Eigen::Affine3d(T->matrix());
}

RgbdLidarSource::RgbdLidarSource(RgbdLidarPaths paths, Eigen::Isometry3d cameraToBase)
    : paths_(std::move(paths)), cameraToBase_(cameraToBase) {}

std::string RgbdLidarSource::describe() const {
  return "RGB-D pair " + paths_.rgb + " + " + paths_.depth + " with LiDAR scan " + paths_.lidar + " (extrinsic " +
         paths_.calibrationSource + ")";
}

Result<Frame> RgbdLidarSource::frame(int index) {
  if (index != 0)
    return makeError(paths_.rgb + ": frame " + std::to_string(index) + " does not exist (1 frame)");
  auto f = loadRgbdLidar(paths_);
  if (f) f->cameraToBase = cameraToBase_;
  return f;
}

}  // namespace gw::sensors
