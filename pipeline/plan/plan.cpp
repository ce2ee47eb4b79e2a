#include "plan/plan.h"
#include "core/text.h"
#include "core/encoding.h"

#include "core/files.h"
#include "core/json_limits.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace gw::plan {

namespace {

const nlohmann::json* field(const nlohmann::json& j, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    const auto it = j.find(n);
    if (it != j.end() && !it->is_null()) return &*it;
  }
  return nullptr;
}

std::optional<double> finite(const nlohmann::json& j) {
  if (!j.is_number()) return std::nullopt;
  const double d = j.get<double>();
  if (!std::isfinite(d)) return std::nullopt;
  return d;
}

std::optional<Eigen::Vector2d> pointFromArray(const nlohmann::json& a) {
  if (!a.is_array() || (a.size() != 2 && a.size() != 4)) return std::nullopt;
  double v[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto d = finite(a[i]);
    if (!d) return std::nullopt;
    v[i] = *d;
  }
  if (a.size() == 2) return Eigen::Vector2d(v[0], v[1]);
  return Eigen::Vector2d((v[0] + v[2]) / 2, (v[1] + v[3]) / 2);
}

std::string stepIdText(const nlohmann::json& id, std::size_t index) {
  if (id.is_string() && !id.get<std::string>().empty()) {
    // At most 64 bytes, cut before a UTF-8 character rather than inside it.
    std::string text = id.get<std::string>();
    if (text.size() > 64) {
      std::size_t cut = 64;
      while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
      text.resize(cut);
    }
    if (!text.empty()) return text;
  }
  if (id.is_number_integer()) return std::to_string(id.get<long long>());
  if (id.is_number()) {
    const double d = id.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 1e9)
      return std::to_string(static_cast<long long>(d));
  }
  return std::to_string(index + 1);
}

Result<PlanStep> readStep(const nlohmann::json& s, std::size_t index, const std::string& what,
                          std::vector<std::string>& notes) {
  PlanStep step;
  const std::string where = what + ": step " + std::to_string(index + 1);
  if (s.is_string()) {
    step.id = std::to_string(index + 1);
    step.actionText = s.get<std::string>();
  } else if (s.is_object()) {
    const nlohmann::json* id = field(s, {"step_id", "id", "step", "stepId"});
    step.id = stepIdText(id ? *id : nlohmann::json(), index);
    if (!id) notes.push_back(where + " has no step_id; using " + step.id);
    if (const auto* d = field(s, {"description", "desc", "explanation"}); d && d->is_string())
      step.description = truncateUtf8(d->get<std::string>(), 4000);
    const nlohmann::json* a = field(s, {"action", "command", "code"});
    if (!a) {
      step.parse.error = ParseError{"syntax", 1, "the step has no action"};
      return step;
    }
    if (!a->is_string()) {
      step.actionText = truncateUtf8(dumpLenient(*a), kMaxActionChars);
      step.parse.error = ParseError{"syntax", 1, "the action must be a string such as "
                                                 "\"move_to([0.4, 0.2, 0.3])\""};
      return step;
    }
    step.actionText = a->get<std::string>();
  } else {
    return makeError(where + ": expected an object {step_id, action} or an action string");
  }
  step.parse = parseAction(step.actionText);
  if (step.actionText.size() > kMaxActionChars) step.actionText.resize(kMaxActionChars);
  return step;
}

}  // namespace

std::optional<bool> flagFromJson(const nlohmann::json& j) {
  if (j.is_boolean()) return j.get<bool>();
  if (const auto d = finite(j)) return *d >= 0.5;
  if (j.is_string()) {
    const std::string s = lower(j.get<std::string>());
    if (s == "1" || s == "true" || s == "complete" || s == "completed" || s == "done" ||
        s == "yes")
      return true;
    if (s == "0" || s == "false" || s == "incomplete" || s == "continue" || s == "no" ||
        s == "in_progress")
      return false;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> roiFromJson(const nlohmann::json& j) {
  if (j.is_array()) return pointFromArray(j);
  if (!j.is_object()) return std::nullopt;
  for (const char* key : {"center", "centre", "point", "px"})
    if (const auto* c = field(j, {key})) return pointFromArray(*c);
  for (const char* key : {"bbox", "box"})
    if (const auto* b = field(j, {key})) return pointFromArray(*b);
  const auto* u = field(j, {"u", "x"});
  const auto* v = field(j, {"v", "y"});
  if (!u || !v) return std::nullopt;
  const auto uu = finite(*u), vv = finite(*v);
  if (!uu || !vv) return std::nullopt;
  Eigen::Vector2d p(*uu, *vv);
  const auto* w = field(j, {"w", "width"});
  const auto* h = field(j, {"h", "height"});
  if (w && h && finite(*w) && finite(*h)) p += Eigen::Vector2d(*finite(*w), *finite(*h)) / 2;
  return p;
}

Result<Plan> planFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) return makeError(what + ": expected a JSON object with task_steps");
  const nlohmann::json* steps = field(j, {"task_steps", "steps", "TaskSteps", "taskSteps"});
  if (!steps) return makeError(what + ": no task_steps list");
  if (!steps->is_array()) return makeError(what + ": task_steps must be a list");
  if (steps->size() > kMaxPlanSteps)
    return makeError(what + ": " + std::to_string(steps->size()) + " steps, more than the limit of " +
                     std::to_string(kMaxPlanSteps));
  Plan plan;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < steps->size(); ++i) {
    auto step = readStep((*steps)[i], i, what, plan.notes);
    if (!step) return Error{step.error()};
    if (!ids.insert(step->id).second) {
      plan.notes.push_back(what + ": step_id " + step->id + " appears twice; renamed " +
                           step->id + "#" + std::to_string(i + 1));
      step->id += "#" + std::to_string(i + 1);
      ids.insert(step->id);
    }
    plan.steps.push_back(std::move(step).value());
  }
  if (const auto* d = field(j, {"scene_description", "SceneDescription", "sceneDescription"}))
    plan.sceneDescription = *d;
  if (const auto* i = field(j, {"issues", "Issues"})) plan.issues = *i;
  if (const auto* f = field(j, {"flag", "Flag", "complete"})) {
    plan.flagComplete = flagFromJson(*f);
    if (!plan.flagComplete) plan.notes.push_back(what + ": the flag " + f->dump() + " is not 0 or 1");
  }
  if (const auto* r = field(j, {"roi", "ROI", "region_of_interest", "regionOfInterest"})) {
    plan.roi = roiFromJson(*r);
    if (!plan.roi) plan.notes.push_back(what + ": the region of interest " + truncateUtf8(dumpLenient(*r), 80) +
                                        " is not a pixel position or box");
  }
  return plan;
}

Result<Plan> loadPlan(const std::string& path) {
  auto text = readFile(path, 16ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);  // a plan nested 100,000 deep is refused as it is read
  if (!j) return Error{j.error()};
  return planFromJson(*j, path);
}

nlohmann::json planToJson(const Plan& plan) {
  nlohmann::json j = nlohmann::json::object();
  if (!plan.sceneDescription.is_null()) j["scene_description"] = plan.sceneDescription;
  nlohmann::json steps = nlohmann::json::array();
  for (const PlanStep& s : plan.steps) {
    nlohmann::json step = {{"step_id", s.id}, {"action", s.actionText}};
    if (!s.description.empty()) step["description"] = s.description;
    steps.push_back(std::move(step));
  }
  j["task_steps"] = std::move(steps);
  if (!plan.issues.is_null()) j["issues"] = plan.issues;
  if (plan.flagComplete) j["flag"] = *plan.flagComplete ? 1 : 0;
  if (plan.roi) j["roi"] = {plan.roi->x(), plan.roi->y()};
  return j;
}

}  // namespace gw::plan
