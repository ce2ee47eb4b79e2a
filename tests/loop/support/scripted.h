// Test doubles for the loop: model backends that answer from a script, an in-memory recorder
// and feedback store, and plans written as VLM answers.
#pragma once

#include "loop/loop.h"
#include "models/backend.h"

#include <set>
#include <string>
#include <vector>

namespace gw::test {

// Answers call k with replies[k - 1]; calls listed in failOn fail as a network error would.
class ScriptedBackend : public models::ModelBackend {
 public:
  explicit ScriptedBackend(std::vector<std::string> replies, std::string name = "scripted")
      : replies_(std::move(replies)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  std::string model() const override { return "script"; }
  Result<models::ChatReply> chat(const models::ChatRequest& request, const models::CancelFlag* cancel) override;

  std::vector<models::ChatRequest> requests;
  std::set<int> failOn;

 private:
  std::vector<std::string> replies_;
  std::string name_;
};

// {"scene_description": ..., "task_steps": [{"step_id": 1, "action": a1}, ...], extra...}
std::string vlmAnswer(const std::vector<std::string>& actions,
                      const nlohmann::json& extra = nlohmann::json::object());
std::string slmAnswer(double confidence, const std::vector<std::string>& suggestions = {});

class MemoryRecorder : public loop::SessionRecorder {
 public:
  Status begin(const loop::LoopInput&, const loop::LoopSettings&) override;
  Status record(const loop::LoopInput&, const loop::Iteration& it) override;
  Status finish(const loop::LoopOutcome& outcome) override;
  int begun = 0;
  std::vector<int> recorded;
  std::string outcome;
};

class MemoryFeedback : public loop::FeedbackStore {
 public:
  std::vector<loop::Suggestion> knownCorrections(const std::string&, const plan::Scene&) override {
    return known;
  }
  Status remember(const std::string&, const plan::Scene&, const loop::Correction& c) override {
    remembered.push_back(c);
    return {};
  }
  std::vector<loop::Suggestion> known;
  std::vector<loop::Correction> remembered;
};

// A prompt builder whose user text shows everything the turn carries.
loop::VlmRequestBuilder echoVlmPrompt(std::vector<loop::VlmTurn>* turns = nullptr);
loop::SupervisorRequestBuilder echoSupervisorPrompt(std::vector<loop::SupervisorTurn>* turns = nullptr);

}  // namespace gw::test
