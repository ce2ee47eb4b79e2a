// The paper's augmentation recipe for supervisor training data: an accepted plan is broken on
// purpose (a force over the limit, a position outside the workspace, a step removed or added,
// grasp and release swapped, an object location removed) so the verifier can label the error.
#pragma once

#include "plan/verifier.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace gw::archive {

enum class Recipe {
  ForceOverLimit, PositionOutsideWorkspace, StepRemoved, StepAdded, GraspReleaseSwapped,
  ObjectLocationRemoved
};
constexpr int kRecipeCount = 6;

const char* recipeName(Recipe r);
const std::vector<Recipe>& allRecipes();

// The plan (VLM format) with one recipe applied; nullopt when the plan has nothing it applies to
// (no grasp to overload, no release to swap, ...). Step ids are renumbered 1..n.
std::optional<nlohmann::json> applyRecipe(const nlohmann::json& plan, Recipe recipe,
                                          const plan::VerifierSettings& limits, std::mt19937& rng);

}  // namespace gw::archive
