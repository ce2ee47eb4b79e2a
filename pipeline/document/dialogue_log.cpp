#include "document/dialogue_log.h"
#include "core/json_limits.h"

namespace gw::document {
namespace {

using nlohmann::json;

std::string str(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

double num(const json& j, const char* key, double fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

std::vector<DialogueNote> findingNotes(const json& findings) {
  std::vector<DialogueNote> out;
  if (!findings.is_array()) return out;
  for (const auto& f : findings) {
    if (!f.is_object()) continue;
    DialogueNote n;
    n.text = str(f, "message");
    const std::string suggestion = str(f, "suggestion");
    if (!suggestion.empty()) n.text += " (" + suggestion + ")";
    n.severity = static_cast<int>(num(f, "severity", 1));
    n.type = str(f, "type");
    n.stepId = str(f, "step_id");
    out.push_back(std::move(n));
  }
  return out;
}

std::vector<DialogueNote> suggestionNotes(const json& suggestions) {
  std::vector<DialogueNote> out;
  if (!suggestions.is_array()) return out;
  for (const auto& s : suggestions) {
    if (!s.is_object()) continue;
    out.push_back({str(s, "text"), static_cast<int>(num(s, "severity", 1)), str(s, "source"), str(s, "step_id")});
  }
  return out;
}

std::vector<DialogueNote> findingNotes(const std::vector<plan::Finding>& findings) {
  std::vector<DialogueNote> out;
  for (const auto& f : findings)
    out.push_back({f.message + (f.suggestion.empty() ? "" : " (" + f.suggestion + ")"), f.severity,
                   plan::findingTypeName(f.type), f.stepId});
  return out;
}

}  // namespace

std::string prettyJson(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

void DialogueLog::clear() {
  entries_.clear();
  outcome_.clear();
  reason_.clear();
  warnings_.clear();
  running_ = false;
}

int DialogueLog::indexOf(int iteration) const {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].iteration == iteration) return static_cast<int>(i);
  return -1;
}

DialogueEntry& DialogueLog::entryFor(int iteration, const std::string& kind) {
  const int at = indexOf(iteration);
  if (at >= 0) return entries_[static_cast<std::size_t>(at)];
  DialogueEntry e;
  e.iteration = iteration;
  e.kind = kind.empty() ? "iteration" : kind;
  e.images = images_;
  entries_.push_back(std::move(e));
  return entries_.back();
}

int DialogueLog::apply(const loop::LoopEvent& ev) {
  using T = loop::LoopEventType;
  const json& d = ev.data;
  switch (ev.type) {
    case T::Started: clear(); running_ = true; return -1;
    case T::Warning: warnings_.push_back(d.is_object() ? str(d, "text") : dumpLenient(d)); return -1;
    case T::FallbackStarted: return -1;
    case T::Accepted:
    case T::NeedsOperator:
      outcome_ = ev.type == T::Accepted ? "accepted" : "needs_operator";
      reason_ = d.is_object() ? str(d, "reason") : std::string();
      running_ = false;
      return -1;
    default: break;
  }
  if (ev.iteration <= 0 || !d.is_object()) return -1;
  DialogueEntry& e = entryFor(ev.iteration, ev.kind);
  if (ev.type == T::IterationStarted) {
    e.stage = "asking";
    e.prompt = str(d, "prompt");
    e.system = str(d, "system");
  } else if (ev.type == T::VlmAnswered) {
    e.stage = "answered";
    e.error = str(d, "error");
    e.backend = str(d, "backend");
    e.model = str(d, "model");
    e.raw = str(d, "raw");
    e.parsed = d.value("parsed", json());
    e.latencyMs = num(d, "latency_ms", 0);
    if (e.error.empty()) e.error = str(d, "answer_error");
    if (d.contains("usage") && d["usage"].is_object())
      e.usage = models::Usage{static_cast<int>(num(d["usage"], "prompt_tokens", 0)),
                      static_cast<int>(num(d["usage"], "completion_tokens", 0))};
  } else if (ev.type == T::Findings) {
    e.stage = "checked";
    e.findings = findingNotes(d.value("findings", json::array()));
    e.executability = num(d, "executability", -1);
  } else if (ev.type == T::SupervisorAnswered) {
    e.stage = "done";
    e.supervisorFeedback = str(d, "feedback");
    e.suggestions = suggestionNotes(d.value("suggestions", json::array()));
    e.confidence = num(d, "confidence", -1);
    e.nextPrompt = str(d, "prompt_for_vlm");
    e.accepted = d.contains("accepted") && d["accepted"].is_boolean() && d["accepted"].get<bool>();
  }
  return indexOf(ev.iteration);
}

void DialogueLog::applyOutcome(const loop::LoopOutcome& outcome) {
  for (const auto& it : outcome.iterations) {
    DialogueEntry& e = entryFor(it.index, it.kind);
    e.stage = "done";
    e.system = it.request.system;
    e.prompt = it.request.user;
    if (!it.request.images.empty()) e.images = it.request.images;
    e.backend = it.reply.backend;
    e.model = it.reply.model;
    e.raw = it.reply.raw;
    e.parsed = it.reply.parsed;
    e.error = it.error;
    e.latencyMs = it.reply.latencyMs;
    e.usage = it.reply.usage;
    e.findings = findingNotes(it.verification.findings);
    e.executability = it.hasPlan ? it.verification.executability : 0;
    e.supervisorFeedback = it.supervisor.feedback;
    e.suggestions = suggestionNotes(it.supervisor.toJson()["suggestions"]);
    e.confidence = it.supervisor.confidence;
    e.nextPrompt = it.supervisor.promptForVlm;
    e.accepted = it.accepted;
  }
  outcome_ = outcome.outcome;
  reason_ = outcome.reason;
  warnings_ = outcome.warnings;
  running_ = false;
}

Status DialogueLog::applySessionJson(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("iterations") || !j["iterations"].is_array())
    return makeError("not a recorded loop run: no iterations list");
  constexpr std::size_t kMaxIterations = 1000;
  if (j["iterations"].size() > kMaxIterations) return makeError("more than 1000 iterations: not a loop run");
  std::vector<DialogueEntry> entries;
  for (const auto& it : j["iterations"]) {
    if (!it.is_object()) return makeError("an iteration is not an object");
    DialogueEntry e;
    e.iteration = static_cast<int>(num(it, "index", static_cast<double>(entries.size() + 1)));
    e.kind = str(it, "kind").empty() ? "iteration" : str(it, "kind");
    e.stage = "done";
    e.prompt = str(it, "prompt");
    e.system = str(it, "system_prompt");
    const json vlm = it.value("vlm", json::object());
    if (vlm.is_object()) {
      e.backend = str(vlm, "backend");
      e.model = str(vlm, "model");
      e.raw = str(vlm, "raw");
      e.parsed = vlm.value("parsed", json());
      e.latencyMs = num(vlm, "latency_ms", 0);
      e.error = str(vlm, "error");
      if (vlm.contains("usage") && vlm["usage"].is_object())
        e.usage = models::Usage{static_cast<int>(num(vlm["usage"], "prompt_tokens", 0)),
                        static_cast<int>(num(vlm["usage"], "completion_tokens", 0))};
    }
    e.findings = findingNotes(it.value("findings", json::array()));
    e.executability = num(it, "executability", -1);
    const json sup = it.value("supervisor", json::object());
    if (sup.is_object()) {
      e.supervisorFeedback = str(sup, "feedback");
      e.suggestions = suggestionNotes(sup.value("suggestions", json::array()));
      e.confidence = num(sup, "confidence", -1);
      e.nextPrompt = str(sup, "prompt_for_vlm");
    }
    e.accepted = it.contains("accepted") && it["accepted"].is_boolean() && it["accepted"].get<bool>();
    e.images = images_;
    entries.push_back(std::move(e));
  }
  entries_ = std::move(entries);
  outcome_ = str(j, "outcome");
  reason_ = str(j, "reason");
  warnings_.clear();
  if (j.contains("warnings") && j["warnings"].is_array())
    for (const auto& w : j["warnings"])
      if (w.is_string()) warnings_.push_back(w.get<std::string>());
  running_ = false;
  return {};
}

std::vector<std::pair<int, double>> DialogueLog::confidenceSeries() const {
  std::vector<std::pair<int, double>> out;
  for (const auto& e : entries_)
    if (e.confidence >= 0) out.emplace_back(e.iteration, e.confidence);
  return out;
}

}  // namespace gw::document
