// JSON <-> Eigen conversions for the transforms and vectors in scene files and outputs.
#pragma once

#include "core/result.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace gw {

nlohmann::json toJson(const Eigen::Vector3d& v, int decimals = 6);
nlohmann::json toJson(const Eigen::Isometry3d& T);  // 4x4 row-major, as nested arrays
// Accepts a 4x4 nested array or a flat array of 16 (or 12: a 3x4 without the last row).
Result<Eigen::Isometry3d> transformFromJson(const nlohmann::json& j, const std::string& what);
Result<Eigen::Vector3d> vector3FromJson(const nlohmann::json& j, const std::string& what);
double roundTo(double value, int decimals);

}  // namespace gw
