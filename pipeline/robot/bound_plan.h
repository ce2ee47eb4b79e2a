// What an approval binds and a robot receives: the plan as the parser read it. Each step's action
// is written back in canonical text (numbers in their shortest exact form, '.' always), and a
// named target (move_to('mug')) is resolved to the object's marker coordinates in the scene, so
// the coordinates the operator approves are the coordinates that are sent.
#pragma once

#include "core/result.h"
#include "plan/plan.h"
#include "plan/scene.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw::robot {

struct BoundStep {
  std::string id;
  std::string written;    // the action text as the plan has it
  std::string canonical;  // the parsed action, targets resolved, in canonical text
  std::optional<Eigen::Vector3d> target;  // move_to: where the tool goes, base frame, metres
};

// The canonical text of `action` ("move_to([0.45, 0.1, 0.3])", "grasp('mug', force=2.5)"). It
// parses back to exactly the same action.
std::string canonicalActionText(const plan::Action& action);

// Every step parsed, checked to survive canonical writing unchanged, and named targets resolved
// in `scene`. Fails naming the step when one does not parse, names an object the scene lacks,
// or reads back differently.
Result<std::vector<BoundStep>> bindSteps(const plan::Plan& plan, const plan::Scene& scene);

// The plan that is executed and sent: `plan` with each action text replaced by its canonical
// text (so a robot reads resolved coordinates, never a name to look up itself).
plan::Plan boundPlan(const plan::Plan& plan, const std::vector<BoundStep>& steps);

nlohmann::json toJson(const std::vector<BoundStep>& steps);

}  // namespace gw::robot
