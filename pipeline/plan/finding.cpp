#include "plan/finding.h"

#include <algorithm>
#include <cmath>

namespace gw::plan {

const char* findingTypeName(FindingType type) {
  switch (type) {
    case FindingType::Parameter: return "parameter";
    case FindingType::Logic: return "logic";
    case FindingType::Constraint: return "constraint";
  }
  return "logic";
}

Result<FindingType> findingTypeFromName(const std::string& name) {
  if (name == "parameter") return FindingType::Parameter;
  if (name == "logic") return FindingType::Logic;
  if (name == "constraint") return FindingType::Constraint;
  return makeError("unknown finding type '" + name + "' (parameter, logic or constraint)");
}

nlohmann::json toJson(const Finding& f) {
  nlohmann::json j = {{"type", findingTypeName(f.type)},
                      {"kind", f.kind},
                      {"step_id", f.stepId.empty() ? nlohmann::json() : nlohmann::json(f.stepId)},
                      {"message", f.message},
                      {"suggestion", f.suggestion},
                      {"confidence", std::round(f.confidence * 1000) / 1000},
                      {"severity", f.severity}};
  if (!f.correction.empty()) j["correction"] = f.correction;
  return j;
}

nlohmann::json toJson(const std::vector<Finding>& findings) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : findings) a.push_back(toJson(f));
  return a;
}

Result<Finding> findingFromJson(const nlohmann::json& j) {
  if (!j.is_object()) return makeError("a finding must be an object");
  Finding f;
  if (!j.contains("type") || !j["type"].is_string()) return makeError("a finding needs a type");
  auto type = findingTypeFromName(j["type"].get<std::string>());
  if (!type) return Error{type.error()};
  f.type = *type;
  auto text = [&](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  f.kind = text("kind");
  f.message = text("message");
  f.suggestion = text("suggestion");
  if (j.contains("step_id")) {
    if (j["step_id"].is_string()) f.stepId = j["step_id"].get<std::string>();
    else if (j["step_id"].is_number_integer()) f.stepId = std::to_string(j["step_id"].get<long long>());
  }
  if (j.contains("confidence") && j["confidence"].is_number())
    f.confidence = std::clamp(j["confidence"].get<double>(), 0.0, 1.0);
  if (j.contains("severity") && j["severity"].is_number_integer())
    f.severity = std::clamp(j["severity"].get<int>(), 1, 5);
  if (j.contains("correction") && j["correction"].is_object()) f.correction = j["correction"];
  return f;
}

}  // namespace gw::plan
