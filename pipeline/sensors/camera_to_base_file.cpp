#include "sensors/camera_to_base_file.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"

namespace gw::sensors {

Result<CameraToBaseFile> loadCameraToBaseFile(const std::string& path) {
  auto text = readFile(path, 16ull << 20);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  const nlohmann::json& j = *parsed;
  CameraToBaseFile out;
  if (j.is_array()) {
    auto T = transformFromJson(j, path);
    if (!T) return Error{T.error()};
    out.cameraToBase = *T;
    return out;
  }
  if (!j.is_object() || !j.contains("camera_to_base"))
    return makeError(path + ": expected {\"camera_to_base\": 4x4, ...} (what groundwork calibrate writes) or a 4x4 matrix");
  auto T = transformFromJson(j["camera_to_base"], path + ": camera_to_base");
  if (!T) return Error{T.error()};
  out.cameraToBase = *T;
  if (j.contains("guess")) {
    if (!j["guess"].is_boolean()) return makeError(path + ": guess: expected true or false");
    out.guess = j["guess"].get<bool>();
  }
  if (j.contains("note")) {
    if (!j["note"].is_string()) return makeError(path + ": note: expected a string");
    out.note = j["note"].get<std::string>();
  }
  return out;
}

}  // namespace gw::sensors
