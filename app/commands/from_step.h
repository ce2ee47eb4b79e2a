// --from-step N of `approve` and `execute`: the plan's first N-1 steps have run (a run stopped
// before step N, or a re-plan's executed prefix) and the arm goes on from step N. Both commands
// derive the same verifier settings here, so an approval given with --from-step N binds the state
// the rest starts from (settings hash) and runs only with the same --from-step.
#pragma once

#include "core/result.h"
#include "loop/executed_prefix.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gw::app {

// The plan file's "executed_prefix" block, which `groundwork replan` writes into DIR2/plan.json
// (loop/executed_prefix.h reads it, every field checked); nullopt when the file has none. A file
// that cannot be read or parsed, or a block that does not read, is an error naming the file.
Result<std::optional<loop::ExecutedPrefix>> executedPrefixOf(const std::string& planPath);

// SHA-256 of the first `k` steps' ids and action texts (what the re-plan kept unchanged).
std::string prefixStepsSha256(const plan::Plan& plan, std::size_t k);

// `settings` with the state after the first n-1 steps: home (the effector) and prefix (held
// object, its offset, the tool, skipSteps = n-1). From the plan file's executed_prefix when it has
// one (then n must be its executed + 1, and the file's first steps must be the ones it recorded),
// else from the verifier's simulation of those steps on `scene`. Errors name the file and why.
Result<plan::VerifierSettings> settingsFromStep(const std::string& planPath, const plan::Plan& plan,
                                                const plan::Scene& scene, long long n,
                                                plan::VerifierSettings settings);

}  // namespace gw::app
