// One problem the verifier (or a supervisor) found in a plan: its type (parameter, logic,
// constraint), a stable kind code, the step, a message, a suggestion and a confidence.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gw::plan {

enum class FindingType { Parameter, Logic, Constraint };

struct Finding {
  FindingType type = FindingType::Logic;
  std::string kind;    // e.g. "force_above_fragile_limit"; stable, for tests, history and caches
  std::string stepId;  // empty when it concerns the whole plan
  std::string message;
  std::string suggestion;
  double confidence = 1.0;  // that this really is a problem
  int severity = 1;         // 1 (cosmetic) .. 5 (damages the robot, the object or the scene)
  // The single change that fixes it: {"dimension": "force", "op": "<=", "value": 5, ...}; the
  // loop compares these across iterations so that no correction is repeated or contradicted.
  nlohmann::json correction = nlohmann::json::object();
};

const char* findingTypeName(FindingType type);
Result<FindingType> findingTypeFromName(const std::string& name);

nlohmann::json toJson(const Finding& f);
nlohmann::json toJson(const std::vector<Finding>& findings);
Result<Finding> findingFromJson(const nlohmann::json& j);

}  // namespace gw::plan
