// The supervisor of the loop: the deterministic verifier's findings, always, combined with the
// advice of an optional small language model (SLM) into one answer: feedback, suggestions with
// confidence, an overall confidence, and (filled by the loop) the prompt for the VLM.
#pragma once

#include "loop/feedback.h"
#include "models/backend.h"
#include "plan/verifier.h"

#include <functional>
#include <string>
#include <vector>

namespace gw::loop {

// What the SLM's prompt is built from (the supervisor template's inputs).
struct SupervisorTurn {
  int iteration = 1;
  std::string task;
  nlohmann::json plan;  // the VLM's parsed answer; null when it had none
  std::string raw;      // the VLM's answer text
  std::vector<std::string> feedbackHistory;  // earlier corrections, oldest first
};

using SupervisorRequestBuilder = std::function<Result<models::ChatRequest>(const SupervisorTurn&)>;

struct SupervisorAnswer {
  std::string feedback;
  std::vector<Suggestion> suggestions;  // verifier findings first, then the SLM's advice
  double confidence = 0;                // that the plan is correct and safe as it stands
  double verifierConfidence = 0;
  std::string promptForVlm;             // the loop's single correction for the next round
  // The SLM's part: whether it was asked, its reply, why it failed.
  bool slmAsked = false;
  std::string slmError;  // non-empty: the SLM failed, so this round cannot be accepted
  std::optional<double> slmConfidence;
  models::ChatRequest slmRequest;
  models::ChatReply slmReply;

  std::string slmPrompt;  // the SLM's own PromptForVLM, kept as advice

  // {"confidence", "suggestions", "prompt_for_vlm", "feedback", "verifier_confidence", "slm"}
  nlohmann::json toJson() const;
  // The supervisor template's output format: {"Feedback", "Suggestions": [{id, text,
  // confidence}], "Confidence", "PromptForVLM"}, as a fine-tuned SLM should answer.
  nlohmann::json templateJson() const;
};

// The verifier's part alone: one suggestion per finding; confidence 1 for a clean plan whose goal
// was checked, 0.85 when the task's goal could not be read, less the worse the findings are.
SupervisorAnswer answerFromVerification(const plan::Verification& v);

// Reads an SLM answer in the supervisor template's format, with its spelling variants
// (PromptForVLM | "Prompt for VLM" | prompt_for_vlm, Confidence as a number or {Value}).
Status readSlmAnswer(const nlohmann::json& parsed, SupervisorAnswer& answer);

class Supervisor {
 public:
  // `slm` may be null: the verifier alone supervises.
  Supervisor(models::ModelBackend* slm, SupervisorRequestBuilder buildRequest)
      : slm_(slm), build_(std::move(buildRequest)) {}

  SupervisorAnswer review(const SupervisorTurn& turn, const plan::Verification& verification,
                          const models::CancelFlag* cancel = nullptr) const;
  bool hasSlm() const { return slm_ != nullptr; }

 private:
  models::ModelBackend* slm_;
  SupervisorRequestBuilder build_;
};

}  // namespace gw::loop
