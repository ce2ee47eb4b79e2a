// Checks that need only the step itself: parse errors and parameter ranges.
#include "plan/checks.h"
#include "core/text.h"
#include "core/encoding.h"

#include "plan/format.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace gw::plan {

Finding& StepContext::report(FindingType type, const std::string& kind, int severity,
                             const std::string& message, const std::string& suggestion,
                             bool blocks) {
  Finding f;
  f.type = type;
  f.kind = kind;
  f.stepId = step.id;
  f.message = where() + ": " + message;
  f.suggestion = suggestion;
  f.severity = severity;
  f.correction = {{"step_id", step.id}};
  if (blocks) {
    executable = false;
    if (type != FindingType::Parameter) applies = false;
  }
  findings.push_back(std::move(f));
  return findings.back();
}

namespace {

bool mentions(const std::string& haystack, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (haystack.find(w) != std::string::npos) return true;
  return false;
}

// What the model probably meant by a function the plan language does not have.
std::pair<std::string, std::string> replacementFor(const std::string& function,
                                                   const WorldState& world) {
  const std::string f = lower(function);
  if (mentions(f, {"lift", "raise", "up", "elevate"})) {
    if (world.effector) {
      Eigen::Vector3d p = *world.effector;
      p.z() = std::min(p.z() + 0.15, 1.0);
      return {"move_to", "replace it with move_to(" + formatPoint(p) +
                             "): move_to straight up from the current position"};
    }
    return {"move_to", "replace it with a move_to([x, y, z]) to a higher z"};
  }
  if (mentions(f, {"place", "put", "drop", "set", "lower"}))
    return {"move_to", "replace it with move_to([x, y, z]) to the place, then release()"};
  if (mentions(f, {"open", "let", "ungrip"})) return {"release", "replace it with release()"};
  if (mentions(f, {"close", "pick", "grab", "grip", "hold", "take"}))
    return {"grasp", "replace it with grasp('object', force=...) after a move_to the object"};
  if (mentions(f, {"turn", "twist", "spin", "orient", "tilt"}))
    return {"rotate", "replace it with rotate(axis, angle) in degrees"};
  if (mentions(f, {"move", "go", "reach", "approach", "travel"}))
    return {"move_to", "replace it with move_to([x, y, z]) in metres in the robot base frame"};
  return {"", "use only move_to, grasp, release and rotate"};
}

const char* usageOf(const std::string& function) {
  const std::string f = lower(function);
  if (f.find("grasp") != std::string::npos) return "grasp('object', force=N)";
  if (f.find("release") != std::string::npos) return "release()";
  if (f.find("rotate") != std::string::npos) return "rotate(axis, angle) or rotate(roll, pitch, yaw)";
  return "move_to([x, y, z])";
}

}  // namespace

void reportParseError(StepContext& ctx, const WorldState& world) {
  const ParseError& e = *ctx.step.parse.error;
  const std::string at = " (column " + std::to_string(e.column) + " of \"" +
                         truncateUtf8(ctx.step.actionText, 120) + "\")";
  const std::string function = ctx.step.actionText.substr(
      0, std::min(ctx.step.actionText.find('('), std::size_t{80}));
  if (e.kind == "unknown_function") {
    const auto [with, suggestion] = replacementFor(function, world);
    Finding& f = ctx.report(FindingType::Logic, e.kind, 3, e.message + at, suggestion, true);
    f.correction["dimension"] = "function";
    f.correction["replace"] = function;
    if (!with.empty()) f.correction["with"] = with;
    return;
  }
  if (e.kind == "syntax") {
    Finding& f = ctx.report(FindingType::Logic, e.kind, 3, "not an action: " + e.message + at,
                            "write exactly one call such as move_to([0.40, 0.20, 0.30])", true);
    f.correction["dimension"] = "syntax";
    return;
  }
  Finding& f = ctx.report(FindingType::Parameter, e.kind, 3, e.message + at,
                          std::string("write it as ") + usageOf(function), true);
  f.correction["dimension"] = "arguments";
}

void checkParameters(StepContext& ctx, const Action& a, const VerifierSettings& s) {
  if (a.speed && (!(*a.speed > 0) || *a.speed > s.maxSpeed)) {
    const double fixed = std::clamp(*a.speed, 0.05, s.maxSpeed);
    Finding& f = ctx.report(FindingType::Parameter, "speed_out_of_range", 3,
                            "speed " + formatNumber(*a.speed) + " m/s is outside (0, " +
                                formatNumber(s.maxSpeed) + "] m/s",
                            "use speed=" + formatNumber(fixed) + " or leave the speed out", true);
    f.correction.update({{"dimension", "speed"},
                         {"op", *a.speed > 0 ? "<=" : ">"},
                         {"value", *a.speed > 0 ? s.maxSpeed : 0.0}});
  }
  if (a.rotation) {
    const Rotation& r = *a.rotation;
    const double worst = r.axisAngle ? std::fabs(r.angleDeg)
                                     : std::max({std::fabs(r.rollDeg), std::fabs(r.pitchDeg),
                                                 std::fabs(r.yawDeg)});
    if (worst > s.maxAngleDeg) {
      Finding& f = ctx.report(FindingType::Parameter, "angle_out_of_range", 3,
                              "rotation of " + formatNumber(worst, 1) + " degrees exceeds the limit of " +
                                  formatNumber(s.maxAngleDeg, 0) + " degrees",
                              "use an angle within [-" + formatNumber(s.maxAngleDeg, 0) + ", " +
                                  formatNumber(s.maxAngleDeg, 0) + "] degrees (angles are in degrees)",
                              true);
      f.correction.update({{"dimension", "angle"}, {"op", "<="}, {"value", s.maxAngleDeg}});
    }
  }
  static const char* kApproaches[] = {"top", "side", "front", "back", "left", "right", "above",
                                      "vertical", "horizontal"};
  if (!a.approach.empty() &&
      std::none_of(std::begin(kApproaches), std::end(kApproaches),
                   [&](const char* n) { return lower(a.approach) == n; })) {
    Finding& f = ctx.report(FindingType::Parameter, "approach_unknown", 2,
                            "unknown approach '" + a.approach + "'",
                            "use approach='top', 'side', 'front', 'back', 'left' or 'right'", true);
    f.correction["dimension"] = "approach";
  }
  if (a.approachDistance && (*a.approachDistance < 0 || *a.approachDistance > s.maxApproach)) {
    Finding& f = ctx.report(FindingType::Parameter, "approach_out_of_range", 2,
                            "approach distance " + formatNumber(*a.approachDistance) +
                                " m is outside [0, " + formatNumber(s.maxApproach) + "] m",
                            "use an approach distance of at most " + formatNumber(s.maxApproach) + " m",
                            true);
    f.correction.update({{"dimension", "approach"}, {"op", "<="}, {"value", s.maxApproach}});
  }
}

std::optional<Eigen::Vector3d> checkMoveTarget(StepContext& ctx, const Action& a,
                                               const Scene& scene, const WorldState& world,
                                               const VerifierSettings& s) {
  Eigen::Vector3d target;
  if (a.position) {
    target = *a.position;
  } else {
    const int i = scene.find(a.object);
    if (i < 0) {
      Finding& f = ctx.report(FindingType::Logic, "move_to_unknown_object", 3,
                              "move_to names '" + a.object + "', which is not in the scene",
                              "move_to the [x, y, z] of a marker in the image", true);
      f.correction["dimension"] = "object";
      return std::nullopt;
    }
    target = world.objects[static_cast<std::size_t>(i)].position;
  }
  checkSafeZone(ctx, target, s);
  checkConstraints(ctx, target, scene, world, s);
  return target;
}

void checkSafeZone(StepContext& ctx, const Eigen::Vector3d& target, const VerifierSettings& s) {
  const Box& zone = s.safeZone;
  if (!zone.contains(target)) {
    static const char* axes[] = {"x", "y", "z"};
    std::string detail;
    int first = -1;
    for (int k = 0; k < 3; ++k) {
      if (target[k] >= zone.min[k] && target[k] <= zone.max[k]) continue;
      if (first < 0) first = k;
      detail += std::string(detail.empty() ? "" : ", ") + axes[k] + " = " + formatNumber(target[k]) +
                (target[k] < zone.min[k] ? " < " + formatNumber(zone.min[k])
                                         : " > " + formatNumber(zone.max[k]));
    }
    const Eigen::Vector3d clamped = target.cwiseMax(zone.min).cwiseMin(zone.max);
    std::string suggestion = "keep x, y, z within the safe zone " + formatPoint(zone.min) + " to " +
                             formatPoint(zone.max) + " m, e.g. " + formatPoint(clamped);
    // [45, 20, 30] is a position in centimetres; [0.45, 1.26, 0.07] is just out of range.
    if (target.cwiseAbs().maxCoeff() >= 5 && zone.contains(target / 100.0))
      suggestion = "the coordinates look like centimetres: use metres, " +
                   formatPoint(target / 100.0);
    Finding& f = ctx.report(FindingType::Parameter, "position_outside_safe_zone", 4,
                            "target " + formatPoint(target) + " is outside the safe zone (" +
                                detail + " m)",
                            suggestion, true);
    const bool low = target[first] < zone.min[first];
    f.correction.update({{"dimension", std::string("position.") + axes[first]},
                         {"op", low ? ">=" : "<="},
                         {"value", low ? zone.min[first] : zone.max[first]}});
  }
}

}  // namespace gw::plan
