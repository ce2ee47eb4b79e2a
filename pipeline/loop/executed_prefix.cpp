#include "loop/executed_prefix.h"

#include "core/json_geometry.h"
#include "core/sha256.h"

#include <cmath>

namespace gw::loop {
namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxObjectName = 200;

bool isSha256Hex(const json& j) {
  if (!j.is_string()) return false;
  const std::string& s = j.get_ref<const std::string&>();
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

Result<Eigen::Matrix3d> rotationFromJson(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 9) return makeError(what + ": expected 9 numbers (a 3x3 rotation, row by row)");
  Eigen::Matrix3d r;
  for (std::size_t i = 0; i < 9; ++i) {
    if (!j[i].is_number()) return makeError(what + ": expected numbers");
    const double v = j[i].get<double>();
    if (!std::isfinite(v)) return makeError(what + ": values must be finite");
    r(static_cast<int>(i / 3), static_cast<int>(i % 3)) = v;
  }
  // Written with full precision from a rotation: orthonormal with determinant 1 to well within this.
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6) || !(r.determinant() > 0))
    return makeError(what + ": not a rotation (its rows must be orthonormal, its determinant 1)");
  return r;
}

Result<Eigen::Vector3d> positionFromJson(const json& j, const std::string& what) {
  auto v = vector3FromJson(j, what);
  if (!v) return v;
  if (!(v->cwiseAbs().maxCoeff() <= kMaxPrefixCoordinateM))
    return makeError(what + ": more than " + std::to_string(static_cast<int>(kMaxPrefixCoordinateM)) +
                     " m from the base");
  return v;
}

}  // namespace

Result<plan::Plan> planOfPlanFile(const json& file, const std::string& what) {
  if (file.is_object() && !file.contains("task_steps"))
    for (const char* key : {"parsed", "final_plan"}) {
      const auto it = file.find(key);
      if (it != file.end() && it->is_object()) return plan::planFromJson(*it, what + ": " + key);
    }
  return plan::planFromJson(file, what);
}

std::string prefixStepsSha256(const plan::Plan& plan, std::size_t k) {
  json steps = json::array();
  for (std::size_t i = 0; i < k && i < plan.steps.size(); ++i) steps.push_back({plan.steps[i].id, plan.steps[i].actionText});
  return sha256Hex(steps.dump(-1, ' ', false, json::error_handler_t::replace));
}

json executedPrefixToJson(const PrefixState& state, const json& approvedPlan) {
  json j = state.toJson();
  j["held_offset"] = state.held.empty() ? json() : gw::toJson(state.heldOffset, 6);
  json r = json::array();
  for (int k = 0; k < 9; ++k) r.push_back(state.toolRotation(k / 3, k % 3));
  j["tool_rotation"] = r;
  auto parsed = plan::planFromJson(approvedPlan);
  j["steps_sha256"] = parsed ? prefixStepsSha256(*parsed, state.executed) : std::string();
  return j;
}

Result<std::optional<ExecutedPrefix>> executedPrefixFromJson(const json& file, const std::string& what) {
  if (!file.is_object()) return std::optional<ExecutedPrefix>();
  const auto found = file.find("executed_prefix");
  if (found == file.end() || found->is_null()) return std::optional<ExecutedPrefix>();
  const std::string where = what + ": executed_prefix";
  const json& j = *found;
  if (!j.is_object()) return makeError(where + " must be an object");
  const auto field = [&j](const char* key) -> const json& {
    static const json none;
    const auto it = j.find(key);
    return it == j.end() ? none : *it;
  };
  ExecutedPrefix p;
  const json& executed = field("executed");
  if (!executed.is_number_unsigned() || executed.get<std::uint64_t>() > plan::kMaxPlanSteps)
    return makeError(where + ".executed must be a whole number 0 to " + std::to_string(plan::kMaxPlanSteps));
  p.executed = static_cast<std::size_t>(executed.get<std::uint64_t>());
  if (!isSha256Hex(field("steps_sha256")))
    return makeError(where + ".steps_sha256 must be a SHA-256 (64 lowercase hex digits)");
  p.stepsSha256 = field("steps_sha256").get<std::string>();
  const json& effector = field("effector");
  if (!effector.is_null() || p.executed > 0) {
    auto e = positionFromJson(effector, where + ".effector");
    if (!e) return Error{e.error()};
    p.effector = *e;
  }
  const json& held = field("held");
  if (held.is_string()) {
    p.held = held.get<std::string>();
    if (p.held.empty() || p.held.size() > kMaxObjectName)
      return makeError(where + ".held must be an object's name (1 to " + std::to_string(kMaxObjectName) + " bytes)");
    auto offset = positionFromJson(field("held_offset"), where + ".held_offset");
    if (!offset) return Error{offset.error()};
    p.heldOffset = *offset;
  } else if (!held.is_null()) {
    return makeError(where + ".held must be an object's name or null");
  }
  const json& closed = field("gripper_closed");
  if (!closed.is_null() && !closed.is_boolean()) return makeError(where + ".gripper_closed must be true or false");
  p.gripperClosed = closed.is_boolean() && closed.get<bool>();
  const json& rotation = field("tool_rotation");
  if (!rotation.is_null()) {
    auto r = rotationFromJson(rotation, where + ".tool_rotation");
    if (!r) return Error{r.error()};
    p.toolRotation = *r;
  }
  return std::optional<ExecutedPrefix>(std::move(p));
}

PrefixState ExecutedPrefix::state() const {
  PrefixState s;
  s.executed = executed;
  s.held = held;
  s.gripperClosed = gripperClosed;
  s.effector = effector;
  s.heldOffset = heldOffset;
  s.toolRotation = toolRotation;
  return s;
}

Result<plan::VerifierSettings> settingsFromExecutedPrefix(const ExecutedPrefix& prefix, const plan::Plan& plan,
                                                          long long n, plan::VerifierSettings settings,
                                                          const std::string& what) {
  const long long steps = static_cast<long long>(plan.steps.size());
  if (n < 1 || n > steps)
    return makeError("--from-step " + std::to_string(n) + ": " + what + " has " + std::to_string(steps) +
                     " steps (the first step to run must be 1 to " + std::to_string(steps) + ")");
  const std::size_t k = static_cast<std::size_t>(n - 1);
  if (prefix.executed != k)
    return makeError("--from-step " + std::to_string(n) + ": " + what + " was re-planned after step " +
                     std::to_string(prefix.executed) + " (its first " + std::to_string(prefix.executed) +
                     " steps ran), so execution goes on from step " + std::to_string(prefix.executed + 1));
  if (prefix.stepsSha256 != prefixStepsSha256(plan, k))
    return makeError("refused: the first " + std::to_string(k) + " steps of " + what +
                     " are not the executed steps the re-plan recorded (edited after groundwork replan)");
  // Nothing ran (k is 0) and no home: no effector, the settings as they are.
  return settingsAfterPrefix(prefix.state(), settings, true);
}

}  // namespace gw::loop
