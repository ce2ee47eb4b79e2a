// The offline planner: a deterministic, rule-based planner built in, NOT a language model. It
// turns the task text and the scene's markers into a plan in the VLM's output format, so the
// workbench runs without a model server, and it serves as a baseline for evaluation.
#pragma once

#include "models/backend.h"

namespace gw::models {

// The model name the planner reports, so no record can mistake it for a VLM.
inline constexpr const char* kOfflinePlannerModel = "rule-based-planner (not a model)";

struct OfflinePlannerOptions {
  double approachHeightM = 0.10;  // move above an object before going down to it
  double placeClearanceM = 0.01;  // released this far above the surface it is put on
  double hangDropM = 0.03;        // lowered this far below the hook point before release
};

// Plans from the structured context the prompt builder puts into ChatRequest::context:
//   {"kind": "vlm", "strategy": "direct"|"iterative", "task": "...",
//    "objects": [{"name", "label", "fragile", "position": [x,y,z],
//                 "extent_min": [x,y,z], "extent_max": [x,y,z]}],         (extents optional)
//    "constraints": {"max_grip_force_n", "fragile_grip_force_n", "min_obstacle_distance_m",
//                    "safe_zone": {"min": [x,y,z], "max": [x,y,z]}}}
// Every number it plans with is one the prompt states (markers with their measured extents,
// the constraints). The answer: {scene_description: {objects: [{name, position}]}, task_steps: [{step_id, action}],
// issues: [...], flag: 1 when the plan is complete, else 0}. Positions are in the robot base
// frame, metres. Fails only when the context is malformed.
Result<nlohmann::json> planOffline(const nlohmann::json& context, const OfflinePlannerOptions& options = {});

class OfflinePlanner : public ModelBackend {
 public:
  explicit OfflinePlanner(OfflinePlannerOptions options = {}) : options_(options) {}
  std::string name() const override { return "offline"; }
  std::string model() const override { return kOfflinePlannerModel; }
  // Refuses supervisor requests: checking a plan is the verifier's and the SLM's work.
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) override;

 private:
  OfflinePlannerOptions options_;
};

}  // namespace gw::models
