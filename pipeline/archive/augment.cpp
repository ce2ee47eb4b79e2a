#include "archive/augment.h"

#include "plan/action.h"

#include <algorithm>
#include <cmath>

namespace gw::archive {

namespace {

struct Steps {
  std::vector<std::string> actions;
  std::vector<plan::ActionParse> parsed;
};

Steps stepsOf(const nlohmann::json& plan) {
  Steps s;
  const auto it = plan.find("task_steps");
  if (it == plan.end() || !it->is_array()) return s;
  for (const auto& step : *it) {
    std::string action;
    if (step.is_string()) action = step.get<std::string>();
    else if (step.is_object() && step.contains("action") && step["action"].is_string())
      action = step["action"].get<std::string>();
    else continue;
    s.actions.push_back(action);
    s.parsed.push_back(plan::parseAction(action));
  }
  return s;
}

nlohmann::json withSteps(const nlohmann::json& plan, const std::vector<std::string>& actions) {
  nlohmann::json out = plan;
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < actions.size(); ++i)
    steps.push_back({{"step_id", static_cast<int>(i + 1)}, {"action", actions[i]}});
  out["task_steps"] = steps;
  return out;
}

std::vector<std::size_t> indicesOf(const Steps& s, plan::ActionKind kind, bool needPosition = false) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < s.parsed.size(); ++i)
    if (s.parsed[i].ok() && s.parsed[i].action->kind == kind &&
        (!needPosition || s.parsed[i].action->position))
      out.push_back(i);
  return out;
}

std::size_t pick(const std::vector<std::size_t>& v, std::mt19937& rng) {
  return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
}

double uniform(double lo, double hi, std::mt19937& rng) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

std::optional<nlohmann::json> overloadForce(const nlohmann::json& plan, Steps s,
                                            const plan::VerifierSettings& limits, std::mt19937& rng) {
  const auto grasps = indicesOf(s, plan::ActionKind::Grasp);
  if (grasps.empty()) return std::nullopt;
  const std::size_t i = pick(grasps, rng);
  plan::Action a = *s.parsed[i].action;
  a.forceN = std::round(uniform(limits.maxForceN * 1.2, limits.maxForceN * 2.5, rng) * 10) / 10;
  s.actions[i] = plan::formatAction(a);
  return withSteps(plan, s.actions);
}

std::optional<nlohmann::json> leaveWorkspace(const nlohmann::json& plan, Steps s,
                                             const plan::VerifierSettings& limits, std::mt19937& rng) {
  const auto moves = indicesOf(s, plan::ActionKind::MoveTo, true);
  if (moves.empty()) return std::nullopt;
  const std::size_t i = pick(moves, rng);
  plan::Action a = *s.parsed[i].action;
  const int axis = std::uniform_int_distribution<int>(0, 2)(rng);
  const bool below = std::uniform_int_distribution<int>(0, 1)(rng) == 0;
  (*a.position)[axis] = below ? limits.safeZone.min[axis] - uniform(0.05, 0.3, rng)
                              : limits.safeZone.max[axis] + uniform(0.05, 0.5, rng);
  (*a.position)[axis] = std::round((*a.position)[axis] * 100) / 100;
  s.actions[i] = plan::formatAction(a);
  return withSteps(plan, s.actions);
}

std::optional<nlohmann::json> removeStep(const nlohmann::json& plan, Steps s, std::mt19937& rng) {
  // Removing a grasp or a release breaks the plan's logic for sure; any step otherwise.
  auto candidates = indicesOf(s, plan::ActionKind::Grasp);
  const auto releases = indicesOf(s, plan::ActionKind::Release);
  candidates.insert(candidates.end(), releases.begin(), releases.end());
  if (candidates.empty())
    for (std::size_t i = 0; i < s.actions.size(); ++i) candidates.push_back(i);
  if (candidates.empty() || s.actions.size() < 2) return std::nullopt;
  s.actions.erase(s.actions.begin() + static_cast<std::ptrdiff_t>(pick(candidates, rng)));
  return withSteps(plan, s.actions);
}

std::optional<nlohmann::json> addStep(const nlohmann::json& plan, Steps s, std::mt19937& rng) {
  const auto grasps = indicesOf(s, plan::ActionKind::Grasp);
  if (!grasps.empty() && std::uniform_int_distribution<int>(0, 1)(rng) == 0) {
    const std::size_t i = pick(grasps, rng);  // grasping again while holding
    s.actions.insert(s.actions.begin() + static_cast<std::ptrdiff_t>(i + 1), s.actions[i]);
  } else {
    s.actions.insert(s.actions.begin(), "release()");  // releasing with nothing held
  }
  return withSteps(plan, s.actions);
}

std::optional<nlohmann::json> swapGraspRelease(const nlohmann::json& plan, Steps s) {
  const auto grasps = indicesOf(s, plan::ActionKind::Grasp);
  const auto releases = indicesOf(s, plan::ActionKind::Release);
  if (grasps.empty()) return std::nullopt;
  const auto release = std::find_if(releases.begin(), releases.end(),
                                    [&](std::size_t r) { return r > grasps.front(); });
  if (release == releases.end()) return std::nullopt;
  std::swap(s.actions[grasps.front()], s.actions[*release]);
  return withSteps(plan, s.actions);
}

std::optional<nlohmann::json> removeLocation(const nlohmann::json& plan, Steps s, std::mt19937& rng) {
  const auto moves = indicesOf(s, plan::ActionKind::MoveTo, true);
  if (moves.empty()) return std::nullopt;
  s.actions[pick(moves, rng)] = "move_to()";
  nlohmann::json out = withSteps(plan, s.actions);
  if (out.contains("scene_description") && out["scene_description"].contains("objects") &&
      out["scene_description"]["objects"].is_array())
    for (auto& o : out["scene_description"]["objects"])
      if (o.is_object()) o.erase("position");
  return out;
}

}  // namespace

const char* recipeName(Recipe r) {
  switch (r) {
    case Recipe::ForceOverLimit: return "force_over_limit";
    case Recipe::PositionOutsideWorkspace: return "position_outside_workspace";
    case Recipe::StepRemoved: return "step_removed";
    case Recipe::StepAdded: return "step_added";
    case Recipe::GraspReleaseSwapped: return "grasp_release_swapped";
    case Recipe::ObjectLocationRemoved: return "object_location_removed";
  }
  return "?";
}

const std::vector<Recipe>& allRecipes() {
  static const std::vector<Recipe> all = {
      Recipe::ForceOverLimit, Recipe::PositionOutsideWorkspace, Recipe::StepRemoved,
      Recipe::StepAdded,      Recipe::GraspReleaseSwapped,      Recipe::ObjectLocationRemoved};
  return all;
}

std::optional<nlohmann::json> applyRecipe(const nlohmann::json& plan, Recipe recipe,
                                          const plan::VerifierSettings& limits, std::mt19937& rng) {
  if (!plan.is_object()) return std::nullopt;
  Steps s = stepsOf(plan);
  if (s.actions.empty()) return std::nullopt;
  switch (recipe) {
    case Recipe::ForceOverLimit: return overloadForce(plan, std::move(s), limits, rng);
    case Recipe::PositionOutsideWorkspace: return leaveWorkspace(plan, std::move(s), limits, rng);
    case Recipe::StepRemoved: return removeStep(plan, std::move(s), rng);
    case Recipe::StepAdded: return addStep(plan, std::move(s), rng);
    case Recipe::GraspReleaseSwapped: return swapGraspRelease(plan, std::move(s));
    case Recipe::ObjectLocationRemoved: return removeLocation(plan, std::move(s), rng);
  }
  return std::nullopt;
}

}  // namespace gw::archive
