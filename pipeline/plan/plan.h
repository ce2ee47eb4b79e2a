// A plan in the VLM output format ({scene_description, task_steps: [{step_id, action}], issues,
// flag, roi}) read into ordered steps whose action text has been parsed. Never executed.
#pragma once

#include "core/result.h"
#include "plan/action.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw::plan {

struct PlanStep {
  std::string id;  // step_id as text; the 1-based position when the model gave none
  std::string description;
  std::string actionText;
  ActionParse parse;
};

struct Plan {
  std::vector<PlanStep> steps;
  nlohmann::json sceneDescription;    // as the model wrote it
  nlohmann::json issues;              // as the model wrote it
  std::optional<bool> flagComplete;   // absent when the model gave no flag
  std::optional<Eigen::Vector2d> roi;  // centre of the region of interest, pixels
  std::vector<std::string> notes;     // format problems that do not stop the reading
};

constexpr std::size_t kMaxPlanSteps = 200;

// Accepts the spelling variants models use: task_steps | steps, step_id | id, action | command,
// a step given as a bare string, flag as 0/1, true/false or "complete"/"incomplete", and the
// ROI as [u, v], [u0, v0, u1, v1], {u, v}, {x, y}, {x, y, w, h}, {center} or {bbox}.
// Fails only when `j` is not an object with a list of steps.
Result<Plan> planFromJson(const nlohmann::json& j, const std::string& what = "plan");
Result<Plan> loadPlan(const std::string& path);

// Back to the VLM format with the action text as the model wrote it.
nlohmann::json planToJson(const Plan& plan);

// Reads a flag or ROI value on its own (the loop also reads them from replies with no steps).
std::optional<bool> flagFromJson(const nlohmann::json& j);
std::optional<Eigen::Vector2d> roiFromJson(const nlohmann::json& j);

}  // namespace gw::plan
