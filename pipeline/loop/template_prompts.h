// The loop's prompt builders made from the prompt templates of prompts/ (the prompts stage): the
// VLM's direct or iterative template and the supervisor template, filled from the loop's turns.
#pragma once

#include "loop/loop.h"

#include <functional>
#include <string>

namespace gw::loop {

using SupervisorRenderer =
    std::function<Result<models::ChatRequest>(const SupervisorTurn& turn, const plan::Scene& scene)>;

// `promptsFolder` overrides the built-in templates (empty: the standard search path). The robot
// constraints stated in the prompts come from `limits`, so prompt and verifier agree.
Result<VlmRequestBuilder> templateVlmPrompt(const std::string& promptsFolder,
                                            const plan::VerifierSettings& limits);
Result<SupervisorRenderer> templateSupervisorRenderer(const std::string& promptsFolder,
                                                      const plan::VerifierSettings& limits);
SupervisorRequestBuilder boundTo(SupervisorRenderer renderer, const plan::Scene& scene);

}  // namespace gw::loop
