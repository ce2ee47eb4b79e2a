// The iterative strategy's region of interest: the pixel the VLM asks about is mapped to the most
// confident 3D point near it that perception measured (markers and their candidates).
#pragma once

#include "plan/scene.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>

namespace gw::loop {

struct RoiPoint {
  Eigen::Vector2d requestedPx = Eigen::Vector2d::Zero();
  double radiusPx = 0;
  bool measured = false;  // a measured point lies within radiusPx
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double confidence = 0;
  std::string object;  // whose marker or candidate it is
  double distancePx = 0;

  nlohmann::json toJson() const;
};

// Among every marker and candidate within `radiusPx` of `px`, the one with the highest
// confidence (the nearer on a tie); `measured` false when none is that close.
RoiPoint mapRoi(const Eigen::Vector2d& px, const plan::Scene& scene, double radiusPx = 40);

}  // namespace gw::loop
