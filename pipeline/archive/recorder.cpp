#include "archive/recorder.h"

#include "archive/feedback_cache.h"
#include "core/sha256.h"

namespace gw::archive {

IterationRow iterationRow(const loop::LoopInput& input, const loop::Iteration& it,
                          const std::string& imageSha256) {
  IterationRow row;
  row.index = it.index;
  row.kind = it.kind;
  row.systemPrompt = it.request.system;
  row.prompt = it.request.user;
  row.imageRef = input.imageRef;
  row.imageSha256 = imageSha256;
  row.backend = it.reply.backend;
  row.model = it.reply.model;
  row.request = it.reply.request;
  row.rawReply = it.reply.raw;
  row.plan = it.hasPlan ? plan::planToJson(it.plan) : nlohmann::json();
  row.findings = plan::toJson(it.verification.findings);
  for (auto& f : row.findings) f["source"] = "verifier";
  row.supervisor = it.supervisor.toJson();
  row.supervisor["correction"] = it.correction ? it.correction->toJson() : nlohmann::json();
  row.supervisor["accepted"] = it.accepted;
  row.supervisor["executability"] = it.verification.executability;
  row.supervisor["task_success"] = it.verification.taskSuccess;
  row.latencyMs = it.reply.latencyMs;  // the supervisor model's is in row.supervisor["slm"]
  row.promptTokens = it.reply.usage.promptTokens;
  row.completionTokens = it.reply.usage.completionTokens;
  row.error = it.error;
  return row;
}

Status ArchiveRecorder::begin(const loop::LoopInput& input, const loop::LoopSettings& settings) {
  if (!input.images.empty()) imageHash_ = sha256Hex(input.images.front().bytes);
  nlohmann::json all = settings.toJson();
  all.update(extra_);
  auto id = archive_.beginSession(
      {input.task, input.sceneRef, input.scene ? input.scene->raw : nlohmann::json(), all});
  if (!id) {
    lastError_ = id.error();
    return Error{id.error()};
  }
  session_ = *id;
  return {};
}

Status ArchiveRecorder::record(const loop::LoopInput& input, const loop::Iteration& it) {
  if (session_ <= 0) return makeError(archive_.path() + ": no session was opened");
  auto st = archive_.addIteration(session_, iterationRow(input, it, imageHash_));
  if (!st) lastError_ = st.error();
  return st;
}

Status ArchiveRecorder::finish(const loop::LoopOutcome& outcome) {
  if (session_ <= 0) return makeError(archive_.path() + ": no session was opened");
  return archive_.finishSession(session_, outcome.outcome, outcome.reason, outcome.finalPlan);
}

std::vector<loop::Suggestion> ArchiveRecorder::knownCorrections(const std::string& task,
                                                                const plan::Scene& scene) {
  std::vector<loop::Suggestion> out;
  auto found = archive_.lookupCorrections(task, sceneSignature(scene));
  if (!found) {
    lastError_ = found.error();
    return out;
  }
  for (const auto& c : *found) {
    loop::Suggestion s;
    s.id = "c" + std::to_string(out.size() + 1);
    s.kind = c.findingKind;
    s.text = c.text;
    s.source = "cache";
    s.correction = c.correction;
    s.confidence = 1.0;
    out.push_back(std::move(s));
  }
  return out;
}

Status ArchiveRecorder::remember(const std::string& task, const plan::Scene& scene,
                                 const loop::Correction& c) {
  CachedCorrection cached;
  cached.findingKind = c.kind;
  cached.text = c.text;
  cached.correction = c.toJson();
  return archive_.rememberCorrection(task, sceneSignature(scene), cached, session_);
}

}  // namespace gw::archive
