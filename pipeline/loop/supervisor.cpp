#include "loop/supervisor.h"
#include "core/encoding.h"
#include "core/numbers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace gw::loop {

namespace {

std::string keyOf(const std::string& name) {
  std::string out;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const nlohmann::json* member(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  if (!j.is_object()) return nullptr;
  for (const auto& [name, value] : j.items())
    for (const char* k : keys)
      if (keyOf(name) == k) return &value;
  return nullptr;
}

// 0.8, "0.8", "80%", {"Value": 0.8}
std::optional<double> confidenceOf(const nlohmann::json& j) {
  if (j.is_number()) {
    const double v = j.get<double>();
    if (!std::isfinite(v)) return std::nullopt;
    return std::clamp(v > 1 && v <= 100 ? v / 100 : v, 0.0, 1.0);
  }
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    const auto number = parseDoublePrefix(s);
    if (!number) return std::nullopt;
    const double v = number->value;
    const bool percent = number->length < s.size() && s[number->length] == '%';
    return std::clamp(percent || v > 1 ? v / 100 : v, 0.0, 1.0);
  }
  if (const auto* inner = member(j, {"value"})) return confidenceOf(*inner);
  return std::nullopt;
}

std::string text(const nlohmann::json* j) {
  return j && j->is_string() ? truncateUtf8(j->get<std::string>(), 4000) : std::string();
}

Suggestion slmSuggestion(const nlohmann::json& s, std::size_t index) {
  Suggestion out;
  out.source = "slm";
  out.kind = "advice";
  out.severity = 2;
  out.confidence = 0.5;
  out.id = "s" + std::to_string(index + 1);
  if (s.is_string()) {
    out.text = truncateUtf8(s.get<std::string>(), 2000);
  } else {
    out.text = text(member(s, {"text", "suggestion", "description"}));
    if (const auto* c = member(s, {"confidence"}))
      if (const auto v = confidenceOf(*c)) out.confidence = *v;
  }
  out.correction = correctionFromText(out.text, &out.stepId);
  return out;
}

}  // namespace

SupervisorAnswer answerFromVerification(const plan::Verification& v) {
  SupervisorAnswer a;
  double worst = 0;
  for (std::size_t i = 0; i < v.findings.size(); ++i) {
    const plan::Finding& f = v.findings[i];
    Suggestion s;
    s.id = "v" + std::to_string(i + 1);
    s.text = f.suggestion.empty() ? f.message : f.message + ". Fix: " + f.suggestion;
    s.confidence = f.confidence;
    s.stepId = f.stepId;
    s.source = "verifier";
    s.kind = f.kind;
    s.severity = f.severity;
    s.correction = f.correction;
    a.suggestions.push_back(std::move(s));
    worst = std::max(worst, f.confidence * f.severity / 5.0);
    a.feedback += (a.feedback.empty() ? "" : "; ") + f.message;
  }
  if (v.findings.empty()) {
    a.verifierConfidence = v.goal.known ? 1.0 : 0.85;
    a.feedback = "The verifier found no problem" +
                 (v.goal.known ? "; the goal (" + v.goal.description + ") would be reached (simulated: nothing has executed)."
                               : std::string("; the task's goal could not be checked (") +
                                     v.goal.description + ").");
  } else {
    a.verifierConfidence = std::max(0.0, 1.0 - worst);
    a.feedback = std::to_string(v.findings.size()) + " problem(s): " + a.feedback;
  }
  a.confidence = a.verifierConfidence;
  return a;
}

Status readSlmAnswer(const nlohmann::json& parsed, SupervisorAnswer& a) {
  if (!parsed.is_object()) return makeError("the supervisor's answer is not a JSON object");
  const auto* confidence = member(parsed, {"confidence", "overallconfidence"});
  if (!confidence) return makeError("the supervisor's answer has no Confidence");
  const auto value = confidenceOf(*confidence);
  if (!value) return makeError("the supervisor's Confidence " + confidence->dump() + " is not a number");
  a.slmConfidence = *value;
  const std::string feedback = text(member(parsed, {"feedback"}));
  if (!feedback.empty()) a.feedback += "\nSupervisor model: " + feedback;
  a.slmPrompt = text(member(parsed, {"promptforvlm", "vlmprompt", "prompttovlm", "prompt"}));
  if (const auto* list = member(parsed, {"suggestions"}); list && list->is_array())
    for (std::size_t i = 0; i < list->size() && i < 32; ++i) {
      Suggestion s = slmSuggestion((*list)[i], i);
      if (!s.text.empty()) a.suggestions.push_back(std::move(s));
    }
  a.confidence = std::min(a.verifierConfidence, *value);
  return {};
}

SupervisorAnswer Supervisor::review(const SupervisorTurn& turn,
                                    const plan::Verification& verification,
                                    const models::CancelFlag* cancel) const {
  SupervisorAnswer a = answerFromVerification(verification);
  if (!slm_) return a;
  a.slmAsked = true;
  if (!build_) {
    a.slmError = "no supervisor prompt template";
    return a;
  }
  auto request = build_(turn);
  if (!request) {
    a.slmError = "the supervisor prompt could not be built: " + request.error();
    return a;
  }
  a.slmRequest = *request;
  auto reply = slm_->chat(*request, cancel);
  if (!reply) {
    a.slmError = "the supervisor backend " + slm_->name() + " failed: " + reply.error();
    return a;
  }
  a.slmReply = *reply;
  if (!reply->answerValid()) {
    a.slmError = "the supervisor's answer is not usable: " + reply->answerError;
    return a;
  }
  if (auto st = readSlmAnswer(reply->parsed, a); !st) a.slmError = st.error();
  return a;
}

nlohmann::json SupervisorAnswer::toJson() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : suggestions)
    list.push_back({{"id", s.id},
                    {"text", s.text},
                    {"confidence", std::round(s.confidence * 1000) / 1000},
                    {"step_id", s.stepId.empty() ? nlohmann::json() : nlohmann::json(s.stepId)},
                    {"source", s.source},
                    {"kind", s.kind},
                    {"severity", s.severity}});
  nlohmann::json j = {{"confidence", std::round(confidence * 1000) / 1000},
                      {"verifier_confidence", std::round(verifierConfidence * 1000) / 1000},
                      {"suggestions", list},
                      {"prompt_for_vlm", promptForVlm},
                      {"feedback", feedback}};
  if (slmAsked)
    j["slm"] = {{"backend", slmReply.backend},
                {"model", slmReply.model},
                {"error", slmError},
                {"confidence", slmConfidence ? nlohmann::json(*slmConfidence) : nlohmann::json()},
                {"prompt_for_vlm", slmPrompt},
                {"raw", slmReply.raw},
                {"latency_ms", slmReply.latencyMs},
                {"usage", {{"prompt_tokens", slmReply.usage.promptTokens},
                           {"completion_tokens", slmReply.usage.completionTokens}}}};
  return j;
}

nlohmann::json SupervisorAnswer::templateJson() const {
  nlohmann::json list = nlohmann::json::array();
  int id = 0;
  for (const auto& s : suggestions)
    list.push_back({{"id", ++id}, {"text", s.text}, {"confidence", std::round(s.confidence * 100) / 100}});
  return {{"Feedback", feedback},
          {"Suggestions", list},
          {"Confidence", std::round(confidence * 100) / 100},
          {"PromptForVLM", promptForVlm}};
}

}  // namespace gw::loop
