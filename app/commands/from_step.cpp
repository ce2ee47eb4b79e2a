#include "commands/from_step.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "core/sha256.h"
#include "loop/replan.h"

namespace gw::app {

nlohmann::json executedPrefixOf(const std::string& planPath) {
  auto text = readFile(planPath, 64ull * 1024 * 1024);
  if (!text) return nullptr;
  auto j = parseJsonBounded(*text, planPath);
  if (!j || !j->is_object()) return nullptr;
  const nlohmann::json prefix = j->value("executed_prefix", nlohmann::json());
  return prefix.is_object() ? prefix : nlohmann::json();
}

std::string prefixStepsSha256(const plan::Plan& plan, std::size_t k) {
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < k && i < plan.steps.size(); ++i) steps.push_back({plan.steps[i].id, plan.steps[i].actionText});
  return sha256Hex(steps.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

Result<plan::VerifierSettings> settingsFromStep(const std::string& planPath, const plan::Plan& plan,
                                                const plan::Scene& scene, long long n,
                                                plan::VerifierSettings settings) {
  const long long steps = static_cast<long long>(plan.steps.size());
  if (n < 1 || n > steps)
    return makeError("--from-step " + std::to_string(n) + ": " + planPath + " has " + std::to_string(steps) +
                     " steps (the first step to run must be 1 to " + std::to_string(steps) + ")");
  const std::size_t k = static_cast<std::size_t>(n - 1);
  plan::PrefixStart start;
  start.executed = k;
  start.skipSteps = k;
  const nlohmann::json recorded = executedPrefixOf(planPath);
  if (!recorded.is_null()) {
    const nlohmann::json executed = recorded.value("executed", nlohmann::json());
    if (!executed.is_number_integer() || executed.get<long long>() < 0)
      return makeError(planPath + ": executed_prefix.executed must be a whole number");
    const std::size_t was = executed.get<std::size_t>();
    if (was != k)
      return makeError("--from-step " + std::to_string(n) + ": " + planPath + " was re-planned after step " +
                       std::to_string(was) + " (its first " + std::to_string(was) +
                       " steps ran), so execution goes on from step " + std::to_string(was + 1));
    if (recorded.value("steps_sha256", std::string()) != prefixStepsSha256(plan, k))
      return makeError("refused: the first " + std::to_string(k) + " steps of " + planPath +
                       " are not the executed steps the re-plan recorded (edited after groundwork replan)");
    if (k == 0 && recorded.value("effector", nlohmann::json()).is_null()) return settings;  // nothing ran, no home
    auto effector = vector3FromJson(recorded.value("effector", nlohmann::json()), planPath + ": executed_prefix.effector");
    if (!effector) return Error{effector.error()};
    settings.home = *effector;
    const nlohmann::json held = recorded.value("held", nlohmann::json());
    if (held.is_string()) {
      start.held = held.get<std::string>();
      auto offset = vector3FromJson(recorded.value("held_offset", nlohmann::json()), planPath + ": executed_prefix.held_offset");
      if (!offset) return Error{offset.error()};
      start.heldOffset = *offset;
    }
    const nlohmann::json r = recorded.value("tool_rotation", nlohmann::json());
    if (r.is_array() && r.size() == 9)
      for (int i = 0; i < 9; ++i)
        if (r[static_cast<std::size_t>(i)].is_number()) start.toolRotation(i / 3, i % 3) = r[static_cast<std::size_t>(i)].get<double>();
    settings.prefix = start;
    return settings;
  }
  if (k == 0) return settings;  // from the first step: the plan as it is
  auto state = loop::prefixState(plan::planToJson(plan), scene, k, settings);
  if (!state) return makeError("--from-step " + std::to_string(n) + ": " + planPath + ": " + state.error());
  if (!state->effector) return makeError("--from-step " + std::to_string(n) + ": where the first steps leave the arm is unknown");
  settings.home = *state->effector;
  start.held = state->held;
  if (!state->held.empty()) start.heldOffset = state->heldOffset;
  start.toolRotation = state->toolRotation;
  settings.prefix = start;
  return settings;
}

}  // namespace gw::app
