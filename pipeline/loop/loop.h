// The supervision loop (the paper's Algorithm 2): ask the VLM, verify and supervise its plan,
// accept it or ask for one correction, up to N_max rounds; then fall back to the best round and
// ask for a correction of its least confident action; failing that, hand over to the operator.
// Every step is reported through a listener so that a GUI can show the dialogue live.
#pragma once

#include "loop/feedback.h"
#include "loop/ranking.h"
#include "loop/roi.h"
#include "loop/supervisor.h"
#include "models/backend.h"
#include "plan/verifier.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gw::loop {

struct LoopSettings {
  int maxIterations = 5;     // N_max
  double tau = 0.8;          // accept only when the confidence exceeds this
  std::string strategy = "direct";  // prompts' vlmStrategies(); all but "iterative" take a missing flag as complete
  double roiEpsilonPx = 5;   // the ROI has settled when it moves less than this
  double roiRadiusPx = 40;   // how far from the ROI a measured point may be
  bool fallback = true;
  plan::VerifierSettings verifier;

  nlohmann::json toJson() const;
};

struct LoopInput {
  std::string task;
  const plan::Scene* scene = nullptr;
  std::string sceneRef;  // the scene file, for the archive
  std::vector<models::ChatImage> images;
  std::string imageRef;  // the image file, for the archive
};

struct HistoryEntry {
  int iteration = 0;
  std::string output;    // the plan as JSON text, or the raw reply
  std::string feedback;  // the prompt for the VLM that followed it
  double confidence = 0;
};

// What the VLM's prompt for one round is built from.
struct VlmTurn {
  const LoopInput* input = nullptr;
  int iteration = 1;
  std::string kind = "iteration";  // or "fallback"
  std::string strategy = "direct";
  std::string feedback;  // the single correction and the earlier ones; "" on the first round
  std::vector<HistoryEntry> history;
  std::optional<RoiPoint> roi;
  std::vector<std::string> knownCorrections;  // corrections that fixed this task before
  nlohmann::json revertTo;                    // the fallback's starting plan; null otherwise
};

using VlmRequestBuilder = std::function<Result<models::ChatRequest>(const VlmTurn&)>;

struct Iteration {
  int index = 0;
  std::string kind = "iteration";
  models::ChatRequest request;
  models::ChatReply reply;
  std::string error;  // the VLM call failed or its answer was no plan
  bool hasPlan = false;
  plan::Plan plan;
  plan::Verification verification;
  SupervisorAnswer supervisor;
  std::vector<StepConfidence> steps;
  std::optional<Correction> correction;  // asked of the VLM after this round
  std::optional<RoiPoint> roi;
  bool flagComplete = false;
  bool roiConverged = false;
  bool accepted = false;
};

struct LoopOutcome {
  std::vector<Iteration> iterations;
  std::string outcome;  // "accepted" or "needs_operator"
  std::string reason;
  int finalIteration = -1;  // index into `iterations` of the final plan, -1 when none
  nlohmann::json finalPlan;
  std::vector<std::string> warnings;

  bool accepted() const { return outcome == "accepted"; }
};

enum class LoopEventType {
  Started, IterationStarted, VlmAnswered, Findings, SupervisorAnswered, FallbackStarted,
  Accepted, NeedsOperator, Warning
};
const char* eventTypeName(LoopEventType type);

struct LoopEvent {
  LoopEventType type = LoopEventType::Started;
  int iteration = 0;
  std::string kind;  // "iteration" or "fallback"
  nlohmann::json data;
};

using LoopListener = std::function<void(const LoopEvent&)>;

// Where sessions are kept (the archive implements it). Errors become warnings, never a stop.
class SessionRecorder {
 public:
  virtual ~SessionRecorder() = default;
  virtual Status begin(const LoopInput& input, const LoopSettings& settings) = 0;
  virtual Status record(const LoopInput& input, const Iteration& iteration) = 0;
  virtual Status finish(const LoopOutcome& outcome) = 0;
};

// Corrections that fixed a plan for the same task in a similar scene, offered first.
class FeedbackStore {
 public:
  virtual ~FeedbackStore() = default;
  virtual std::vector<Suggestion> knownCorrections(const std::string& task,
                                                   const plan::Scene& scene) = 0;
  virtual Status remember(const std::string& task, const plan::Scene& scene,
                          const Correction& correction) = 0;
};

struct LoopCollaborators {
  models::ModelBackend* vlm = nullptr;  // required
  models::ModelBackend* slm = nullptr;  // optional supervisor model
  VlmRequestBuilder vlmPrompt;  // required
  SupervisorRequestBuilder supervisorPrompt;  // required with an slm
  SessionRecorder* recorder = nullptr;
  FeedbackStore* feedback = nullptr;
  LoopListener listener;
  const models::CancelFlag* cancel = nullptr;
};

// Fails only when it cannot start (no backend, no scene, no prompt builder, a prompt that cannot
// be built); a failing model, an unusable answer or a cancel ends in needs_operator.
Result<LoopOutcome> runSupervisionLoop(const LoopInput& input, const LoopSettings& settings,
                                       const LoopCollaborators& with);

// session.json: {"iterations": [{"index", "kind", "prompt", "vlm": {...}, "findings": [...],
// "executability", "task_success", "supervisor": {...}, "correction", "roi"}], "outcome",
// "reason", "final_plan", "final_iteration", "warnings"}
nlohmann::json sessionJson(const LoopOutcome& outcome);
nlohmann::json iterationJson(const Iteration& iteration);

}  // namespace gw::loop
