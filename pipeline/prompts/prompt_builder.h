// Fills the prompt templates from a scene, the task text, the robot's constraints, the history of
// earlier iterations and the supervisor's feedback, and packs the result as a ChatRequest (text,
// image, answer schema, and the structured context that the offline planner reads).
#pragma once

#include "models/backend.h"
#include "prompts/prompt_library.h"
#include "plan/scene.h"
#include "plan/verifier.h"

#include <optional>
#include <string>
#include <vector>

namespace gw::prompts {

// The limits every prompt states (docs/architecture.md step 6), from the verifier's settings, so that what
// the model is told is what the plan is checked against: {"max_grip_force_n",
// "fragile_grip_force_n", "min_obstacle_distance_m", "safe_zone", "safe_x", "safe_y", "safe_z"}.
nlohmann::json limitsJson(const plan::VerifierSettings& limits);

// One earlier round of the iterative loop, as the next prompt shows it.
struct IterationRecord {
  int iteration = 0;
  std::string output;    // the VLM's answer (its JSON, or the raw text)
  std::string feedback;  // what the supervisor said about it
  double confidence = -1;  // the supervisor's confidence, -1 when none
};

// A region of interest the VLM asked about, and what Groundwork measured there.
struct RegionOfInterest {
  Eigen::Vector2d centerPx = Eigen::Vector2d::Zero();
  double radiusPx = 0;
  bool measured = false;  // a confident 3D point was found near it
  Eigen::Vector3d pointBase = Eigen::Vector3d::Zero();
  double confidence = 0;
};

// The VLM strategies, each a template of the same name in prompts/: "direct" (the whole plan at
// once), "iterative" (rounds with issues, flag and region of interest), "cot" (direct, reasoning
// step by step first).
const std::vector<std::string>& vlmStrategies();
bool isVlmStrategy(const std::string& name);
std::string vlmStrategyList();  // "direct, iterative or cot", for messages

struct VlmPromptInputs {
  std::string strategy = "direct";  // the template name, one of vlmStrategies()
  std::string task;
  const plan::Scene* scene = nullptr;  // not owned; null states an empty scene
  plan::VerifierSettings limits;
  std::vector<IterationRecord> history;
  std::string feedback;  // the supervisor's prompt for the VLM, "" on the first round
  std::optional<RegionOfInterest> roi;
  std::vector<models::ChatImage> images;  // the annotated image
  int iteration = 1;
  double temperature = 0;
  int maxTokens = 2048;
};

struct SupervisorPromptInputs {
  std::string task;
  nlohmann::json vlmOutput;  // the parsed plan; null to show vlmRaw instead
  std::string vlmRaw;
  const plan::Scene* scene = nullptr;  // not owned; null states an empty scene
  plan::VerifierSettings limits;
  std::vector<std::string> feedbackHistory;  // earlier feedback, oldest first
  int iteration = 1;
  double temperature = 0;
  int maxTokens = 1024;
};

// The values a template sees, also the offline planner's context (its "kind" tells which).
nlohmann::json vlmTemplateContext(const VlmPromptInputs& inputs);
nlohmann::json supervisorTemplateContext(const SupervisorPromptInputs& inputs);

Result<models::ChatRequest> buildVlmRequest(const PromptLibrary& library, const VlmPromptInputs& inputs);
Result<models::ChatRequest> buildSupervisorRequest(const PromptLibrary& library, const SupervisorPromptInputs& inputs);

// Formats for prompts: "[0.412, 0.120, 0.030]" (millimetre precision), "[320, 240]".
std::string formatPoint(const Eigen::Vector3d& p);
std::string formatPixel(const Eigen::Vector2d& px);

}  // namespace gw::prompts
