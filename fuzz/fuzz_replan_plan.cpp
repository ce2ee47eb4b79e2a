// The plan.json that `groundwork replan` writes, as `approve --from-step` and `execute --from-step`
// read it back: the bounded parse, the plan of the file (loop::planOfPlanFile, as readPlanFile),
// the executed_prefix block (loop::executedPrefixFromJson, every field type- and range-checked),
// the settings a run from step K+1 starts with (loop::settingsFromExecutedPrefix: the prefix steps'
// hash, home, held object, tool) and the verifier on them (passing over the K steps that ran), as
// the approval unit runs it. Properties: an accepted block written back (executedPrefixToJson)
// reads back to the same state; the settings survive their JSON round trip (what the approval's
// settings hash is taken of); the plan diffed with itself (loop::diffPlans, the re-plan's diff)
// is identical, every step unchanged.
#include "core/json_limits.h"
#include "loop/executed_prefix.h"
#include "loop/replan.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace {

bool replanNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) { return (a - b).cwiseAbs().maxCoeff() <= tol; }

// A cell of the objects a re-planned headphone task names (held objects, grasp targets).
gw::plan::Scene replanCell() {
  gw::plan::Scene scene;
  scene.width = 640;
  scene.height = 480;
  double x = 0.3;
  for (const char* name : {"headphone", "stand", "mug", "bowl"}) {
    gw::plan::SceneObject o;
    o.name = name;
    o.marker = {x, 0.1, 0.05};
    o.extent = gw::plan::Box{{x - 0.04, 0.06, 0.0}, {x + 0.04, 0.14, 0.1}};
    scene.objects.push_back(o);
    x += 0.08;
  }
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto file = gw::parseJsonBounded(text, "plan.json");
  if (!file) return 0;
  const auto prefix = gw::loop::executedPrefixFromJson(*file, "plan.json");
  const auto plan = gw::loop::planOfPlanFile(*file, "plan.json");
  if (!plan) return 0;

  // The re-plan's diff of the plan with itself: nothing changed, added or removed.
  const nlohmann::json planJson = gw::plan::planToJson(*plan);
  const std::size_t k = prefix && *prefix ? (*prefix)->executed : 0;
  const gw::loop::PlanDiff same = gw::loop::diffPlans(planJson, planJson, std::min(k, plan->steps.size()));
  if (!same.identical() || same.unchanged.size() != plan->steps.size()) __builtin_trap();

  if (!prefix || !*prefix) return 0;
  const gw::loop::ExecutedPrefix& p = **prefix;

  // Written back as replan writes it, read again: the same state.
  const gw::loop::PrefixState state = p.state();
  nlohmann::json again = {{"executed_prefix", gw::loop::executedPrefixToJson(state, planJson)}};
  const auto back = gw::loop::executedPrefixFromJson(again, "written back");
  if (!back || !*back) __builtin_trap();
  const gw::loop::ExecutedPrefix& q = **back;
  if (q.executed != p.executed || q.held != p.held || q.gripperClosed != p.gripperClosed ||
      q.effector.has_value() != p.effector.has_value() || (p.effector && !replanNear(*q.effector, *p.effector, 1e-4)) ||
      (!p.held.empty() && !replanNear(q.heldOffset, p.heldOffset, 1e-6)) || q.toolRotation != p.toolRotation ||
      q.stepsSha256 != gw::loop::prefixStepsSha256(*plan, p.executed))
    __builtin_trap();

  // A run from step K+1: the settings it starts with, their JSON round trip, the verifier on them.
  const auto settings = gw::loop::settingsFromExecutedPrefix(p, *plan, static_cast<long long>(p.executed) + 1,
                                                             gw::plan::VerifierSettings{}, "plan.json");
  if (!settings) return 0;
  if (settings->prefix && settings->prefix->skipSteps != p.executed) __builtin_trap();
  const nlohmann::json settingsJson = gw::plan::toJson(*settings);
  const auto reread = gw::plan::verifierSettingsFromJson(settingsJson);
  if (!reread || gw::plan::toJson(*reread).dump() != settingsJson.dump()) __builtin_trap();
  static const gw::plan::Scene scene = replanCell();
  (void)gw::plan::verifyPlan(*plan, scene, "", *settings);
  return 0;
}
