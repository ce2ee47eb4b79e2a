// rosbridge sensor messages (sensor_msgs Image, CameraInfo, PointCloud2; data as base64 or a byte
// array) decoded and turned into frames. The input is one message, tried as each type, or an
// object {"colour", "depth", "camera_info", "cloud"} of messages that are combined: an RGB-D
// frame, and a cloud projected with the camera info (a tiny info may declare a huge image).
#include "transport/ros_messages.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>

namespace {

const nlohmann::json& messagePart(const nlohmann::json& j, const char* key) {
  static const nlohmann::json none;
  if (!j.is_object()) return none;
  const auto it = j.find(key);
  return it == j.end() ? none : *it;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gw::transport;
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  const bool combined = j.is_object() && (j.contains("colour") || j.contains("depth") ||
                                          j.contains("camera_info") || j.contains("cloud"));
  const nlohmann::json& colourMsg = combined ? messagePart(j, "colour") : j;
  const nlohmann::json& depthMsg = combined ? messagePart(j, "depth") : j;
  const nlohmann::json& infoMsg = combined ? messagePart(j, "camera_info") : j;
  const nlohmann::json& cloudMsg = combined ? messagePart(j, "cloud") : j;

  (void)decodeHeader(colourMsg);
  (void)decodeByteField(colourMsg, "data", "/fuzz", 1u << 20);
  const auto colour = decodeImage(colourMsg, "/fuzz/colour");
  const auto depth = decodeImage(depthMsg, "/fuzz/depth");
  const auto info = decodeCameraInfo(infoMsg, "/fuzz/camera_info");
  if (colour) (void)colourOf(*colour, "/fuzz/colour");
  if (depth) (void)depthOf(*depth, kRosDepthScale16U, "/fuzz/depth");
  if (colour && depth && info) (void)rgbdFrame(*colour, *depth, info->K, kRosDepthScale16U, "fuzz");
  const auto cloud = decodePointCloud2(cloudMsg, "/fuzz/cloud");
  if (cloud) (void)cloudFrame(*cloud, info ? &info->K : nullptr, "/fuzz/cloud");
  return 0;
}
