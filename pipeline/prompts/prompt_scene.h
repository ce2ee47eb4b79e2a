// PromptScene: what the prompts and the offline planner need from the scene.json that
// `groundwork perceive` writes (the markers: names, 3D positions in the robot base frame,
// confidence, extents), read with every field checked and every size bounded.
#pragma once

#include "core/result.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw {

struct PromptObject {
  std::string name;
  int label = 0;
  bool fragile = false;
  // False when perceive found no valid 3D point in the mask (marker_base is null): the object is
  // named in prompts but no motion can be grounded on it.
  bool hasMarker = true;
  Eigen::Vector2d markerPx = Eigen::Vector2d::Zero();
  Eigen::Vector3d markerBase = Eigen::Vector3d::Zero();  // the red marker's point, robot base frame
  double confidence = 0;
  bool hasExtent = false;
  Eigen::Vector3d extentMin = Eigen::Vector3d::Zero(), extentMax = Eigen::Vector3d::Zero();
};

struct PromptScene {
  std::string path;    // the scene.json it came from ("" when built in memory)
  std::string source;  // the sensor data perceive read
  int width = 0, height = 0;
  std::vector<PromptObject> objects;
  std::optional<Eigen::Vector4d> tablePlaneBase;  // a x + b y + c z + d = 0
};

// `origin` names the document in messages. An object must have "marker_base" ([x, y, z], or null
// when it has no marker); more than 512 objects and names longer than 128 characters are refused.
Result<PromptScene> promptSceneFromJson(const nlohmann::json& scene, const std::string& origin);
Result<PromptScene> loadPromptScene(const std::string& path);

}  // namespace gw
