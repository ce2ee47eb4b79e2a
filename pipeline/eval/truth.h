// The ground truth of one synthetic work cell, read back from the truth.json that worldgen writes.
#pragma once

#include "core/result.h"
#include "eval/metrics.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gw::eval {

struct TruthObject {
  ObjectTruth truth;  // name, visible points, reference point
  std::vector<Eigen::Vector3d> graspPoints;
  bool fragile = false;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct Truth {
  int task = 0;
  std::uint64_t seed = 0;
  std::string taskText;
  std::vector<TruthObject> objects;
  std::vector<NamedPlace> places;
  nlohmann::json goal;
  nlohmann::json referencePlan;
  Eigen::Vector3d hook = Eigen::Vector3d::Zero();

  const TruthObject* find(const std::string& name) const;
  // The objects the task is about (those the goal and the reference plan name), for mIoU.
  std::vector<ObjectTruth> taskObjects() const;
};

Result<Truth> truthFromJson(const nlohmann::json& j, const std::string& origin);
Result<Truth> loadTruth(const std::string& path);

}  // namespace gw::eval
