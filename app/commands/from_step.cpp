#include "commands/from_step.h"

#include "core/files.h"
#include "core/json_limits.h"
#include "loop/executed_prefix.h"
#include "loop/replan.h"

namespace gw::app {

Result<std::optional<loop::ExecutedPrefix>> executedPrefixOf(const std::string& planPath) {
  auto text = readFile(planPath, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, planPath);
  if (!j) return Error{j.error()};
  return loop::executedPrefixFromJson(*j, planPath);
}

std::string prefixStepsSha256(const plan::Plan& plan, std::size_t k) { return loop::prefixStepsSha256(plan, k); }

Result<plan::VerifierSettings> settingsFromStep(const std::string& planPath, const plan::Plan& plan,
                                                const plan::Scene& scene, long long n,
                                                plan::VerifierSettings settings) {
  const long long steps = static_cast<long long>(plan.steps.size());
  if (n < 1 || n > steps)
    return makeError("--from-step " + std::to_string(n) + ": " + planPath + " has " + std::to_string(steps) +
                     " steps (the first step to run must be 1 to " + std::to_string(steps) + ")");
  auto recorded = executedPrefixOf(planPath);
  if (!recorded) return Error{recorded.error()};
  if (*recorded) return loop::settingsFromExecutedPrefix(**recorded, plan, n, settings, planPath);
  const std::size_t k = static_cast<std::size_t>(n - 1);
  if (k == 0) return settings;  // from the first step: the plan as it is
  auto state = loop::prefixState(plan::planToJson(plan), scene, k, settings);
  if (!state) return makeError("--from-step " + std::to_string(n) + ": " + planPath + ": " + state.error());
  if (!state->effector) return makeError("--from-step " + std::to_string(n) + ": where the first steps leave the arm is unknown");
  return loop::settingsAfterPrefix(*state, settings, true);
}

}  // namespace gw::app
