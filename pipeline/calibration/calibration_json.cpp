#include "calibration/calibration_json.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"

namespace gw::calibration {
namespace {

nlohmann::json pixel(const cv::Point2f& p) { return {roundTo(p.x, 3), roundTo(p.y, 3)}; }

}  // namespace

Result<Eigen::Isometry3d> loadBoardToBase(const std::string& path) {
  auto text = readFile(path, 16ull << 20);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);
  if (!j) return Error{j.error()};
  if (!j->is_object() || !j->contains("board_to_base"))
    return makeError(path + ": expected {\"board_to_base\": 4x4} (the board's pose in the robot base frame)");
  return transformFromJson((*j)["board_to_base"], path + ": board_to_base");
}

nlohmann::json boardCalibrationJson(const BoardCalibration& c, const BoardSpec& spec, const std::string& image) {
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& k : c.observation.corners)
    corners.push_back({{"id", k.id}, {"px", pixel(k.pixel)}, {"reprojected_px", pixel(k.reprojected)}});
  return {{"camera_to_base", toJson(c.cameraToBase)},
          {"reprojection_error_px", roundTo(c.observation.reprojectionErrorPx, 4)},
          {"corners", corners},
          {"markers", c.observation.markers},
          {"board", boardSpecText(spec)},
          {"board_to_base", toJson(c.boardToBase)},
          {"board_to_camera", toJson(c.observation.boardToCamera)},
          {"image", image},
          {"guess", false}};
}

nlohmann::json handEyeJson(const HandEyeResult& r, const BoardSpec& spec, int pairs, double meanReprojectionPx) {
  const bool inHand = r.mode == HandEyeMode::EyeInHand;
  return {{"mode", handEyeModeText(r.mode)},
          {inHand ? "camera_to_gripper" : "camera_to_base", toJson(r.cameraTransform)},
          {inHand ? "board_to_base" : "board_to_gripper", toJson(r.boardTransform)},
          {"residual",
           {{"translation_mm_rms", roundTo(r.residualTranslationMm, 4)},
            {"rotation_deg_rms", roundTo(r.residualRotationDeg, 5)},
            {"translation_mm_max", roundTo(r.maxTranslationMm, 4)},
            {"rotation_deg_max", roundTo(r.maxRotationDeg, 5)}}},
          {"pairs", pairs},
          {"method", r.method},
          {"reprojection_error_px", roundTo(meanReprojectionPx, 4)},
          {"board", boardSpecText(spec)},
          {"guess", false}};
}

nlohmann::json tableFrameJson(const TableFrame& t, const std::string& source) {
  return {{"camera_to_base", toJson(t.cameraToBase)},
          {"guess", true},
          {"note", kTableFrameNote},
          {"plane_camera", {roundTo(t.planeCamera[0], 6), roundTo(t.planeCamera[1], 6), roundTo(t.planeCamera[2], 6),
                            roundTo(t.planeCamera[3], 6)}},
          {"camera_height_m", roundTo(t.cameraHeightM, 4)},
          {"source", source}};
}

}  // namespace gw::calibration
