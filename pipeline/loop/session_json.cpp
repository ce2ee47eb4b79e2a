// session.json and the other JSON views of a loop run.
#include "loop/loop.h"

#include <cmath>

namespace gw::loop {

const char* eventTypeName(LoopEventType type) {
  switch (type) {
    case LoopEventType::Started: return "started";
    case LoopEventType::IterationStarted: return "iteration_started";
    case LoopEventType::VlmAnswered: return "vlm_answered";
    case LoopEventType::Findings: return "findings";
    case LoopEventType::SupervisorAnswered: return "supervisor_answered";
    case LoopEventType::FallbackStarted: return "fallback_started";
    case LoopEventType::Accepted: return "accepted";
    case LoopEventType::NeedsOperator: return "needs_operator";
    case LoopEventType::Warning: return "warning";
  }
  return "?";
}

nlohmann::json LoopSettings::toJson() const {
  return {{"max_iterations", maxIterations}, {"tau", tau},
          {"strategy", strategy},            {"roi_epsilon_px", roiEpsilonPx},
          {"roi_radius_px", roiRadiusPx},    {"fallback", fallback},
          {"verifier", plan::toJson(verifier)}};
}

nlohmann::json iterationJson(const Iteration& it) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : it.steps)
    steps.push_back({{"step_id", s.stepId},
                     {"confidence", std::round(s.confidence * 1000) / 1000},
                     {"reason", s.reason}});
  return {
      {"index", it.index},
      {"kind", it.kind},
      {"prompt", it.request.user},
      {"system_prompt", it.request.system},
      {"vlm",
       {{"backend", it.reply.backend},
        {"model", it.reply.model},
        {"raw", it.reply.raw},
        {"parsed", it.reply.parsed},
        {"latency_ms", it.reply.latencyMs},
        {"usage", {{"prompt_tokens", it.reply.usage.promptTokens},
                   {"completion_tokens", it.reply.usage.completionTokens}}},
        {"error", it.error}}},
      {"findings", plan::toJson(it.verification.findings)},
      {"executability", std::round(it.verification.executability * 10000) / 10000},
      {"task_success", it.verification.taskSuccess},
      {"goal", {{"known", it.verification.goal.known},
                {"reached", it.verification.goal.reached},
                {"description", it.verification.goal.description}}},
      {"flag_complete", it.flagComplete},
      {"roi", it.roi ? it.roi->toJson() : nlohmann::json()},
      {"roi_converged", it.roiConverged},
      {"step_confidence", steps},
      {"supervisor", it.supervisor.toJson()},
      {"correction", it.correction ? it.correction->toJson() : nlohmann::json()},
      {"accepted", it.accepted}};
}

nlohmann::json sessionJson(const LoopOutcome& outcome) {
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& it : outcome.iterations) iterations.push_back(iterationJson(it));
  return {{"iterations", iterations},
          {"outcome", outcome.outcome},
          {"reason", outcome.reason},
          {"final_iteration", outcome.finalIteration >= 0
                                  ? nlohmann::json(outcome.iterations[static_cast<std::size_t>(
                                                       outcome.finalIteration)].index)
                                  : nlohmann::json()},
          {"final_plan", outcome.finalPlan},
          {"warnings", outcome.warnings}};
}

}  // namespace gw::loop
