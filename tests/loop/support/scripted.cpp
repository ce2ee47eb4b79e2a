#include "loop/support/scripted.h"

namespace gw::test {

Result<models::ChatReply> ScriptedBackend::chat(const models::ChatRequest& request, const models::CancelFlag*) {
  requests.push_back(request);
  const int call = static_cast<int>(requests.size());
  if (failOn.count(call)) return makeError("connection refused (scripted failure of call " + std::to_string(call) + ")");
  if (call > static_cast<int>(replies_.size()))
    return makeError("the script has no reply for call " + std::to_string(call));
  models::ChatReply reply;
  reply.backend = name_;
  reply.model = "script";
  reply.raw = replies_[static_cast<std::size_t>(call - 1)];
  reply.parsed = nlohmann::json::parse(reply.raw, nullptr, false);
  if (reply.parsed.is_discarded() || !reply.parsed.is_object()) {
    reply.parsed = nullptr;
    reply.answerError = "unparsable answer: no JSON object in the reply";
  }
  reply.latencyMs = 1.5;
  reply.usage = {10 * call, 5};
  return reply;
}

std::string vlmAnswer(const std::vector<std::string>& actions, const nlohmann::json& extra) {
  nlohmann::json j = {{"scene_description", {{"objects", nlohmann::json::array()}}}};
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < actions.size(); ++i)
    steps.push_back({{"step_id", static_cast<int>(i + 1)}, {"action", actions[i]}});
  j["task_steps"] = steps;
  j.update(extra);
  return j.dump();
}

std::string slmAnswer(double confidence, const std::vector<std::string>& suggestions) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < suggestions.size(); ++i)
    list.push_back({{"id", static_cast<int>(i + 1)}, {"text", suggestions[i]}, {"confidence", 0.7}});
  return nlohmann::json({{"Feedback", suggestions.empty() ? "looks fine" : "see suggestions"},
                         {"Suggestions", list},
                         {"Confidence", {{"Value", confidence}}},
                         {"Prompt for VLM", suggestions.empty() ? "" : suggestions.front()}})
      .dump();
}

Status MemoryRecorder::begin(const loop::LoopInput&, const loop::LoopSettings&) {
  ++begun;
  return {};
}
Status MemoryRecorder::record(const loop::LoopInput&, const loop::Iteration& it) {
  recorded.push_back(it.index);
  return {};
}
Status MemoryRecorder::finish(const loop::LoopOutcome& outcome) {
  this->outcome = outcome.outcome;
  return {};
}

loop::VlmRequestBuilder echoVlmPrompt(std::vector<loop::VlmTurn>* turns) {
  return [turns](const loop::VlmTurn& t) -> Result<models::ChatRequest> {
    if (turns) turns->push_back(t);
    models::ChatRequest r;
    r.system = "You plan robot actions.";
    r.user = "Task: " + t.input->task + "\nRound " + std::to_string(t.iteration) + " (" + t.kind +
             ")\nFeedback: " + t.feedback;
    for (const auto& k : t.knownCorrections) r.user += "\nKnown fix: " + k;
    return r;
  };
}

loop::SupervisorRequestBuilder echoSupervisorPrompt(std::vector<loop::SupervisorTurn>* turns) {
  return [turns](const loop::SupervisorTurn& t) -> Result<models::ChatRequest> {
    if (turns) turns->push_back(t);
    models::ChatRequest r;
    r.system = "You supervise.";
    r.user = "Task: " + t.task + "\nPlan: " + t.raw;
    for (const auto& h : t.feedbackHistory) r.user += "\nEarlier: " + h;
    return r;
  };
}

}  // namespace gw::test
