// What "a similar scene" means for the feedback cache: a scene's signature is its objects' names
// and marker positions; two scenes are similar when they hold the same objects, each moved less
// than a distance.
#pragma once

#include "plan/scene.h"

#include <nlohmann/json.hpp>

namespace gw::archive {

// [{"name": "mug", "marker": [x, y, z]}, ...] sorted by name, positions rounded to millimetres.
nlohmann::json sceneSignature(const plan::Scene& scene);
// The largest marker displacement between matching objects, in metres; infinity when the two
// scenes do not hold the same objects.
double signatureDistance(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace gw::archive
