// Camera intrinsics files: Open3D's PinholeCameraIntrinsic JSON and ROS camera_info YAML (the
// loaders the scene description and the RGB-D input call), the "fx,fy,cx,cy" text form, and the
// check of the result against an image size, and the LiDAR-to-camera extrinsic JSON of a fused
// RGB-D + LiDAR frame (sensors/fused_input.h: a 4x4, flat 16 or 3x4 matrix, or an object holding
// one). The loaders take a path, so the bytes go to a .json and a .yaml file in /dev/shm (the same
// bytes through every reader).
#include "fuzz_support.h"
#include "sensors/fused_input.h"
#include "sensors/intrinsics_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string json = gw::fuzz::scratchPath("intrinsics.json");
  static const std::string yaml = gw::fuzz::scratchPath("camera_info.yaml");
  gw::fuzz::writeFile(json, data, size);
  gw::fuzz::writeFile(yaml, data, size);
  for (const std::string& path : {json, yaml}) {
    auto K = gw::sensors::loadIntrinsicsFile(path);
    if (!K) continue;
    (void)gw::sensors::fitIntrinsicsToImage(*K, 640, 480, "fuzz.png");
  }
  if (auto T = gw::sensors::loadLidarToCameraFile(json)) (void)(T->matrix().allFinite());
  (void)gw::sensors::parseIntrinsics(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
